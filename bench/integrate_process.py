"""The whole ``schuler integrate`` process beside ``schuler navigate`` on the same IMU file, in
one run (issue 16, Speed): one hour of 200 Hz IMU with 1 Hz GNSS fixes, made by ``schuler
simulate`` (the land drive of ``examples/profiles/land-drive.toml`` driven round twice and
more: 60 minutes), each command timed from outside (Python start-up, reading, the filter,
writing), interleaved, best of ``--reps``. Peak resident memory per process from ``wait4``.

Prints one ``schuler-bench`` line per measurement and a Markdown table (``--markdown FILE``
too). The target: the whole ``integrate`` process at least half as fast as ``navigate``.

    python bench/integrate_process.py [--reps 3] [--minutes 60] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "target" / "bench-data" / "integrate"
RATE = 200.0


def _table(values: dict[str, object]) -> str:
    """A TOML table's body (numbers, strings and lists of numbers)."""

    def value(v: object) -> str:
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(repr(x) for x in v) + "]"
        return repr(v)

    return "\n".join(f"{k} = {value(v)}" for k, v in values.items())


def profile(minutes: float) -> str:
    """The land drive's segments repeated to ``minutes`` (then a hold to the end)."""
    land = tomllib.loads((ROOT / "examples/profiles/land-drive.toml").read_text())
    lap = sum(float(s.get("duration", 0.0)) for s in land["segment"])
    parts = [f"[initial]\n{_table(land['initial'])}\n"]
    total = 0.0
    while total + lap <= minutes * 60.0:
        parts += [f"[[segment]]\n{_table(s)}\n" for s in land["segment"]]
        total += lap
    if total < minutes * 60.0:
        parts.append(f'[[segment]]\ntype = "hold"\nduration = {minutes * 60.0 - total}\n')
    return "\n".join(parts)


def run(cmd: list[str]) -> tuple[float, float]:
    """Wall time [s] and peak resident memory [MiB] of the process ``cmd``."""
    start = time.perf_counter()
    child = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    if status != 0:
        raise SystemExit(f"bench/integrate_process.py: {cmd[1]} failed ({status})")
    return wall, usage.ru_maxrss / 1024.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--markdown", default=None)
    args = parser.parse_args(argv)
    schuler = str(Path(sys.executable).parent / "schuler")
    DATA.mkdir(parents=True, exist_ok=True)
    drive = DATA / f"drive-{args.minutes:g}"
    if not (drive / "imu.csv").exists():
        (DATA / "drive.toml").write_text(profile(args.minutes))
        subprocess.run(
            [schuler, "simulate", str(DATA / "drive.toml"), "-o", str(drive), "--rate",
             str(RATE), "--grade", "tactical", "--seed", "1", "--gnss-rate", "1",
             "--gnss-sigma", "1,2,0.1", "--lever-arm", "0.5,0,-1.2", "-q"],
            check=True, cwd=ROOT,
        )  # fmt: skip
    samples = sum(1 for line in (drive / "imu.csv").open() if line[:1].isdigit())
    out = DATA / "out"
    out.mkdir(exist_ok=True)
    init = drive / "truth.csv"
    navigate = [schuler, "navigate", str(drive / "imu.csv"), "--init", str(init),
                "-o", str(out / "nav.csv"), "-q"]  # fmt: skip
    common = [schuler, "integrate", str(drive / "imu.csv"), "--gnss", str(drive / "gnss.csv"),
              "--init", str(init), "--grade", "tactical", "--lever-arm", "0.5,0,-1.2",
              "-q"]  # fmt: skip
    jobs = {
        "schuler navigate": navigate,
        "schuler integrate (21 states)": [*common, "-o", str(out / "int.csv")],
        "schuler integrate --smooth": [*common, "--smooth", "-o", str(out / "smooth.csv")],
        # As many rows as navigate writes (one per update, 100 Hz): each row is an epoch of
        # the filter (a covariance propagation), the costly case.
        "schuler integrate --output-rate 100": [
            *common,
            "--output-rate",
            "100",
            "-o",
            str(out / "int100.csv"),
        ],  # fmt: skip
    }
    best: dict[str, float] = {}
    rss: dict[str, float] = {}
    for rep in range(args.reps):
        for name, cmd in jobs.items():
            wall, peak = run(cmd)
            best[name] = min(best.get(name, wall), wall)
            rss[name] = peak
            print(f"schuler-bench job={name!r} rep={rep} samples={samples} wall_s={wall:.3f} "
                  f"rate={samples / wall:.0f}", flush=True)  # fmt: skip
    base = best["schuler navigate"]
    rows = [
        "| process | wall [s] | samples/s | vs navigate | peak RSS [MiB] | target |",
        "|---|---|---|---|---|---|",
    ]
    for name, wall in best.items():
        ratio = base / wall
        target = (
            ""
            if name == "schuler navigate"
            else ("≥ 0.5: met" if ratio >= 0.5 else "≥ 0.5: NOT met")
        )
        rows.append(
            f"| {name} | {wall:.2f} | {samples / wall:,.0f} | {ratio:.2f} | {rss[name]:.0f} | "
            f"{target} |"
        )
    table = "\n".join(
        [
            f"{samples:,} IMU samples ({args.minutes:g} min at {RATE:g} Hz), 1 Hz GNSS, best of "
            f"{args.reps} (navigate writes a row per update, integrate one per second unless "
            "--output-rate)",
            "",
            *rows,
        ]  # fmt: skip
    )
    print(table)
    if args.markdown:
        Path(args.markdown).write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
