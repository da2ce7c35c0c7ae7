"""``schuler report``: one self-contained HTML page (and the same figures as PNG files) for a
navigation run: the trajectory on a map-like plot, the errors against the truth with the
linear one- and three-sigma envelopes of a sensor grade, the navigation parameters, the
self-test findings of the IMU file and the run's description.

Every figure is a PNG embedded as a ``data:`` URI, so the page needs nothing beside it.
"""

from __future__ import annotations

import base64
import html
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import earth
from .files import (
    NavigationData,
    navigation_from_columns,
    read_columns,
    read_navigation_csv,
)


@dataclass
class Figure:
    """One figure of the report: its name (the PNG file's stem), title and PNG bytes."""

    name: str
    title: str
    png: bytes


@dataclass
class Report:
    """The parts of a report, in page order."""

    title: str
    summary: list[tuple[str, str]] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)


def _png(fig: Any) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buffer.getvalue()


def _local_en(nav: NavigationData, lat0: float, lon0: float) -> tuple[np.ndarray, np.ndarray]:
    """East and north [m] from (lat0, lon0), on the local radii (a map-like plane)."""
    r_m, r_n = (float(x) for x in earth.radii(lat0))
    east = (nav.lon - lon0) * r_n * math.cos(lat0)
    north = (nav.lat - lat0) * r_m
    return east, north


