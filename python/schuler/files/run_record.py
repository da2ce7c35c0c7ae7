"""The run record: what produced a navigation file, written beside it.

``schuler navigate -o out/nav.csv`` also writes ``out/nav.run.json``: the program and its version,
the command line, the input file as read (format, kind, axes), the initial state (and the
alignment that gave it), the navigator's configuration, whether a calibration was applied, and
the run's summary (samples, rows, warnings, the self-test's flags). ``schuler report`` shows it
as the run's configuration, so a report says how its numbers were made.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from .tables import atomic_path, json_ready


def record_path(nav: str | Path) -> Path:
    """``nav.csv`` (or ``nav.parquet``, ``nav.csv.gz``) -> ``nav.run.json`` beside it."""
    nav = Path(nav)
    name = nav.name.split(".")[0] or nav.name
    return nav.with_name(f"{name}.run.json")


def beside(nav: str | Path, what: str) -> Path:
    """``nav.csv`` -> ``nav.WHAT.csv`` beside it (``schuler integrate``'s ``innovations`` and
    ``smoothed`` files)."""
    nav = Path(nav)
    name = nav.name.split(".")[0] or nav.name
    return nav.with_name(f"{name}.{what}.csv")


def state_record(state: Any) -> dict[str, float | list[float]]:
    """A state row ``(t, lat, lon, h, v_n, v_e, v_d, q_nb)`` in the units of the files."""
    import numpy as np

    from ..rotation import dcm_from_quat, euler_angles

    row = np.asarray(state, dtype=np.float64)
    heading, pitch, roll = np.degrees(euler_angles(dcm_from_quat(row[7:11]).T))
    return {
        "t": float(row[0]),
        "lat_deg": math.degrees(row[1]),
        "lon_deg": math.degrees(row[2]),
        "h": float(row[3]),
        "v_ned": [float(v) for v in row[4:7]],
        "roll_deg": float(roll),
        "pitch_deg": float(pitch),
        "heading_deg": float(heading) % 360.0,
    }


def write_run_record(nav: str | Path, **fields: Any) -> Path:
    """Write the record of the run that produced ``nav`` (atomically) and return its path."""
    from .. import __version__

    record = {
        "program": f"schuler {__version__}",
        "command": " ".join(["schuler", *sys.argv[1:]]),
        "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "output": str(nav),
        **fields,
    }
    path = record_path(nav)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(json_ready(record), indent=2) + "\n")
    return path


def read_run_record(nav: str | Path) -> dict[str, Any] | None:
    """The record beside ``nav``, or None when there is none (or it is not JSON)."""
    path = record_path(nav)
    try:
        loaded = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return loaded if isinstance(loaded, dict) else None


def report_rows(record: dict[str, Any]) -> list[tuple[str, str]]:
    """The record as (label, text) rows for a report's configuration table."""
    rows: list[tuple[str, str]] = [("command", str(record.get("command", "")))]
    rows.append(("program", str(record.get("program", ""))))
    source = record.get("input") or {}
    if source:
        rows.append(
            (
                "input",
                f"{source.get('path')} ({source.get('format')} {source.get('kind')}, "
                f"{source.get('axes')} axes)",
            )
        )
    config = record.get("navigation") or {}
    if config:
        text = ", ".join(f"{k} {v}" for k, v in config.items() if v is not None)
        rows.append(("navigator", text))
    rows.append(("calibration", str(record.get("calibration") or "none")))
    alignment = record.get("alignment")
    if alignment:
        rows.append(
            (
                "alignment",
                f"{alignment.get('method', '')} on {alignment.get('t0', 0):g}.."
                f"{alignment.get('t1', 0):g} s: heading {alignment.get('heading_deg', 0):.4f} "
                f"+- {alignment.get('heading_sigma_deg', 0):.4f} deg, pitch "
                f"{alignment.get('pitch_deg', 0):.4f}, roll {alignment.get('roll_deg', 0):.4f} deg",
            )
        )
    initial = record.get("initial_state")
    if initial:
        rows.append(
            (
                "initial state",
                f"t {initial['t']:g} s, {initial['lat_deg']:.7f} deg, {initial['lon_deg']:.7f} "
                f"deg, {initial['h']:.2f} m, heading {initial['heading_deg']:.4f} deg",
            )
        )
    summary = record.get("summary") or {}
    if summary and "gnss_used" in summary:  # schuler integrate's
        rows.append(
            (
                "run",
                f"{summary.get('samples')} samples, {summary.get('rows')} rows, "
                f"{summary.get('gnss_used')} GNSS fixes used, {summary.get('gnss_in_outages')} "
                f"left out in outages, {len(summary.get('warnings') or [])} warnings, "
                f"{record.get('elapsed_s', 0):.2f} s",
            )
        )
    elif summary:
        rows.append(
            (
                "run",
                f"{summary.get('samples_used')} samples used, {summary.get('updates')} rows, "
                f"{len(summary.get('warnings') or [])} warnings, "
                f"{(summary.get('flags') or {}).get('samples', 0)} samples flagged by the "
                f"self-test, {record.get('elapsed_s', 0):.2f} s",
            )
        )
    return rows


__all__ = [
    "beside",
    "read_run_record",
    "record_path",
    "report_rows",
    "state_record",
    "write_run_record",
]
