"""schuler's GNSS/INS filter next to pyins's on the same simulated drive (issue 16: Outages,
Speed).

One simulation, two filters. ``schuler.simulate`` (seeded) drives
``examples/profiles/land-drive.toml`` at 100 Hz with an IMU of a grade (tactical or consumer)
and a receiver making 1 Hz fixes of the antenna (white, 1 m one-sigma on every axis, lever arm
``LEVER_ARM``). The same increments, the same fixes (the ones inside the outage windows taken
out), the same initial state with the same errors and the same one-sigmas go to

* ``schuler.integrate.integrate`` (21 states: position, velocity, attitude, biases, scale
  factors; no ZUPT, no NHC) and
* ``pyins.filters.run_feedback_filter`` (pyins 1.0.1, PyPI ``python-ins``: its feedback EKF with
  ``measurements.Position`` at the antenna), its sensor models built from the same grade numbers
  by [`pyins_sensor_model`][]: pyins knows a random constant bias plus a random walk, so its
  ``bias_sd`` is ``hypot(bias, bias_instability)`` and its ``bias_walk`` the root of the random
  walk's density plus the Gauss-Markov instability's driving density ``2 sigma^2 / T``, which
  is what schuler's filter carries (``crates/schuler/src/integration/process.rs``); ``noise``
  is the noise density, ``scale_misal_sd`` the diagonal of the scale factors; SI in both.

Both propagate their covariance every second (``propagation_interval`` and pyins's
``time_step``; pyins's default of 0.1 s gives the same solution here and is 4 times slower).

pyins's frames and units, read in its source: NED and body FRD (``transform.mat_from_rph`` is
``C_b^n`` from roll, pitch, heading in degrees), latitude and longitude in degrees, metres, SI
sensor densities; the IMU as increments, with a sample before the first (its
``compute_increments_from_imu`` drops one row); ``Position(data, sd, imu_to_antenna_b)``, one
sigma for all three axes (hence the same 1 m vertically).

The simulated IMU has the terms both filters estimate (biases and scale factors drawn per seed
from the grade's one-sigmas, the grade's noise, bias random walk and instability) and not the
misalignment or g-sensitivity that neither models (as ``tests/test_integrate.py``).

Scores, against the simulator's exact truth (nothing here computes a reference): horizontal
error RMS with all fixes (after the first minute); with outages (tactical ``300:60:180``,
consumer ``300:20:120``: ``START:LENGTH:EVERY`` seconds as ``analysis::outages``), per outage the
largest horizontal and vertical error inside it and their RMS over the outages (the metric of
the KF-GINS paper, Table 2), and schuler's predicted one-sigmas at the outage's end
(``sqrt(sigma_N^2 + sigma_E^2)``, ``sigma_D``); the IMU samples per second of each filter's call
(same process, pyins's Numba JIT warmed up on two seconds first). Both solutions are scored at
the same times: schuler's output rows, every second (``output_interval``, inside the outages
too), where pyins has a row at every sample. Every schuler row is an epoch of its filter (a
covariance propagation), so rows every second keep its propagation at pyins's rate.

``python bench/integration_peers.py [--grades tactical consumer] [--seeds 0 1] [--duration S]
[--markdown FILE]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from schuler import earth, rotation
from schuler.integrate import integrate
from schuler.profile import load_profile
from schuler.simulate import Simulation, gnss_model, grade_model, simulate

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "examples" / "profiles" / "land-drive.toml"
RATE = 100.0
GNSS_RATE, GNSS_SIGMA = 1.0, 1.0
LEVER_ARM = (0.5, 0.0, -1.2)
# Initial one-sigmas: north, east, down [m], velocity NED [m/s], roll, pitch, heading [rad].
POSITION_SIGMA, VELOCITY_SIGMA, LEVEL_SIGMA, HEADING_SIGMA = 3.0, 0.1, 1e-3, 1e-2
OUTAGES = {"tactical": (300.0, 60.0, 180.0), "consumer": (300.0, 20.0, 120.0)}
SETTLE = 60.0  # the all-fixes RMS is taken after the first minute
OUTPUT_INTERVAL = 1.0  # schuler's output rows [s], inside the outages too (its epochs: module docs)
PROPAGATION = 1.0


@dataclass(frozen=True)
class Drive:
    """A simulated drive: the truth, the IMU increments, the GNSS fixes and the perturbed
    initial state both filters start from."""

    sim: Simulation
    initial: np.ndarray
    """``(t0, lat, lon, h, v_n, v_e, v_d, q_nb)``, the truth plus drawn errors."""
    fixes: dict[str, np.ndarray]
    grade: str


@dataclass(frozen=True)
class Run:
    """One filter's solution scored against the truth at common times."""

    t: np.ndarray
    error_ned: np.ndarray
    """Computed minus true position [m], NED, ``(k, 3)``."""
    sigma_ned: np.ndarray | None
    """The filter's one-sigmas [m] (schuler's), else None."""
    seconds: float
    samples: int

    @property
    def rate(self) -> float:
        return self.samples / self.seconds


