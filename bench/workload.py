"""The benchmark workload of ``shared/research/performance.md``, written once in every input
format of the tools that ``bench/compare.py`` compares.

A body at rest on the rotating Earth, level, heading north, at lat 30 deg, lon 114 deg, h 20 m,
sampled at 200 Hz; the increments are exact (closed form) over each interval ``(t - dt, t]``:

* ``dtheta_b = omega_ie_b dt = [Omega cos(lat), 0, -Omega sin(lat)] dt`` (the gyro senses Earth
  rate only), ``dv_b = [0, 0, -g] dt`` (the accelerometer senses plumb-bob gravity), body FRD;
* ``Omega = 7.292115e-5 rad/s``; ``g`` is the C reference loop's gravity, Somigliana's WGS-84
  normal gravity on the ellipsoid times ``(1 - 2 h / a)`` (``GE = 9.7803253359``,
  ``k = 0.00193185265241``), 9.793185851611582 m/s^2 here. schuler's own WGS-84 normal gravity
  has the second-order free-air factor and is a few 1e-7 m/s^2 off this value (the manifest
  records both): the increments are exact for the C loop and pyins, not to the bit for schuler,
  whose free vertical channel therefore drifts by hundreds of metres in 5,000 s. That changes
  no timing.

The "spin" set (timing only) is the same spot spinning about the vertical at 30 deg/s, heading
``r t``: ``dtheta_b = [Omega cos(lat) (sin r t1 - sin r t0) / r, Omega cos(lat) (cos r t1 -
cos r t0) / r, (r - Omega sin(lat)) dt]``, ``dv_b`` unchanged.

Time stamps are ``t_k = k / 200`` s for ``k = 1..n`` (the initial state is at ``t = 0``). Files
(``DIR/NAME.*``): ``.txt`` the 7-column whitespace text ``t dtheta(3) dv(3)`` (the C loop's
``txt`` mode, ``schuler navigate --format text``, the Rust bench's file mode), ``.f64`` the same
numbers as raw little-endian float64 rows of 7 (the C loop's ``bin`` mode, the in-memory
measurements), ``.csv`` a pandas CSV ``time,gyro_x..z,accel_x..z`` of increment-type readings
(pyins); plus ``init.toml``, the initial state for ``schuler navigate --init``. Every number is
written as its shortest round-trip decimal, so that every file holds the same float64 values.

Run ``python bench/workload.py DIR --samples N [--spin] [--sets NAME=N ...]``; it writes
``DIR/manifest.json`` and regenerates nothing that the manifest says is already there.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

VERSION = 1
RATE_HZ = 200
LAT_DEG, LON_DEG, H = 30.0, 114.0, 20.0
OMEGA = 7.292115e-5
A_WGS84 = 6378137.0
E2_WGS84 = 6.69437999014e-3
GE = 9.7803253359
K_SOMIGLIANA = 0.00193185265241
SPIN_DEG_S = 30.0
CSV_HEADER = "time,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n"
LINES_PER_CHUNK = 100_000


def c_loop_gravity(lat: float, h: float) -> float:
    """The gravity of ``ref_strapdown.c`` (and pyins): Somigliana times ``(1 - 2 h / a)``."""
    s2 = math.sin(lat) ** 2
    return GE * (1 + K_SOMIGLIANA * s2) / math.sqrt(1 - E2_WGS84 * s2) * (1 - 2 * h / A_WGS84)


def increments(n: int, spin_rad_s: float) -> np.ndarray:
    """The ``(n, 7)`` rows ``t, dtheta_b, dv_b`` of the workload (module docs)."""
    lat = math.radians(LAT_DEG)
    dt = 1.0 / RATE_HZ
    g = c_loop_gravity(lat, H)
    k = np.arange(1, n + 1, dtype=np.float64)
    rows = np.zeros((n, 7))
    rows[:, 0] = k / RATE_HZ
    if spin_rad_s == 0.0:
        rows[:, 1] = OMEGA * math.cos(lat) * dt
        rows[:, 3] = -OMEGA * math.sin(lat) * dt
    else:
        p0, p1 = spin_rad_s * (k - 1) / RATE_HZ, spin_rad_s * k / RATE_HZ
        rows[:, 1] = OMEGA * math.cos(lat) * (np.sin(p1) - np.sin(p0)) / spin_rad_s
        rows[:, 2] = OMEGA * math.cos(lat) * (np.cos(p1) - np.cos(p0)) / spin_rad_s
        rows[:, 3] = (spin_rad_s - OMEGA * math.sin(lat)) * dt
    rows[:, 6] = -g * dt
    return rows


def _lines(rows: np.ndarray, sep: str, constant: bool) -> str:
    """Rows as text, every number its shortest round-trip decimal (``repr``)."""
    if constant:  # every column but t is the same on every row: format it once
        tail = sep + sep.join(repr(float(x)) for x in rows[0, 1:]) + "\n"
        return "".join(repr(t) + tail for t in rows[:, 0].tolist())
    return "".join(sep.join(map(repr, row)) + "\n" for row in rows.tolist())


def write_set(directory: Path, name: str, n: int, spin_rad_s: float, csv: bool) -> dict:
    """Write ``name.txt``, ``name.f64`` (and ``name.csv``) of ``n`` samples; their manifest."""
    files = {"txt": directory / f"{name}.txt", "f64": directory / f"{name}.f64"}
    if csv:
        files["csv"] = directory / f"{name}.csv"
    handles = {kind: open(path, "wb") for kind, path in files.items()}
    try:
        if csv:
            handles["csv"].write(CSV_HEADER.encode())
        rows = increments(n, spin_rad_s)
        for start in range(0, n, LINES_PER_CHUNK):
            chunk = rows[start : start + LINES_PER_CHUNK]
            handles["f64"].write(np.ascontiguousarray(chunk, dtype="<f8").tobytes())
            handles["txt"].write(_lines(chunk, " ", spin_rad_s == 0.0).encode())
            if csv:
                handles["csv"].write(_lines(chunk, ",", spin_rad_s == 0.0).encode())
    finally:
        for handle in handles.values():
            handle.close()
    return {
        "samples": n,
        "spin_deg_s": math.degrees(spin_rad_s),
        "files": {kind: str(path) for kind, path in files.items()},
        "bytes": {kind: path.stat().st_size for kind, path in files.items()},
    }


def write_init(path: Path) -> None:
    """The initial state (``t = 0``, at rest, level, heading north) as an ``[initial]`` table."""
    path.write_text(
        "# bench/workload.py: the initial state of research/performance.md's workload\n"
        "[initial]\n"
        "t = 0.0\n"
        f"lat_deg = {LAT_DEG!r}\n"
        f"lon_deg = {LON_DEG!r}\n"
        f"h = {H!r}\n"
        "v_ned = [0.0, 0.0, 0.0]\n"
        "roll_deg = 0.0\n"
        "pitch_deg = 0.0\n"
        "heading_deg = 0.0\n"
    )


def schuler_gravity(lat: float, h: float) -> float | None:
    """schuler's WGS-84 normal gravity at the spot, when the package is importable."""
    try:
        from schuler import earth
    except ImportError:
        return None
    return float(np.asarray(earth.normal_gravity(lat, h)).reshape(-1)[0])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("directory", type=Path)
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=N[:spin][:csv]",
        help="a data set: name, samples, optionally spinning and with the pyins CSV",
    )
    args = parser.parse_args(argv)
    directory: Path = args.directory
    directory.mkdir(parents=True, exist_ok=True)
    manifest_path = directory / "manifest.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    if manifest.get("version") != VERSION:
        manifest = {"version": VERSION, "sets": {}}
    lat = math.radians(LAT_DEG)
    manifest.update(
        rate_hz=RATE_HZ,
        lat_deg=LAT_DEG,
        lon_deg=LON_DEG,
        h=H,
        omega_ie=OMEGA,
        g_generator=c_loop_gravity(lat, H),
        g_schuler=schuler_gravity(lat, H),
        init=str(directory / "init.toml"),
    )
    write_init(directory / "init.toml")
    for spec in args.set:
        name, _, rest = spec.partition("=")
        parts = rest.split(":")
        n = int(parts[0])
        spin = math.radians(SPIN_DEG_S) if "spin" in parts[1:] else 0.0
        csv = "csv" in parts[1:]
        old = manifest["sets"].get(name)
        wanted = {"samples": n, "spin_deg_s": math.degrees(spin), "csv": csv}
        if old is not None and all(old.get(k) == v for k, v in wanted.items()):
            if all(Path(p).exists() for p in old["files"].values()):
                continue
        print(f"bench/workload.py: writing {name} ({n} samples)", file=sys.stderr)
        entry = write_set(directory, name, n, spin, csv)
        entry["csv"] = csv
        manifest["sets"][name] = entry
        manifest_path.write_text(json.dumps(manifest, indent=2))
    manifest_path.write_text(json.dumps(manifest, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
