"""The errors of an integrated solution against a truth file (``schuler integrate --truth`` and
the report of an integrated run).

The solution's rows (a navigation CSV with the one-sigma columns ``sigma_north_m`` ...
``sigma_heading_deg``, as ``schuler integrate`` writes it) are compared with the truth (a
navigation CSV of the contract, e.g. ``schuler simulate``'s ``truth.csv``) interpolated linearly
to the rows' times: positions as NED metres on the truth's radii of curvature, the heading
wrapped to +-180 deg. The outage metric is the core's (`schuler::analysis::outages` through
``_core.outage_drift``): per outage the largest horizontal and vertical drift and their RMS over
the outages, beside the same statistic of the filter's one-sigmas. numpy throughout, no loop
per row.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

SIGMA_COLUMNS = ("sigma_north_m", "sigma_east_m", "sigma_down_m")
"""The solution's NED position one-sigma columns [m]."""
SIGMA_HEADING = "sigma_heading_deg"


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles [rad] to (-pi, pi]."""
    return np.asarray(np.angle(np.exp(1j * angle)), dtype=np.float64)


def errors(nav_path: str | Path, truth_path: str | Path) -> dict[str, np.ndarray]:
    """The errors (solution minus truth) at the solution's rows inside the truth's span: ``t``
    [s], ``ned`` ``(k, 3)`` [m], ``heading_deg``, the one-sigmas ``sigma_ned`` ``(k, 3)`` [m]
    and ``sigma_heading_deg``, and ``outside`` (rows left out: beyond the truth's times)."""
    from . import earth, files

    columns = files.read_columns(nav_path)
    nav = files.navigation_from_columns(nav_path, columns)
    missing = [c for c in (*SIGMA_COLUMNS, SIGMA_HEADING) if c not in columns]
    if missing:
        raise files.file_error(
            nav_path, f"no column {', '.join(missing)}: not a schuler integrate output"
        )
    truth = files.read_navigation_csv(truth_path)
    if len(truth.t) < 2 or np.any(np.diff(truth.t) <= 0):
        raise files.file_error(truth_path, "the times must increase (at least two rows)")
    keep = (nav.t >= truth.t[0]) & (nav.t <= truth.t[-1])
    t = nav.t[keep]
    if t.size == 0:
        raise files.file_error(
            truth_path,
            f"its times {truth.t[0]:g}..{truth.t[-1]:g} s do not cover any row of {nav_path} "
            f"({nav.t[0]:g}..{nav.t[-1]:g} s): is it the truth of this run?",
        )

    def at(values: np.ndarray, angle: bool = False) -> np.ndarray:
        return np.asarray(np.interp(t, truth.t, np.unwrap(values) if angle else values))

    lat, lon, h = at(truth.lat), at(truth.lon, angle=True), at(truth.h)
    r_m, r_n = earth.radii(lat)
    ned = np.column_stack(
        [
            (nav.lat[keep] - lat) * (r_m + h),
            _wrap(nav.lon[keep] - lon) * (r_n + h) * np.cos(lat),
            -(nav.h[keep] - h),
        ]
    )
    heading = np.degrees(_wrap(nav.heading[keep] - at(truth.heading, angle=True)))
    return {
        "t": t,
        "ned": ned,
        "heading_deg": heading,
        "sigma_ned": np.column_stack([columns[c][keep] for c in SIGMA_COLUMNS]),
        "sigma_heading_deg": np.asarray(columns[SIGMA_HEADING][keep], dtype=np.float64),
        "outside": np.asarray(int(np.count_nonzero(~keep))),
    }


def statistics(e: dict[str, np.ndarray]) -> dict[str, Any]:
    """Horizontal and vertical RMS and max [m], heading RMS [deg], and the share of rows whose
    error is within 3 of its one-sigmas (north, east, down, heading)."""
    ned, sigma = e["ned"], e["sigma_ned"]
    horizontal = np.hypot(ned[:, 0], ned[:, 1])
    vertical = np.abs(ned[:, 2])
    within = np.abs(ned) <= 3.0 * sigma
    return {
        "rows": int(len(e["t"])),
        "rows_outside_truth": int(e["outside"]),
        "horizontal_rms_m": float(np.sqrt(np.mean(horizontal**2))),
        "horizontal_max_m": float(horizontal.max()),
        "vertical_rms_m": float(np.sqrt(np.mean(vertical**2))),
        "vertical_max_m": float(vertical.max()),
        "heading_rms_deg": float(np.sqrt(np.mean(e["heading_deg"] ** 2))),
        "within_3_sigma": {
            "north": float(np.mean(within[:, 0])),
            "east": float(np.mean(within[:, 1])),
            "down": float(np.mean(within[:, 2])),
            "heading": float(np.mean(np.abs(e["heading_deg"]) <= 3.0 * e["sigma_heading_deg"])),
        },
    }


def outage_drift(e: dict[str, np.ndarray], outages: str) -> dict[str, Any]:
    """The KF-GINS outage metric of the errors and its prediction from the one-sigmas (the
    core's ``analysis::outages``): per outage its window, the largest horizontal and vertical
    drift [m] and the predicted ones, then the RMS of each over the outages."""
    from . import _core

    m = _core.outage_drift(
        outages,
        np.ascontiguousarray(e["t"]),
        np.ascontiguousarray(e["ned"]),
        np.ascontiguousarray(e["sigma_ned"]),
    )
    per = zip(
        m["start"],
        m["end"],
        m["samples"],
        m["horizontal"],
        m["vertical"],
        m["predicted_horizontal"],
        m["predicted_vertical"],
        strict=True,
    )
    return {
        "windows": [
            {
                "start": float(t0),
                "end": float(t1),
                "rows": int(n),
                "horizontal_m": float(dh),
                "vertical_m": float(dv),
                "predicted_horizontal_m": float(ph),
                "predicted_vertical_m": float(pv),
            }
            for t0, t1, n, dh, dv, ph, pv in per
        ],
        "rms_horizontal_m": float(m["rms_horizontal"]),
        "rms_vertical_m": float(m["rms_vertical"]),
        "predicted_rms_horizontal_m": float(m["predicted_rms_horizontal"]),
        "predicted_rms_vertical_m": float(m["predicted_rms_vertical"]),
    }


def evaluate(nav_path: str | Path, truth_path: str | Path, outages: str | None) -> dict[str, Any]:
    """[`statistics`][schuler._truth.statistics] of the solution in ``nav_path`` and, with
    ``outages``, its [`outage_drift`][schuler._truth.outage_drift] (``outages_unmeasured``
    says why not when no outage window holds a row of the run)."""
    from .errors import SchulerError

    e = errors(nav_path, truth_path)
    result = statistics(e)
    if outages is not None:
        try:
            result["outages"] = outage_drift(e, outages)
        except SchulerError as error:
            if error.arg != "outages":
                raise
            result["outages_unmeasured"] = str(error)  # no window with a row inside the run
    return result


def text(label: str, r: dict[str, Any]) -> list[str]:
    """The evaluation as the lines ``schuler integrate`` prints."""
    w = r["within_3_sigma"]
    lines = [
        f"{label}: {r['rows']} rows against the truth: horizontal RMS "
        f"{r['horizontal_rms_m']:.3f} m (max {r['horizontal_max_m']:.3f}), vertical RMS "
        f"{r['vertical_rms_m']:.3f} m (max {r['vertical_max_m']:.3f}), heading RMS "
        f"{r['heading_rms_deg']:.4f} deg; within 3 sigma: north {100 * w['north']:.1f} %, east "
        f"{100 * w['east']:.1f} %, down {100 * w['down']:.1f} %, heading "
        f"{100 * w['heading']:.1f} %"
    ]
    if "outages_unmeasured" in r:
        lines.append(f"{label}: no outage drift: {r['outages_unmeasured']}")
    o = r.get("outages")
    if o is not None:
        lines.append(
            f"{label}: {len(o['windows'])} outages: largest drift RMS horizontal "
            f"{o['rms_horizontal_m']:.3f} m (predicted {o['predicted_rms_horizontal_m']:.3f}), "
            f"vertical {o['rms_vertical_m']:.3f} m (predicted "
            f"{o['predicted_rms_vertical_m']:.3f})"
        )
        lines.extend(
            f"  {w['start']:g}..{w['end']:g} s: horizontal {w['horizontal_m']:.3f} m "
            f"(predicted {w['predicted_horizontal_m']:.3f}), vertical {w['vertical_m']:.3f} m "
            f"(predicted {w['predicted_vertical_m']:.3f})"
            for w in o["windows"]
        )
    return lines