def imu_errors(grade: str, seed: int) -> dict[str, Any]:
    """The grade's sensor model with its constant biases and scale factors drawn per seed from
    its one-sigmas, without misalignment, g-sensitivity and quantisation (module docs)."""
    model = grade_model(grade, seed=seed)
    draw = np.random.default_rng([7, seed]).standard_normal((2, 2, 3))
    for triad, (bias, scale) in zip(("gyro", "accel"), draw, strict=True):
        m = model[triad]
        m["bias"] = (np.asarray(m["bias"]) * bias).tolist()
        m["scale_factor"] = (np.asarray(m["scale_factor"]) * scale).tolist()
        m["misalignment"] = np.zeros((3, 3)).tolist()
        m["quantum"] = None
    model["g_sensitivity"] = np.zeros((3, 3)).tolist()
    return model


def make_drive(grade: str, seed: int, duration: float | None = None) -> Drive:
    """The land drive with a ``grade`` IMU (seeded), cut to its first ``duration`` seconds."""
    receiver = gnss_model(GNSS_RATE, (GNSS_SIGMA, GNSS_SIGMA), lever_arm=LEVER_ARM, seed=seed)
    sim = simulate(
        load_profile(PROFILE), rate_hz=RATE, errors=imu_errors(grade, seed), gnss=receiver
    )
    assert sim.gnss is not None and sim.measured is not None
    fixes = dict(sim.gnss)
    if duration is not None:
        n = int(np.searchsorted(sim.t, duration + 1e-9))
        arrays = ("t", "dtheta", "dv", "omega", "f", "lat", "lon", "h", "v_n", "q_nb")
        cut = {k: getattr(sim, k)[:n] for k in arrays}
        measured = {k: v[:n] for k, v in sim.measured.items()}
        sim = Simulation(**cut, initial=sim.initial, rate_hz=sim.rate_hz, measured=measured)
    keep = fixes["t"] <= sim.t[-1]
    fixes = {k: v[keep] for k, v in fixes.items()}
    return Drive(sim, perturbed_initial(sim.initial, seed), fixes, grade)


def perturbed_initial(truth: np.ndarray, seed: int) -> np.ndarray:
    """The true initial state plus errors drawn from the initial one-sigmas (computed - true;
    the attitude error ``phi`` with ``C(computed) = (I - [phi x]) C(true)``)."""
    rng = np.random.default_rng([11, seed])
    sigmas = np.array(initial_sigma()).reshape(3, 3)
    d_ned, d_v, phi = sigmas * rng.standard_normal((3, 3))
    lat, h = truth[1], truth[3]
    m, n = earth.radii(lat)
    position = truth[1:4] + d_ned * [1 / (m + h), 1 / ((n + h) * math.cos(lat)), -1.0]
    q_nb = rotation.quat_multiply(rotation.quat_from_rotvec(-phi), truth[7:11])
    return np.concatenate([truth[:1], position, truth[4:7] + d_v, q_nb])


def initial_sigma() -> list[float]:
    """schuler's ``initial_sigma``: position, velocity, attitude ``phi`` N, E, D."""
    p, v, level, heading = POSITION_SIGMA, VELOCITY_SIGMA, LEVEL_SIGMA, HEADING_SIGMA
    return [p, p, p, v, v, v, level, level, heading]


def windows(outages: tuple[float, float, float], t_last: float) -> list[tuple[float, float]]:
    """The outage windows ``[start + k every, + length)`` that end by ``t_last``."""
    start, length, every = outages
    count = int(math.floor((t_last - start - length) / every + 1e-9)) + 1
    return [(start + k * every, start + k * every + length) for k in range(max(count, 0))]


def without(fixes: dict[str, np.ndarray], gaps: list[tuple[float, float]]) -> dict[str, np.ndarray]:
    """The fixes outside the windows (start included in the window, end excluded)."""
    inside = np.zeros(len(fixes["t"]), dtype=bool)
    for t0, t1 in gaps:
        inside |= (fixes["t"] >= t0) & (fixes["t"] < t1)
    return {k: v[~inside] for k, v in fixes.items()}


