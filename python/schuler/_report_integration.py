"""The part of ``schuler report`` for an integrated run (``schuler integrate``'s output, told
apart by its one-sigma columns): the track with the GNSS fixes, the errors against a truth
inside the filter's +-3 sigma envelopes, the innovations with the gate's verdicts and the
estimated sensor errors with their sigmas; the GNSS outages shaded in every plot against time.
The run record beside the output says where the GNSS file and the innovations file are, and
which outages were forced.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .files import NavigationData

SENSOR_BLOCKS = (
    ("gyro_bias", "dph", "gyro bias [deg/h]"),
    ("accel_bias", "ug", "accelerometer bias [ug]"),
    ("gyro_scale", "ppm", "gyro scale factor [ppm]"),
    ("accel_scale", "ppm", "accelerometer scale factor [ppm]"),
)
"""The sensor-error columns of ``schuler integrate``'s output: name, unit suffix, axis label."""


def is_integrated(columns: dict[str, np.ndarray]) -> bool:
    """Whether a navigation file's columns are ``schuler integrate``'s."""
    return "sigma_north_m" in columns and "updated" in columns


def outage_windows(text: str | None, t0: float, t1: float) -> list[tuple[float, float]]:
    """The windows of ``START:LENGTH:EVERY`` [s] that overlap ``[t0, t1]``."""
    if not text:
        return []
    start, length, every = (float(x) for x in text.split(":"))
    last = math.floor((t1 - start) / every) if math.isfinite(every) else 0
    starts = [start + k * every if k else start for k in range(max(last, -1) + 1)]  # 0 * inf
    windows = [(a, a + length) for a in starts]
    return [(a, b) for a, b in windows if b > t0 and a < t1]


def _shade(ax: Any, windows: list[tuple[float, float]]) -> None:
    for a, b in windows:
        ax.axvspan(a / 60, b / 60, color="0.88", lw=0)


def _fixes(path: str | Path) -> np.ndarray | None:
    """The fixes' ``(t, lat, lon)`` [s, rad] of a contract GNSS CSV (None for the other
    formats, or a file that is not there)."""
    from .files import open_text

    try:
        with open_text(Path(path)) as f:
            lines = [line for line in f if line.strip() and not line.startswith("#")]
    except OSError:
        return None
    header = lines[0].strip().split(",") if lines else []
    if not {"t", "lat", "lon"} <= set(header):
        return None
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    cols = [header.index(c) for c in ("t", "lat", "lon")]
    return np.column_stack([data[:, cols[0]], np.radians(data[:, cols[1:]])])


def _innovations(path: Path) -> dict[str, np.ndarray] | None:
    """The innovations CSV by column (``kind`` as text), or None when there is none."""
    if not path.exists():
        return None
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None

    def number(text: str) -> float:
        return float(text) if text else math.nan

    out = {k: np.array([number(r[k]) for r in rows]) for k in rows[0] if k != "kind"}
    out["kind"] = np.array([r["kind"] for r in rows])
    return out


def fixes(record: dict[str, Any] | None, t0: float, t1: float) -> tuple[np.ndarray, ...] | None:
    """The GNSS fixes of an integrated run for the map: ``(lat, lon, left_out)`` [rad] from
    the GNSS file of the run record (a contract CSV), ``left_out`` those inside the forced
    outages; None when the record names no such file."""
    record = record or {}
    gnss = (record.get("gnss") or {}).get("path")
    found = _fixes(gnss) if gnss else None
    if found is None:
        return None
    inside = np.zeros(len(found), dtype=bool)
    for a, b in outage_windows((record.get("filter") or {}).get("outages"), t0, t1):
        inside |= (found[:, 0] >= a) & (found[:, 0] < b)
    return found[:, 1], found[:, 2], inside


