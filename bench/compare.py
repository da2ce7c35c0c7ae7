"""Side-by-side throughput of schuler and its peers on the same 1,000,000-sample file.

``make bench`` runs this after the cargo benches. It generates the workload of
``shared/research/performance.md`` once (``bench/workload.py``, under ``target/bench-data/``),
then measures, each in its own process so that the peak RSS is the measurement's own:

=====================  =====================================================================
Rust navigator         ``Navigator::push`` over the file's samples, read first with
                       ``schuler_io::read_imu`` (``crates/schuler/benches/navigation.rs``,
                       file mode), C-loop settings and defaults
Python batch call      ``schuler.navigation.navigate`` on arrays in memory (``bench/peers.py``)
schuler navigate       the whole CLI process, text in, CSV out, wall time from outside
C loop                 ``shared/bench/ref_strapdown.c`` compiled with ``gcc -O2``: ``bin`` mode
                       (inner loop, its own timer) and ``txt`` mode (whole process)
pyins                  its Numba kernel warm (JIT excluded) and its whole pipeline from a fresh
                       process (``read_csv``, increments, ``Integrator.integrate``, JIT included)
=====================  =====================================================================

Runs are paired as performance.md recommends: every inner-loop measurement is preceded by a C
``bin`` run, every whole-process one by a C ``txt`` run, and the ratio is taken pair by pair;
the figures are medians over the rounds (in-process measurements take the median of their own
passes first). Peak RSS comes from ``/usr/bin/time -f %M`` (else from ``os.wait4``, which also
counts this small parent's memory). The table goes to stdout and, as markdown, to
``target/bench-results.md`` (raw runs: ``target/bench-results.json``).

``python bench/compare.py [--rounds N] [--process-rounds N] [--no-spin] [--no-pyins]``
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "target" / "bench-data"
BUILD = ROOT / "target" / "bench"
RESULTS = ROOT / "target" / "bench-results.md"
CREF_SOURCE = ROOT.parent / "shared" / "bench" / "ref_strapdown.c"
SAMPLES = 1_000_000
GNU_TIME = Path("/usr/bin/time")

# The targets of the issue.
PYTHON_VS_RUST = 0.8  # the Python batch call within 20 % of the Rust navigator
CLI_VS_PYINS = 10.0  # the whole CLI at least 10x faster than pyins' whole pipeline
FLAT_MEMORY = 1.10  # "about equal": peak RSS of the longer file within 10 % (or 5 MiB)
FLAT_MEMORY_MIB = 5.0
# The C loop's settings; the C loop writes ten numbers per sample, so the CLI writes the
# contract's ten columns too (--no-parameters; the parameters are on by default).
CLI_ALGORITHM = [
    "--no-parameters",
    "--format",
    "text",
    "--coning",
    "previous",
    "--samples",
    "1",
    "--earth-terms",
    "start",
    "--position",
    "lat-lon",
    "-q",
]


@dataclass
class Run:
    """One child process: its wall time [s], peak RSS [MiB] and what it printed."""

    wall: float
    rss_mib: float
    stdout: str


def measure(cmd: list[str], env: dict[str, str] | None = None) -> Run:
    """Run ``cmd`` in its own process; wall time from outside, peak RSS of that process."""
    full_env = {**os.environ, **(env or {})}
    with tempfile.TemporaryDirectory() as tmp:
        rss_file = Path(tmp) / "rss"
        out_path, err_path = Path(tmp) / "out", Path(tmp) / "err"
        wrapped = cmd
        if GNU_TIME.exists():
            wrapped = [str(GNU_TIME), "-f", "%M", "-o", str(rss_file), *cmd]
        with open(out_path, "wb") as out, open(err_path, "wb") as err:
            start = time.perf_counter()
            child = subprocess.Popen(wrapped, stdout=out, stderr=err, env=full_env, cwd=ROOT)
            _, status, usage = os.wait4(child.pid, 0)
            wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        stdout = out_path.read_text()
        if child.returncode != 0:
            tail = err_path.read_text()[-2000:]
            raise RuntimeError(f"{' '.join(cmd)} exited with {child.returncode}:\n{tail}")
        if rss_file.exists():
            rss_kib = float(rss_file.read_text().split()[-1])
        else:
            rss_kib = float(usage.ru_maxrss)
    return Run(wall, rss_kib / 1024.0, stdout)


def fields(stdout: str, prefix: str) -> list[dict[str, str]]:
    """The ``key=value`` fields of every line that starts with ``prefix``."""
    return [
        dict(re.findall(r"(\w+)=(\S+)", line))
        for line in stdout.splitlines()
        if line.startswith(prefix)
    ]


def median(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


@dataclass
class Series:
    """The runs of one measurement: rates [samples/s], peak RSS [MiB], paired ratios."""

    rates: list[float] = field(default_factory=list)
    rss: list[float] = field(default_factory=list)
    vs_c: list[float] = field(default_factory=list)
    extra: list[dict[str, str]] = field(default_factory=list)

    def add(self, rate: float, rss: float, c_rate: float | None, extra=None) -> None:
        self.rates.append(rate)
        self.rss.append(rss)
        if c_rate:
            self.vs_c.append(rate / c_rate)
        if extra:
            self.extra.append(extra)


class Bench:
    """The whole comparison: build, generate, measure, report."""

    def __init__(self, args: argparse.Namespace):
        self.args = args
        self.python = sys.executable
        self.schuler = str(Path(self.python).parent / "schuler")
        self.series: dict[str, Series] = {}
        self.pairs: dict[str, list[float]] = {}
        self.notes: list[str] = []

    def log(self, message: str) -> None:
        print(f"bench/compare.py: {message}", file=sys.stderr, flush=True)

    def s(self, key: str) -> Series:
        return self.series.setdefault(key, Series())

    # -- preparation -----------------------------------------------------------------------

    def prepare(self) -> None:
        sets = [f"rest={SAMPLES}:csv", f"quarter={SAMPLES // 4}", f"long={4 * SAMPLES}"]
        if self.args.spin:
            sets.append(f"spin={SAMPLES}:spin")
        cmd = [self.python, str(ROOT / "bench" / "workload.py"), str(DATA)]
        subprocess.run(cmd + [a for s in sets for a in ("--set", s)], check=True, cwd=ROOT)
        self.manifest = json.loads((DATA / "manifest.json").read_text())
        (DATA / "out").mkdir(exist_ok=True)
        BUILD.mkdir(parents=True, exist_ok=True)
        if not CREF_SOURCE.exists():
            raise SystemExit(f"bench/compare.py: {CREF_SOURCE} not found (../shared/bench)")
        self.cref = BUILD / "cref"
        if not self.cref.exists() or self.cref.stat().st_mtime < CREF_SOURCE.stat().st_mtime:
            self.log(f"gcc -O2 {CREF_SOURCE}")
            subprocess.run(
                ["gcc", "-O2", "-o", str(self.cref), str(CREF_SOURCE), "-lm"], check=True
            )
        self.log("building the navigator bench (cargo bench --no-run)")
        built = subprocess.run(
            ["cargo", "bench", "-p", "schuler", "--bench", "navigation", "--no-run"]
            + ["--message-format=json"],
            check=True,
            cwd=ROOT,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.rust_bench = next(
            message["executable"]
            for message in map(json.loads, built.stdout.splitlines())
            if message.get("reason") == "compiler-artifact"
            and message.get("target", {}).get("name") == "navigation"
            and message.get("executable")
        )
        self.pyins = self.args.pyins
        if self.pyins:
            probe = subprocess.run(
                [self.python, "-c", "import pyins, numba, pandas"], capture_output=True
            )
            if probe.returncode != 0:
                self.pyins = False
                self.notes.append(
                    "pyins was not measured: `pip install -r requirements-dev.txt` "
                    "(`make bench` does it)."
                )

    def file(self, name: str, kind: str) -> str:
        return str(ROOT / self.manifest["sets"][name]["files"][kind])

    # -- single measurements ---------------------------------------------------------------

    def c_loop(self, name: str) -> tuple[float, Run]:
        """The C loop's inner rate (median of its 3 passes) on set ``name``."""
        run = measure([str(self.cref), "bin", self.file(name, "f64"), "3"])
        passes = fields(run.stdout, "cref-bin")
        rates = [int(p["samples"]) / float(p["loop_s"]) for p in passes]
        if name == "rest":
            self.c_dh = float(passes[-1]["dh"])
        return median(rates), run

    def c_text(self) -> tuple[float, Run]:
        """The C loop's whole ``txt`` process (parse text, navigate, write text)."""
        run = measure([str(self.cref), "txt", self.file("rest", "txt"), str(DATA / "out/c.txt")])
        samples = int(fields(run.stdout, "cref-txt")[0]["samples"])
        return samples / run.wall, run

    def inner_round(self, name: str) -> None:
        suffix = "" if name == "rest" else f" {name}"
        c_rate, c_run = self.c_loop(name)
        self.s("c loop" + suffix).add(c_rate, c_run.rss_mib, c_rate)
        run = measure(
            [self.rust_bench],
            env={"SCHULER_BENCH_FILE": self.file(name, "txt"), "SCHULER_BENCH_REPS": "3"},
        )
        rust = {
            p["config"]: p for p in fields(run.stdout, "schuler-bench") if p["pass"] == "median"
        }
        for config in ("c_reference", "default", "c_reference_run", "c_reference_reused"):
            self.s(f"rust {config}{suffix}").add(
                float(rust[config]["rate"]), run.rss_mib, c_rate, rust[config]
            )
        c_rate, c_run = self.c_loop(name)
        self.s("c loop" + suffix).add(c_rate, c_run.rss_mib, c_rate)
        run = measure([self.python, "bench/peers.py", "batch", self.file(name, "f64")])
        batch = {
            p["config"]: p for p in fields(run.stdout, "schuler-bench") if p["rep"] == "median"
        }
        for config in ("c_reference", "default"):
            rate = float(batch[config]["rate"])
            self.s(f"python {config}{suffix}").add(rate, run.rss_mib, c_rate, batch[config])
            rust_rate = float(rust[config]["rate"])
            self.pairs.setdefault(f"python/rust {config}{suffix}", []).append(rate / rust_rate)
        rate = float(batch["c_reference_out"]["rate"])
        self.s(f"python c_reference_out{suffix}").add(
            rate, run.rss_mib, c_rate, batch["c_reference_out"]
        )
        self.pairs.setdefault(f"python/rust c_reference_out{suffix}", []).append(
            rate / float(rust["c_reference_reused"]["rate"])
        )
        run_rate = float(rust["c_reference_run"]["rate"])
        python_rate = float(batch["c_reference"]["rate"])
        self.pairs.setdefault(f"python/rust run{suffix}", []).append(python_rate / run_rate)
        if self.pyins and name == "rest":
            c_rate, c_run = self.c_loop(name)
            self.s("c loop").add(c_rate, c_run.rss_mib, c_rate)
            run = measure([self.python, "bench/peers.py", "pyins-kernel", self.file(name, "f64")])
            kernel = [p for p in fields(run.stdout, "schuler-bench") if p["rep"] == "median"][0]
            self.s("pyins kernel").add(float(kernel["rate"]), run.rss_mib, c_rate, kernel)

    def cli(self, name: str) -> Run:
        """The whole ``schuler navigate`` process on set ``name`` (text in, CSV out)."""
        return measure(
            [self.schuler, "navigate", self.file(name, "txt"), "--init", str(DATA / "init.toml")]
            + ["-o", str(DATA / f"out/nav-{name}.csv"), *CLI_ALGORITHM]
        )

    def process_round(self, first: bool) -> None:
        c_rate, c_run = self.c_text()
        self.s("c txt").add(c_rate, c_run.rss_mib, c_rate)
        run = self.cli("rest")
        cli_rate = SAMPLES / run.wall
        self.s("cli").add(cli_rate, run.rss_mib, c_rate)
        run = self.cli("quarter")
        self.s("cli quarter").add(SAMPLES // 4 / run.wall, run.rss_mib, None)
        if first:  # 4x the file, once: 20,000 s free inertial, the height diverges; RSS counts
            run = self.cli("long")
            self.s("cli long").add(4 * SAMPLES / run.wall, run.rss_mib, None)
        if self.pyins:
            c_rate, c_run = self.c_text()
            self.s("c txt").add(c_rate, c_run.rss_mib, c_rate)
            run = measure(
                [self.python, "bench/peers.py", "pyins-pipeline", self.file("rest", "csv")]
            )
            stages = fields(run.stdout, "schuler-bench")[0]
            rate = int(stages["samples"]) / run.wall
            self.s("pyins pipeline").add(rate, run.rss_mib, c_rate, stages)
            self.pairs.setdefault("cli/pyins", []).append(cli_rate / rate)

    def run(self) -> None:
        self.prepare()
        start = time.perf_counter()
        for r in range(max(self.args.rounds, self.args.process_rounds)):
            self.log(f"round {r + 1}")
            if r < self.args.rounds:
                self.inner_round("rest")
                if self.args.spin:
                    self.inner_round("spin")
            if r < self.args.process_rounds:
                self.process_round(first=r == 0)
        self.elapsed = time.perf_counter() - start

    # -- the report ------------------------------------------------------------------------

    def row(self, key: str, tool: str, what: str, c_kind: str, target: str, met: str) -> list[str]:
        s = self.series[key]
        rate = median(s.rates)
        spread = f"{min(s.rates) / 1e6:.2f}–{max(s.rates) / 1e6:.2f} M"
        vs_c = f"{median(s.vs_c):.2f}× {c_kind}" if s.vs_c else "–"
        rss = f"{median(s.rss):.0f}"
        return [tool, what, f"{rate / 1e6:.2f} M", spread, vs_c, rss, target, met]

    def table(self) -> tuple[list[str], list[list[str]]]:
        header = ["tool", "what", "samples/s", "range", "vs C (paired)", "peak RSS MiB"]
        header += ["target", "met"]
        rows: list[list[str]] = []

        def yes(ok: bool, detail: str) -> str:
            return ("**yes**" if ok else "**NO**") + f" ({detail})"

        rust = median(self.series["rust c_reference"].vs_c)
        rows.append(
            self.row(
                "c loop",
                "C loop (gcc -O2)",
                "`cref bin`, inner loop (its own timer)",
                "C loop",
                "reference",
                "–",
            )
        )
        rows.append(
            self.row(
                "rust c_reference",
                "Rust navigator",
                "`Navigator::push`, C-loop settings",
                "C loop",
                "≥ C loop",
                yes(rust >= 1.0, f"{rust:.2f}×"),
            )
        )
        rows.append(
            self.row(
                "rust default",
                "Rust navigator",
                "`Navigator::push`, defaults (optimal 2-sample, midpoint, C_e^n)",
                "C loop",
                "–",
                "–",
            )
        )
        py_run = median(self.pairs["python/rust run"])
        rows.append(
            self.row(
                "rust c_reference_run",
                "Rust navigator",
                "`Navigator::push_all`, C-loop settings, every state into a new `Vec` (allocation "
                "timed)",
                "C loop",
                "–",
                f"(Python batch = {py_run:.2f}× this)",
            )
        )
        rows.append(
            self.row(
                "rust c_reference_reused",
                "Rust navigator",
                "`Navigator::push_all`, C-loop settings, every state into a reused buffer",
                "C loop",
                "–",
                "–",
            )
        )
        py = median(self.pairs["python/rust c_reference"])
        rows.append(
            self.row(
                "python c_reference",
                "Python batch call",
                "`navigate(..., Config.c_reference())`, arrays in memory, fresh output arrays",
                "C loop",
                "≥ 0.8 × Rust doing the same (`run` into a new `Vec`)",
                yes(py_run >= PYTHON_VS_RUST, f"{py_run:.2f}× that; {py:.2f}× `push`"),
            )
        )
        py_out = median(self.pairs["python/rust c_reference_out"])
        rows.append(
            self.row(
                "python c_reference_out",
                "Python batch call",
                "the same into reused output arrays (`out=`, e.g. a Monte Carlo loop)",
                "C loop",
                "≥ 0.8 × Rust doing the same (`run` into a reused buffer)",
                yes(py_out >= PYTHON_VS_RUST, f"{py_out:.2f}× that"),
            )
        )
        py_default = median(self.pairs["python/rust default"])
        rows.append(
            self.row(
                "python default",
                "Python batch call",
                "`navigate(...)`, defaults (2 samples per update)",
                "C loop",
                "–",
                f"({py_default:.2f}× Rust)",
            )
        )
        if "pyins kernel" in self.series:
            rows.append(
                self.row(
                    "pyins kernel",
                    "pyins 1.0.1",
                    "Numba kernel `integrate`, warm (JIT excluded)",
                    "C loop",
                    "–",
                    "–",
                )
            )
        if self.args.spin:
            for key, tool, what in [
                ("c loop spin", "C loop (gcc -O2)", "spin set, inner loop"),
                ("rust c_reference spin", "Rust navigator", "spin set, C-loop settings"),
                ("rust default spin", "Rust navigator", "spin set, defaults"),
                ("python c_reference spin", "Python batch call", "spin set, C-loop settings"),
            ]:
                if key == "rust c_reference spin":
                    r = median(self.series[key].vs_c)
                    target, met = "≥ C loop", yes(r >= 1.0, f"{r:.2f}×")
                elif key == "python c_reference spin":
                    r = median(self.pairs["python/rust c_reference spin"])
                    target, met = "–", f"({r:.2f}× `push`)"
                else:
                    target, met = ("reference", "–") if key.startswith("c ") else ("–", "–")
                rows.append(self.row(key, tool, what, "C loop", target, met))
        rows.append(
            self.row(
                "c txt",
                "C loop (gcc -O2)",
                "`cref txt`: whole process, parse text, navigate, write text",
                "C txt",
                "reference",
                "–",
            )
        )
        cli = median(self.series["cli"].vs_c)
        met = yes(cli >= 1.0, f"{cli:.2f}× C txt")
        if "cli/pyins" in self.pairs:
            vs_pyins = median(self.pairs["cli/pyins"])
            ok = cli >= 1.0 and vs_pyins >= CLI_VS_PYINS
            met = yes(ok, f"{cli:.2f}× C txt, {vs_pyins:.1f}× pyins")
        rows.append(
            self.row(
                "cli",
                "schuler navigate",
                "whole process: Python start-up, text in, navigate, CSV out",
                "C txt",
                "≥ C txt and ≥ 10 × pyins pipeline",
                met,
            )
        )
        if "pyins pipeline" in self.series:
            rows.append(
                self.row(
                    "pyins pipeline",
                    "pyins 1.0.1",
                    "whole process: import, `read_csv`, increments, `integrate` (JIT included)",
                    "C txt",
                    "–",
                    "–",
                )
            )
        full = median(self.series["cli"].rss)
        quarter = median(self.series["cli quarter"].rss)
        long = median(self.series["cli long"].rss)
        low = min(quarter, full)
        flat = max(full, long) <= max(low * FLAT_MEMORY, low + FLAT_MEMORY_MIB)
        rows.append(
            self.row(
                "cli long",
                "schuler navigate",
                f"memory check: the same on {4 * SAMPLES:,} samples (4x the file, one run)",
                "C txt",
                "peak RSS flat in the file length",
                yes(flat, f"{quarter:.0f} / {full:.0f} / {long:.0f} MiB for 250 k / 1 M / 4 M"),
            )
        )
        return header, rows

    def versions(self) -> str:
        probe = subprocess.run(
            [
                self.python,
                "-c",
                "import importlib.metadata as m\n"
                "for p in ('numpy', 'numba', 'pandas', 'python-ins', 'schuler'):\n"
                "    try: print(p, m.version(p))\n"
                "    except m.PackageNotFoundError: print(p, 'absent')",
            ],
            capture_output=True,
            text=True,
        )
        tools = []
        for cmd in (["gcc", "--version"], ["rustc", "--version"]):
            found = shutil.which(cmd[0])
            out = subprocess.run(cmd, capture_output=True, text=True).stdout if found else ""
            tools.append(out.splitlines()[0] if out else f"{cmd[0]} absent")
        python = f"CPython {platform.python_version()}"
        return "; ".join(tools + [python] + probe.stdout.strip().splitlines())

    def report(self) -> str:
        header, rows = self.table()
        widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

        def line(cells: list[str]) -> str:
            return "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)) + " |"

        table = [line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
        table += [line(r) for r in rows]
        m = self.manifest
        commit = (
            subprocess.run(
                ["git", "describe", "--always", "--dirty"], capture_output=True, text=True, cwd=ROOT
            ).stdout.strip()
            or "unknown (not a git checkout)"
        )
        sanity = [f"C loop dh {self.c_dh * 1e3:.2f} mm"]
        for key, label in [("rust c_reference", "Rust"), ("python c_reference", "Python")]:
            h = self.series[key].extra[-1].get("h_end")
            if h:
                sanity.append(f"{label} dh {float(h) - m['h']:.1f} m")
        if "pyins kernel" in self.series:
            h = self.series["pyins kernel"].extra[-1]["h_end"]
            sanity.append(f"pyins dh {(float(h) - m['h']) * 100:.2f} cm")
        rest = m["sets"]["rest"]
        text = [
            "# schuler: side-by-side throughput (`make bench`, `bench/compare.py`)",
            "",
            f"{datetime.datetime.now().isoformat(timespec='seconds')}, commit {commit}, "
            f"{os.cpu_count()} cores ({platform.processor() or platform.machine()}); "
            f"{self.versions()}.",
            "",
            f"Workload (research/performance.md): {rest['samples']:,} exact samples at "
            f"{m['rate_hz']} Hz at rest, level, heading north, lat {m['lat_deg']}°, "
            f"lon {m['lon_deg']}°, h {m['h']} m; g = {m['g_generator']!r} m/s² (the C loop's "
            f"Somigliana × (1 − 2h/a); schuler's WGS-84 normal gravity there is "
            f"{m['g_schuler']!r}). Text file {rest['bytes']['txt'] / 1e6:.0f} MB, raw f64 "
            f"{rest['bytes']['f64'] / 1e6:.0f} MB, pyins CSV {rest['bytes']['csv'] / 1e6:.0f} MB."
            + (
                " Spin set: the same spinning at 30°/s about the vertical."
                if self.args.spin
                else ""
            ),
            "",
            f"Medians of {self.args.rounds} rounds (inner loops; each a median of 3 passes in its "
            f"process) and {self.args.process_rounds} rounds (whole processes). *vs C*: the "
            "tool's rate over that of the C run just before it (`C loop` = `cref bin` inner "
            "loop, `C txt` = `cref txt` whole process), median of the pairs; above 1 is faster. "
            "Python/Rust and CLI/pyins ratios are taken within each round. Peak RSS is the "
            "whole process's: the Rust bench holds the whole file (and, for its `run` row, every "
            "state), the Python batch process the input arrays and the returned states.",
            "",
            *table,
            "",
            f"Sanity after 5,000 s: {', '.join(sanity)} (schuler's free vertical channel "
            "drifts because its gravity model is not the generator's; the timing is unaffected).",
        ]
        if "pyins pipeline" in self.series:
            st = self.series["pyins pipeline"].extra
            keys = ["import_s", "read_csv_s", "increments_s", "integrate_s"]
            parts = [f"{k[:-2]} {median([float(x[k]) for x in st]):.2f} s" for k in keys]
            text += ["", f"pyins pipeline stages (medians): {', '.join(parts)}."]
        text += [f"\n{note}" for note in self.notes]
        text += ["", f"Measured in {self.elapsed:.0f} s."]
        return "\n".join(text) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5, help="inner-loop rounds (default 5)")
    parser.add_argument(
        "--process-rounds", type=int, default=3, help="whole-process rounds (default 3)"
    )
    parser.add_argument("--no-spin", dest="spin", action="store_false", help="skip the spin set")
    parser.add_argument("--no-pyins", dest="pyins", action="store_false", help="skip pyins")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    bench = Bench(args)
    bench.run()
    report = bench.report()
    print(report)
    args.output.write_text(report)
    raw = {key: vars(series) for key, series in bench.series.items()}
    args.output.with_suffix(".json").write_text(
        json.dumps({"series": raw, "pairs": bench.pairs}, indent=2)
    )
    bench.log(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