def position_error(sim: Simulation, t: np.ndarray, llh: np.ndarray) -> np.ndarray:
    """``llh`` (rad, rad, m) at times ``t`` minus the exact truth there, NED [m]."""
    k = np.searchsorted(sim.t, t - 1e-9)
    if not np.allclose(sim.t[k], t, rtol=0.0, atol=1e-9):
        raise ValueError("a solution time is not an IMU sample time")
    lat, h = sim.lat[k], sim.h[k]
    m, n = earth.radii(lat)
    return np.column_stack(
        [
            (llh[:, 0] - lat) * (m + h),
            (llh[:, 1] - sim.lon[k]) * (n + h) * np.cos(lat),
            h - llh[:, 2],
        ]
    )


def run_schuler(drive: Drive, fixes: dict[str, np.ndarray], **options: Any) -> Run:
    """schuler's filter on the drive and ``fixes``; ``options`` go to ``integrate``."""
    sim = drive.sim
    assert sim.measured is not None
    start = time.perf_counter()
    result = integrate(
        sim.t,
        sim.measured["dtheta_meas"],
        sim.measured["dv_meas"],
        drive.initial,
        initial_sigma=initial_sigma(),
        errors=drive.grade,
        gnss_t=fixes["t"],
        gnss_llh=fixes["llh"],
        gnss_sigma=fixes["sigma_position"],
        lever_arm=LEVER_ARM,
        states=21,
        propagation_interval=PROPAGATION,
        output_interval=OUTPUT_INTERVAL,
        **options,
    )
    seconds = time.perf_counter() - start
    nav = result.forward.nav
    llh = np.column_stack([nav.lat, nav.lon, nav.h])
    error = position_error(sim, nav.t, llh)
    return Run(nav.t, error, result.forward.sigma_position, seconds, len(sim.t))


def pyins_sensor_model(grade: str, triad: str) -> Any:
    """pyins's ``EstimationModel`` of the grade's ``triad`` (module docs: the conversion)."""
    from pyins import inertial_sensor

    m = grade_model(grade)[triad]
    bias, instability = np.asarray(m["bias"]), np.asarray(m["bias_instability"])
    walk = np.sqrt(
        np.square(m["random_walk"]) + 2.0 * instability**2 / np.asarray(m["bias_correlation_time"])
    )
    return inertial_sensor.EstimationModel(
        bias_sd=np.hypot(bias, instability),
        noise=np.asarray(m["noise_density"]),
        bias_walk=walk,
        scale_misal_sd=np.diag(m["scale_factor"]),
    )


def _pyins_inputs(drive: Drive, fixes: dict[str, np.ndarray], end: int) -> tuple[Any, ...]:
    import pandas as pd
    from pyins import measurements, strapdown, transform, util

    sim = drive.sim
    assert sim.measured is not None
    dtheta, dv = sim.measured["dtheta_meas"][:end], sim.measured["dv_meas"][:end]
    # pyins makes n - 1 increments of n readings: a reading before the first (its coning and
    # sculling terms with the first are zero, the cross product of a vector with itself).
    readings = np.hstack([np.vstack([dtheta[:1], dtheta]), np.vstack([dv[:1], dv])])
    times = np.concatenate([drive.initial[:1], sim.t[:end]])
    imu = pd.DataFrame(readings, index=times, columns=util.GYRO_COLS + util.ACCEL_COLS)
    increments = strapdown.compute_increments_from_imu(imu, "increment")
    x = drive.initial
    rph = transform.mat_to_rph(rotation.dcm_from_quat(x[7:11]))
    pva = pd.Series(
        [math.degrees(x[1]), math.degrees(x[2]), x[3], *x[4:7], *rph],
        index=util.TRAJECTORY_COLS,
        name=x[0],
    )
    keep = fixes["t"] <= sim.t[end - 1]
    llh = fixes["llh"][keep]
    data = pd.DataFrame(
        {"lat": np.degrees(llh[:, 0]), "lon": np.degrees(llh[:, 1]), "alt": llh[:, 2]},
        index=fixes["t"][keep],
    )
    sigma = fixes["sigma_position"]
    if not np.all(sigma == GNSS_SIGMA):
        raise ValueError("pyins's Position takes one sigma for all fixes and axes")
    position = measurements.Position(data, GNSS_SIGMA, np.asarray(LEVER_ARM))
    return pva, increments, [position]