def _plane(ax: Any, unit: str, title: str) -> None:
    """The axes of a map-like plot: east and north in ``unit``, equal scales, a legend."""
    ax.set_xlabel(f"east [{unit}]")
    ax.set_ylabel(f"north [{unit}]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)


def _extra_columns(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The columns after the contract's ten (the navigation parameters, flags), by name."""
    names = list(columns)
    if len(names) <= 10 or names[0] != "t":
        return {}
    return {name: np.asarray(columns[name], np.float64) for name in names[10:]}


def build(
    nav_csv: str | Path,
    truth_csv: str | Path | None = None,
    imu: str | Path | None = None,
    grade: str | None = None,
    config: dict[str, str] | None = None,
) -> Report:
    """The report of the navigation CSV ``nav_csv``; with ``truth_csv`` the errors, with a
    ``grade`` their linear envelopes (the covariance along the truth, initial state exact),
    with ``imu`` the self-test findings of the IMU file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nav_csv = Path(nav_csv)
    columns = read_columns(nav_csv)  # once, for the state and the parameters
    nav = navigation_from_columns(nav_csv, columns)
    report = Report(title=f"schuler report: {nav_csv.name}")
    duration = nav.t[-1] - nav.t[0]
    report.summary += [
        ("navigation file", str(nav_csv)),
        ("epochs", f"{len(nav.t)} over {duration:.1f} s ({nav.t[0]:.2f} to {nav.t[-1]:.2f} s)"),
        (
            "start",
            f"{math.degrees(nav.lat[0]):.6f} deg, {math.degrees(nav.lon[0]):.6f} deg, "
            f"{nav.h[0]:.1f} m",
        ),
        (
            "end",
            f"{math.degrees(nav.lat[-1]):.6f} deg, {math.degrees(nav.lon[-1]):.6f} deg, "
            f"{nav.h[-1]:.1f} m",
        ),
    ]
    for key, value in (config or {}).items():
        report.summary.append((key, value))
    from .files.run_record import read_run_record, record_path, report_rows

    record = read_run_record(nav_csv)
    if record is not None:
        report.summary.append(("run record", str(record_path(nav_csv))))
        report.summary += report_rows(record)
    truth = read_navigation_csv(truth_csv) if truth_csv is not None else None

    # The trajectory on the local plane.
    fig, ax = plt.subplots(figsize=(7, 6))
    east, north = _local_en(nav, float(nav.lat[0]), float(nav.lon[0]))
    # Without a truth, for a record at rest (a parked vehicle, a lab test) the distance from
    # the start is the navigation error.
    away = np.hypot(east, north)
    k = int(np.argmax(away))
    report.summary.append(
        (
            "distance from the start",
            f"largest {away[k]:.1f} m (at {nav.t[k]:.1f} s), at the end {away[-1]:.1f} m "
            "horizontal; the navigation error, if the vehicle stood still",
        )
    )
    if truth is not None:
        te, tn = _local_en(truth, float(nav.lat[0]), float(nav.lon[0]))
        ax.plot(te / 1000, tn / 1000, color="0.6", lw=3, label="truth")
    from . import _report_integration

    integrated = _report_integration.is_integrated(columns)
    fixes = _report_integration.fixes(record, nav.t[0], nav.t[-1]) if integrated else None
    if fixes is not None:  # an integrated run's GNSS fixes, used and left out
        lat, lon, out = fixes
        r_m, r_n = (float(x) for x in earth.radii(float(nav.lat[0])))
        fe = (lon - nav.lon[0]) * r_n * math.cos(nav.lat[0]) / 1000
        fn = (lat - nav.lat[0]) * r_m / 1000
        ax.plot(fe[~out], fn[~out], ".", ms=3, color="0.5", label="GNSS fixes")
        if out.any():
            ax.plot(fe[out], fn[out], "x", ms=3, color="C3", label="fixes left out (outages)")
    ax.plot(east / 1000, north / 1000, lw=1.2, label="navigation")
    ax.plot(east[0] / 1000, north[0] / 1000, "o", color="C2", label="start")
    ax.plot(east[-1] / 1000, north[-1] / 1000, "s", color="C3", label="end")
    _plane(ax, "km", "trajectory (local plane at the start)")
    report.figures.append(Figure("trajectory", "Trajectory", _png(fig)))

    # Height, velocity and attitude against time.
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    minutes = nav.t / 60
    axes[0].plot(minutes, nav.h)
    axes[0].set_ylabel("height [m]")
    for j, name in enumerate(("v_N", "v_E", "v_D")):
        axes[1].plot(minutes, nav.v_n[:, j], label=name)
    axes[1].set_ylabel("velocity [m/s]")
    axes[1].legend(fontsize=8)
    axes[2].plot(minutes, np.degrees(nav.roll), label="roll")
    axes[2].plot(minutes, np.degrees(nav.pitch), label="pitch")
    ax2 = axes[2].twinx()
    ax2.plot(minutes, np.degrees(nav.heading), color="C2", label="heading")
    ax2.set_ylabel("heading [deg]")
    axes[2].set_ylabel("roll, pitch [deg]")
    axes[2].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("time [min]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    report.figures.append(Figure("state", "Height, velocity and attitude", _png(fig)))

    if truth is not None:
        report.figures.append(_errors_figure(nav, truth, grade, truth_csv, report))
    if integrated:
        made, lines = _report_integration.figures(nav_csv, columns, nav, truth_csv, record)
        report.summary += lines
        report.figures += [Figure(name, title, _png(fig)) for name, title, fig in made]

    extra = _extra_columns(columns)
    shown = [
        c
        for c in (
            "ground_speed",
            "track_deg",
            "flight_path_angle_deg",
            "distance_flown",
            "cross_track",
            "distance_to_go",
        )
        if c in extra and np.isfinite(extra[c]).any()
    ]
    if shown:
        fig, axes = plt.subplots(len(shown), 1, figsize=(9, 2.0 * len(shown) + 1), sharex=True)
        axes = np.atleast_1d(axes)
        for ax, name in zip(axes, shown, strict=True):
            ax.plot(minutes, extra[name])
            ax.set_ylabel(name, fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("time [min]")
        fig.tight_layout()
        report.figures.append(Figure("parameters", "Navigation and guidance parameters", _png(fig)))
    if "flags" in extra:
        flagged = int(np.count_nonzero(np.nan_to_num(extra["flags"])))
        report.summary.append(("epochs flagged by the data checks", str(flagged)))

    if imu is not None:
        from . import selftest

        checked = selftest.check_file(imu)
        rows = [
            [
                f.severity,
                f.check,
                "" if f.first is None else str(f.first),
                str(f.count),
                f.message,
                f.hint,
            ]
            for f in checked.findings
        ]
        report.tables.append(
            (
                f"Self-test of {imu}",
                ["severity", "check", "first line", "count", "finding", "hint"],
                rows,
            )
        )
        passed = sum(1 for k in checked.known_answers if k["passed"])
        report.summary.append(
            ("known-answer test", f"{passed} of {len(checked.known_answers)} pass")
        )
    return report


def _errors_figure(
    nav: NavigationData,
    truth: NavigationData,
    grade: str | None,
    truth_csv: str | Path | None,
    report: Report,
) -> Figure:
    import matplotlib.pyplot as plt

    k = np.clip(np.searchsorted(truth.t, nav.t - 1e-9), 0, len(truth.t) - 1)
    if not np.allclose(truth.t[k], nav.t, atol=1e-6):
        k = np.array([int(np.argmin(np.abs(truth.t - t))) for t in nav.t])
    r_m, r_n = earth.radii(truth.lat[k])
    d_n = (nav.lat - truth.lat[k]) * (r_m + truth.h[k])
    d_e = (
        np.angle(np.exp(1j * (nav.lon - truth.lon[k]))) * (r_n + truth.h[k]) * np.cos(truth.lat[k])
    )
    d_v = nav.v_n - truth.v_n[k]
    d_att = np.degrees(
        [
            nav.roll - truth.roll[k],
            nav.pitch - truth.pitch[k],
            np.angle(np.exp(1j * (nav.heading - truth.heading[k]))),
        ]
    )
    report.summary.append(
        (
            "largest errors",
            f"horizontal {np.hypot(d_n, d_e).max():.3g} m, velocity "
            f"{np.abs(d_v).max():.3g} m/s, attitude {np.abs(d_att).max():.3g} deg",
        )
    )
    envelope = None
    if grade is not None and truth_csv is not None:
        from . import analyze

        held = bool(np.ptp(truth.h) < 0.5)
        cov = analyze.covariance(truth_csv, grade, height_held=held)
        envelope = (cov.t, cov.sigma)
        report.summary.append(
            (
                "envelopes",
                f"linear covariance of the {grade} grade "
                f"({'height held' if held else 'free vertical'})",
            )
        )
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    minutes = nav.t / 60
    groups = [
        (axes[0], [(d_n, "north", 0), (d_e, "east", 1)], "position error [m]", 1.0),
        (
            axes[1],
            [(d_v[:, j], f"v_{c}", 3 + j) for j, c in enumerate("NE")],
            "velocity error [m/s]",
            1.0,
        ),
        (
            axes[2],
            [(d_att[j], n, 6 + j) for j, n in enumerate(("roll", "pitch", "heading"))],
            "attitude error [deg]",
            180 / math.pi,
        ),
    ]
    for ax, series, label, scale in groups:
        for j, (values, name, index) in enumerate(series):
            ax.plot(minutes, values, color=f"C{j}", lw=1.2, label=name)
            if envelope is not None:
                t, s = envelope
                ax.fill_between(
                    t / 60,
                    -3 * s[:, index] * scale,
                    3 * s[:, index] * scale,
                    color=f"C{j}",
                    alpha=0.08,
                )
                ax.plot(t / 60, s[:, index] * scale, color=f"C{j}", ls="--", lw=0.8)
                ax.plot(t / 60, -s[:, index] * scale, color=f"C{j}", ls="--", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("time [min]")
    if envelope is not None:
        axes[0].set_title("errors against the truth; dashed 1 sigma, shaded 3 sigma", fontsize=9)
    fig.tight_layout()
    return Figure("errors", "Errors against the truth", _png(fig))


def to_html(report: Report) -> str:
    """The page: summary, figures (embedded PNG), tables."""
    e = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(report.title)}</title>",
        "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;"
        "text-align:left;font-size:90%}img{max-width:100%;display:block;margin:0.5em 0}"
        "figure{margin:1.5em 0}</style></head><body>",
        f"<h1>{e(report.title)}</h1>",
        "<table>",
    ]
    parts += [f"<tr><th>{e(k)}</th><td>{e(v)}</td></tr>" for k, v in report.summary]
    parts.append("</table>")
    for figure in report.figures:
        data = base64.b64encode(figure.png).decode("ascii")
        parts.append(
            f'<figure id="{e(figure.name)}"><img class="figure" alt="{e(figure.title)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{e(figure.title)}</figcaption></figure>'
        )
    for title, header, rows in report.tables:
        parts.append(f"<h2>{e(title)}</h2><table><tr>")
        parts += [f"<th>{e(h)}</th>" for h in header]
        parts.append("</tr>")
        for row in rows:
            parts.append("<tr>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
    # On load, the page counts its figures and those that decoded (a test reads them back from
    # a headless browser's DOM: data-figures, data-rendered on <body>).
    parts.append(
        "<script>window.addEventListener('load',()=>{const i=[...document.images];"
        "document.body.dataset.figures=i.length;"
        "document.body.dataset.rendered=i.filter(x=>x.complete&&x.naturalWidth>0).length;});"
        "</script>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)


def write(report: Report, output: str | Path) -> list[Path]:
    """Write the page to ``output`` and each figure beside it as ``<stem>-<name>.png``."""
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(to_html(report), encoding="utf-8")
    written = [output]
    for figure in report.figures:
        png = output.with_name(f"{output.stem}-{figure.name}.png")
        png.write_bytes(figure.png)
        written.append(png)
    return written


__all__ = ["Figure", "Report", "build", "to_html", "write"]