def figures(
    nav_csv: Path,
    columns: dict[str, np.ndarray],
    nav: NavigationData,
    truth_csv: str | Path | None,
    record: dict[str, Any] | None,
) -> tuple[list[tuple[str, str, Any]], list[tuple[str, str]]]:
    """The figures of an integrated run, as ``(name, title, matplotlib figure)``, and its
    summary rows: the update counts, the errors against the truth."""
    import matplotlib.pyplot as plt

    from . import _truth

    record = record or {}
    filter_config = record.get("filter") or {}
    windows = outage_windows(filter_config.get("outages"), float(nav.t[0]), float(nav.t[-1]))
    minutes = nav.t / 60
    out: list[tuple[str, str, Any]] = []
    rows: list[tuple[str, str]] = []
    summary = record.get("summary") or {}
    for kind, u in (summary.get("updates") or {}).items():
        rows.append(
            (
                f"updates: {kind}",
                f"{u['accepted']} accepted, {u['rejected']} rejected, NIS per degree of "
                f"freedom {u['nis_per_dof']:.2f}",
            )
        )

    # The errors against the truth inside the filter's envelopes.
    if truth_csv is not None:
        e = _truth.errors(nav_csv, truth_csv)
        fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        series = [(e["ned"][:, j], e["sigma_ned"][:, j], f"{c} [m]") for j, c in
                  enumerate(("north", "east", "down"))]  # fmt: skip
        series.append((e["heading_deg"], e["sigma_heading_deg"], "heading [deg]"))
        for ax, (err, sigma, label) in zip(axes, series, strict=True):
            _shade(ax, windows)
            m = e["t"] / 60
            ax.fill_between(m, -3 * sigma, 3 * sigma, color="C0", alpha=0.15, lw=0)
            ax.plot(m, err, color="C0", lw=1.0)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[0].set_title("errors against the truth; shaded: the filter's 3 sigma", fontsize=9)
        axes[-1].set_xlabel("time [min]")
        fig.tight_layout()
        out.append(("filter-errors", "Errors and the filter's envelopes", fig))
        stats = _truth.statistics(e)
        rows.append(
            (
                "errors against the truth",
                f"horizontal RMS {stats['horizontal_rms_m']:.3f} m (max "
                f"{stats['horizontal_max_m']:.3f}), vertical RMS {stats['vertical_rms_m']:.3f} m, "
                f"heading RMS {stats['heading_rms_deg']:.4f} deg",
            )
        )

    # The innovations and the gate.
    from .files.run_record import beside

    outputs = record.get("outputs") or {}
    innovations = _innovations(Path(outputs.get("innovations") or beside(nav_csv, "innovations")))
    if innovations is not None:
        kinds = [k for k in dict.fromkeys(innovations["kind"].tolist())]
        fig, axes = plt.subplots(len(kinds), 1, figsize=(9, 2.4 * len(kinds) + 1), sharex=True)
        axes = np.atleast_1d(axes)
        for ax, kind in zip(axes, kinds, strict=True):
            pick = innovations["kind"] == kind
            m = innovations["t"][pick] / 60
            rejected = innovations["accepted"][pick] == 0
            _shade(ax, windows)
            for j in range(3):
                values = innovations[f"innov_{j + 1}"][pick]
                if np.isfinite(values).any():
                    ax.plot(m, values, ".", ms=2, color=f"C{j}", label=f"component {j + 1}")
                    ax.plot(m[rejected], values[rejected], "x", ms=4, color="C3")
            ax.set_ylabel(kind, fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0].set_title("innovations (measured - predicted); x: rejected by the gate", fontsize=9)
        axes[-1].set_xlabel("time [min]")
        fig.tight_layout()
        out.append(("innovations", "Innovations", fig))

    # The sensor errors the filter estimated.
    blocks = [b for b in SENSOR_BLOCKS if f"{b[0]}_x_{b[1]}" in columns]
    if blocks:
        fig, axes = plt.subplots(len(blocks), 1, figsize=(9, 2.4 * len(blocks) + 1), sharex=True)
        axes = np.atleast_1d(axes)
        for ax, (name, unit, label) in zip(axes, blocks, strict=True):
            _shade(ax, windows)
            for j, axis in enumerate("xyz"):
                value = columns[f"{name}_{axis}_{unit}"]
                sigma = columns[f"sigma_{name}_{axis}_{unit}"]
                ax.plot(minutes, value, color=f"C{j}", lw=1.0, label=axis)
                ax.fill_between(minutes, value - sigma, value + sigma, color=f"C{j}", alpha=0.12,
                                lw=0)  # fmt: skip
            ax.set_ylabel(label, fontsize=8)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, loc="upper right")
        axes[0].set_title("estimated sensor errors; shaded: one sigma", fontsize=9)
        axes[-1].set_xlabel("time [min]")
        fig.tight_layout()
        out.append(("sensors", "Estimated sensor errors", fig))
    return out, rows