def run_pyins(drive: Drive, fixes: dict[str, np.ndarray], at: np.ndarray) -> Run:
    """pyins's feedback filter, its JIT warmed up on 2 s first; scored at the times ``at``.
    Only the filter's call is timed (its DataFrames are made before, as schuler's arrays)."""
    from pyins import filters

    def call(inputs: tuple[Any, ...]) -> Any:
        pva, increments, measured = inputs
        return filters.run_feedback_filter(
            pva,
            POSITION_SIGMA,
            VELOCITY_SIGMA,
            math.degrees(LEVEL_SIGMA),
            math.degrees(HEADING_SIGMA),
            increments,
            pyins_sensor_model(drive.grade, "gyro"),
            pyins_sensor_model(drive.grade, "accel"),
            measured,
            time_step=PROPAGATION,
        )

    call(_pyins_inputs(drive, fixes, int(2 * RATE)))
    n = len(drive.sim.t)
    inputs = _pyins_inputs(drive, fixes, n)
    start = time.perf_counter()
    result = call(inputs)
    seconds = time.perf_counter() - start
    trajectory = result.trajectory
    index = np.asarray(trajectory.index, dtype=float)
    k = np.searchsorted(index, at - 1e-9)
    if not np.allclose(index[k], at, rtol=0.0, atol=1e-9):
        raise ValueError("pyins has no row at a scored time")
    rows = trajectory.iloc[k]
    llh = np.column_stack([np.radians(rows["lat"]), np.radians(rows["lon"]), rows["alt"]])
    return Run(at, position_error(drive.sim, at, llh), None, seconds, n)


@dataclass(frozen=True)
class Drift:
    """Per outage the largest horizontal and vertical value inside it, and their RMS."""

    horizontal: np.ndarray
    vertical: np.ndarray

    @property
    def rms(self) -> tuple[float, float]:
        return (
            float(np.sqrt(np.mean(self.horizontal**2))),
            float(np.sqrt(np.mean(self.vertical**2))),
        )


def drift(t: np.ndarray, ned: np.ndarray, gaps: list[tuple[float, float]]) -> Drift:
    """The KF-GINS metric of errors (or of one-sigmas) ``ned`` at ``t`` over the windows, as
    ``analysis::outage_drift``: ``hypot(N, E)`` and ``|D|``, largest inside each window."""
    horizontal, vertical = [], []
    for t0, t1 in gaps:
        inside = (t >= t0) & (t < t1)
        if not inside.any():
            raise ValueError(f"no solution row inside the outage [{t0}, {t1}) s")
        horizontal.append(np.max(np.hypot(ned[inside, 0], ned[inside, 1])))
        vertical.append(np.max(np.abs(ned[inside, 2])))
    return Drift(np.array(horizontal), np.array(vertical))


def horizontal_rms(run: Run, after: float = SETTLE) -> float:
    keep = run.t >= after
    return float(np.sqrt(np.mean(np.sum(run.error_ned[keep, :2] ** 2, axis=1))))


@dataclass(frozen=True)
class Comparison:
    """Both filters on one drive: all fixes, and with the grade's outages."""

    drive: Drive
    seed: int
    outages: tuple[float, float, float]
    """Start, length, every [s]."""
    gaps: list[tuple[float, float]]
    schuler_all: Run
    pyins_all: Run
    schuler_out: Run
    pyins_out: Run

    def drifts(self) -> tuple[Drift, Drift, Drift]:
        """schuler's drift, pyins's drift, schuler's predicted one-sigmas."""
        s, p = self.schuler_out, self.pyins_out
        assert s.sigma_ned is not None
        return (
            drift(s.t, s.error_ned, self.gaps),
            drift(p.t, p.error_ned, self.gaps),
            drift(s.t, s.sigma_ned, self.gaps),
        )


def compare(
    grade: str,
    seed: int,
    duration: float | None = None,
    all_fixes: bool = True,
    outages: tuple[float, float, float] | None = None,
) -> Comparison:
    """Both filters on the drive of ``grade`` and ``seed``, with all fixes (unless
    ``all_fixes`` is False: the outage run's rows before the first outage stand for it) and
    with ``outages`` (start, length, every [s]; by default the grade's, ``OUTAGES``)."""
    drive = make_drive(grade, seed, duration)
    outages = OUTAGES[grade] if outages is None else outages
    gaps = windows(outages, float(drive.sim.t[-1]))
    cut = without(drive.fixes, gaps)
    schuler_out = run_schuler(drive, cut)
    pyins_out = run_pyins(drive, cut, schuler_out.t)
    if all_fixes:
        schuler_all = run_schuler(drive, drive.fixes)
        pyins_all = run_pyins(drive, drive.fixes, schuler_all.t)
    else:
        schuler_all, pyins_all = (before(r, gaps[0][0]) for r in (schuler_out, pyins_out))
    return Comparison(drive, seed, outages, gaps, schuler_all, pyins_all, schuler_out, pyins_out)


def before(run: Run, t_end: float) -> Run:
    """The rows of ``run`` before ``t_end``."""
    keep = run.t < t_end
    sigma = None if run.sigma_ned is None else run.sigma_ned[keep]
    return Run(run.t[keep], run.error_ned[keep], sigma, run.seconds, run.samples)


def table(comparisons: list[Comparison]) -> list[str]:
    """The markdown table: per grade and seed, one row per filter, then the ratios."""
    head = (
        "| grade | seed | filter | horizontal RMS, all fixes [m] | outages | drift RMS "
        "horizontal / vertical [m] | predicted 1σ horizontal / vertical [m] | IMU samples/s |"
    )
    lines = [head, "|" + "---|" * 8]
    for c in comparisons:
        ours, theirs, predicted = c.drifts()
        (sh, sv), (ph, pv), (qh, qv) = ours.rms, theirs.rms, predicted.rms
        start, length, every = c.outages
        gaps = f"{len(c.gaps)} × {length:.0f} s every {every:.0f} s from {start:.0f} s"
        for name, rms, (h, v), pred, rate in [
            (
                "schuler",
                horizontal_rms(c.schuler_all),
                (sh, sv),
                f"{qh:.2f} / {qv:.2f}",
                c.schuler_out.rate,
            ),
            ("pyins", horizontal_rms(c.pyins_all), (ph, pv), "–", c.pyins_out.rate),
        ]:
            lines.append(
                f"| {c.drive.grade} | {c.seed} | {name} | {rms:.3f} | {gaps} | {h:.2f} / {v:.2f} | "
                f"{pred} | {rate:,.0f} |"
            )
        lines.append(
            f"| {c.drive.grade} | {c.seed} | schuler ÷ pyins | "
            f"{horizontal_rms(c.schuler_all) / horizontal_rms(c.pyins_all):.2f} | | "
            f"{sh / ph:.2f} / {sv / pv:.2f} | | {c.schuler_out.rate / c.pyins_out.rate:,.0f} |"
        )
    return lines


def per_outage(c: Comparison) -> list[str]:
    """Per outage: both filters' largest horizontal and vertical errors and schuler's
    predicted one-sigmas at its end."""
    ours, theirs, predicted = c.drifts()
    lines = [
        f"{c.drive.grade}, seed {c.seed}: outage [s]  schuler H, V [m]  (1σ H, V)  pyins H, V [m]"
    ]
    for k, (t0, t1) in enumerate(c.gaps):
        lines.append(
            f"  {t0:6.0f}-{t1:<6.0f}  {ours.horizontal[k]:6.2f} {ours.vertical[k]:6.2f}  "
            f"({predicted.horizontal[k]:5.2f} {predicted.vertical[k]:5.2f})  "
            f"{theirs.horizontal[k]:6.2f} {theirs.vertical[k]:6.2f}"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grades", nargs="+", default=["tactical", "consumer"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--duration", type=float, help="cut the drive to its first S seconds")
    parser.add_argument("--markdown", type=Path, help="also write the table to this file")
    args = parser.parse_args(argv)
    # pyins 1.0.1 calls `DataFrame.transpose(copy=True)`, deprecated in pandas 3.
    warnings.filterwarnings("ignore", "The copy keyword is deprecated")
    try:
        import pyins  # noqa: F401
    except ImportError:
        print("pyins is not installed: `pip install -r requirements-dev.txt`", file=sys.stderr)
        return 1
    comparisons = []
    for grade in args.grades:
        for seed in args.seeds:
            c = compare(grade, seed, args.duration)
            comparisons.append(c)
            print("\n".join(per_outage(c)), flush=True)
    lines = table(comparisons)
    print("\n".join(["", *lines]))
    if args.markdown is not None:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        title = (
            "# GNSS/INS filters on the same drive: schuler and pyins (bench/integration_peers.py)"
        )
        args.markdown.write_text("\n".join([title, "", *lines, ""]) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
