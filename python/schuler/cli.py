"""The ``schuler`` command line."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from importlib import metadata


def _demo(args: argparse.Namespace) -> int:
    from .demo import run

    run()
    return 0


def _attitude_errors(args: argparse.Namespace) -> int:
    import math
    from pathlib import Path

    from . import attitude_errors as ae

    alpha = math.radians(args.alpha_deg)
    h = args.h_ms * 1e-3
    print("Non-commutativity of finite rotations (why coning compensation exists):")
    for angle in (10.0, 5.0):
        print(ae.non_commutativity(angle))
    print()
    rows = ae.drift_table(alpha, h, list(args.omega_h), args.duration)
    print(ae.format_table(rows, alpha, h, args.duration))
    print()
    omega = 2 * math.pi * 2.0
    quantum = args.quantum_urad * 1e-6
    e_pulse, e_time, events, h_time = ae.fixed_increment_comparison(
        math.radians(1.0), omega, 10.0, quantum
    )
    print(
        f"Fixed-increment vs fixed-time sampling, coning 1 deg at 2 Hz for 10 s, quantum "
        f"{args.quantum_urad:g} urad ({events} pulse events):\n"
        f"  fixed-increment (one update per pulse):        attitude error {e_pulse:.3e} rad\n"
        f"  fixed-time, same data rate (h = {h_time * 1e3:.3f} ms, closed-form quaternion): "
        f"attitude error {e_time:.3e} rad"
    )
    if args.plot is not None:
        ae.plot(rows, Path(args.plot))
        print(f"\nplot written to {args.plot}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from .profile import load_profile
    from .simulate import grade_model, simulate, simulate_from_truth, write_outputs

    if (args.profile is None) == (args.from_truth is None):
        print(
            "schuler simulate: give either PROFILE.toml or --from-truth TRUTH.csv", file=sys.stderr
        )
        return 2
    errors = None
    if args.grade is not None and args.grade != "ideal":
        errors = grade_model(args.grade, seed=args.seed)
    if args.time_jitter or args.drop_probability:
        errors = errors if errors is not None else grade_model("ideal", seed=args.seed)
        errors["time_jitter"] = args.time_jitter
        errors["drop_probability"] = args.drop_probability
    if args.from_truth is not None:
        sim = simulate_from_truth(
            args.from_truth,
            rate_hz=args.rate,
            errors=errors,
            through_positions=not args.integrate_velocity,
            aiding_grade=args.grade,
        )
    else:
        sim = simulate(
            load_profile(args.profile),
            rate_hz=args.rate,
            errors=errors,
            progress=None if not args.quiet else False,
            aiding_grade=args.grade,
        )
    quantum = args.pulse_events * 1e-6 if args.pulse_events else None
    written = write_outputs(
        sim, args.output, rates=args.rates, pulses=args.pulses, pulse_quantum=quantum
    )
    if not args.quiet:
        grade = args.grade or "ideal"
        print(
            f"simulated {len(sim.t)} samples ({sim.t[-1]:.1f} s at {args.rate:g} Hz, {grade} IMU): "
            + ", ".join(str(p) for p in written)
        )
    return 0


def _allan(args: argparse.Namespace) -> int:
    import json
    import math
    from pathlib import Path

    from . import allan
    from .errors import SchulerError
    from .files import read_imu_csv

    imu = read_imu_csv(args.imu)
    dt = float(args.dt) if args.dt else float((imu.t[-1] - imu.t[0]) / (len(imu.t) - 1))
    gyro, accel = imu.rates()
    deg = 180 / math.pi
    results = {}
    lines = [
        f"Allan deviation of {args.imu}: {len(imu.t)} samples, dt = {dt:g} s",
        f"{'channel':8s} {'ARW/VRW':>22s} {'bias instability':>22s} {'rate random walk':>24s}",
    ]
    for name, data, units in (
        ("gyro", gyro, ("deg/sqrt(h)", "deg/h", "deg/h/sqrt(h)")),
        ("accel", accel, ("m/s/sqrt(h)", "ug", "m/s^2/sqrt(h)")),
    ):
        tau, adev = allan.allan_deviation(data, dt)
        for axis in range(3):
            try:
                terms = allan.fit_noise_terms(tau, adev[:, axis])
            except SchulerError:  # a channel without noise (constant signal): nothing to fit
                terms = allan.NoiseTerms(math.nan, math.nan, math.nan, math.nan)
            key = f"{name}_{'xyz'[axis]}"
            results[key] = {
                "angle_random_walk"
                if name == "gyro"
                else "velocity_random_walk": terms.angle_random_walk,
                "bias_instability": terms.bias_instability,
                "rate_random_walk"
                if name == "gyro"
                else "acceleration_random_walk": terms.rate_random_walk,
            }
            if name == "gyro":
                shown = (
                    terms.angle_random_walk * deg * 60,
                    terms.bias_instability * deg * 3600,
                    terms.rate_random_walk * deg * 3600 * 60,
                )
            else:
                shown = (
                    terms.angle_random_walk * 60,
                    terms.bias_instability / 9.80665e-6,
                    terms.rate_random_walk * 60,
                )
            lines.append(
                f"{key:8s} {shown[0]:12.4g} {units[0]:>9s} {shown[1]:12.4g} {units[1]:>9s} "
                f"{shown[2]:12.4g} {units[2]:>11s}"
            )
            if args.plot and axis == 0:
                path = Path(args.plot)
                path = path.with_name(f"{path.stem}_{name}{path.suffix}")
                allan.allan_plot(
                    tau,
                    adev[:, axis],
                    terms,
                    path,
                    rate_unit="rad/s" if name == "gyro" else "m/s^2",
                    title=f"Allan deviation, {key}",
                )
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print("\n".join(lines))
        print("(SI values: --json; NaN where a slope is not present in the curve)")
    return 0


def _run_files(args: argparse.Namespace, command: str) -> tuple[object, object] | None:
    """The run configuration (``--config``) and initial state (``--init``, else the config's),
    or None after printing what is wrong with them."""
    from .navconfig import ConfigError, RunConfig, load_config, load_initial

    try:
        run = load_config(args.config) if args.config else RunConfig()
        initial = load_initial(args.init) if args.init else run.initial
    except ConfigError as error:
        print(f"schuler {command}: {error}", file=sys.stderr)
        return None
    return run, initial


def _navigate(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    import numpy as np

    from . import navigation
    from .progress import Progress

    loaded = _run_files(args, "navigate")
    if loaded is None:
        return 2
    run, initial = loaded
    options = {
        name: getattr(args, name)
        for name in (
            "mechanization",
            "coning",
            "samples",
            "earth_terms",
            "position",
            "vertical",
            "hold_height",
            "time_constant",
            "reference_height",
        )
        if getattr(args, name) is not None
    }
    config = replace(run.navigation, **options)
    esg = None
    if (config.mechanization == "esg") != (args.esg is not None):
        print(
            "schuler navigate: --mechanization esg and --esg FILE go together (the ESG navigator "
            "takes its attitude from the spin-axis readouts)",
            file=sys.stderr,
        )
        return 2
    if args.esg is not None:
        table = np.loadtxt(args.esg, delimiter=",", skiprows=1, ndmin=2)
        if table.shape[1] != 7:
            print(
                f"schuler navigate: {args.esg}: need columns t,a_x,a_y,a_z,b_x,b_y,b_z",
                file=sys.stderr,
            )
            return 2
        esg = (table[:, 0], table[:, 1:7])
    if config.vertical == "hold" and config.hold_height is None:
        if initial is not None:
            config = replace(config, hold_height=float(initial[3]))
        else:  # the file header's initial state (PSINS): its height
            header = navigation.file_initial_state(args.imu, args.format or run.input_format)
            if header is not None:
                config = replace(config, hold_height=float(header[3]))
    altitude = None
    if args.baro:
        baro = np.loadtxt(args.baro, delimiter=",", skiprows=1, ndmin=2)
        if baro.shape[1] < 2:
            print(f"schuler navigate: {args.baro}: need columns t,h_baro", file=sys.stderr)
            return 2
        altitude = (baro[:, 0], baro[:, 1])
        if config.vertical not in ("damp2", "damp3"):
            print(
                "schuler navigate: --baro needs a damped vertical channel (--vertical damp2 or "
                "damp3 with --time-constant)",
                file=sys.stderr,
            )
            return 2
        config = replace(config, reference_height=None)
    elif config.external_altitude:
        print(
            f"schuler navigate: --vertical {config.vertical} needs --baro FILE or "
            "--reference-height H",
            file=sys.stderr,
        )
        return 2
    size = Path(args.imu).stat().st_size if Path(args.imu).exists() else 1
    with Progress("navigate", size, enabled=None if not args.quiet else False) as bar:
        summary = navigation.navigate_file(
            args.imu,
            args.output,
            initial,
            config,
            run.calibration,
            format=args.format or run.input_format,
            axes=args.axes or run.axes,
            magnitude_check=not args.no_magnitude_check,
            rate_model=args.rate_model,
            parameters=not args.no_parameters,
            route=[(w.lat, w.lon, w.name or None) for w in run.route],
            capture_radius=run.capture_radius,
            esg=esg,
            altitude=altitude,
            progress=lambda rows, done, total: bar.update(done),
        )
    for warning in summary["warnings"]:
        print(f"schuler navigate: warning: {warning}", file=sys.stderr)
    if not args.quiet:
        print(
            f"{args.imu}: {summary['format']} {summary['kind']} ({summary['axes']} axes), "
            f"{summary['samples_used']} samples used"
            + (
                f", {summary['samples_skipped']} at or before the initial time skipped"
                if summary["samples_skipped"]
                else ""
            )
            + f"; {summary['updates']} rows written to {args.output}"
        )
    return 0


def _crosscheck(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from .crosscheck import crosscheck

    loaded = _run_files(args, "crosscheck")
    if loaded is None:
        return 2
    run, initial = loaded
    config = run.navigation
    if config.vertical == "hold" and config.hold_height is None and initial is not None:
        config = replace(config, hold_height=float(initial[3]))
    result = crosscheck(
        args.imu,
        initial,
        config,
        mechanizations=args.mechanizations,
        out_dir=args.output,
        esg=args.esg,
        calibration=run.calibration,
        format=args.format or run.input_format,
        axes=args.axes or run.axes,
    )
    print(result.table())
    if len(result.differences) == 0:
        print("(only one mechanization: nothing to compare)")
    if args.plot:
        result.plot(args.plot)
        print(f"plot written to {args.plot}")
    return 0


def _align(args: argparse.Namespace) -> int:
    import json
    import math

    from .align import coarse_from_file

    if args.method != "coarse":
        print(
            f"schuler align: --method {args.method} is not implemented yet (coarse is)",
            file=sys.stderr,
        )
        return 2
    window = None
    if args.window:
        try:
            t0, t1 = (float(x) for x in args.window.split(":"))
        except ValueError:
            print(
                f"schuler align: --window {args.window!r}: expected T0:T1 in seconds",
                file=sys.stderr,
            )
            return 2
        window = (t0, t1)
    result = coarse_from_file(
        args.imu,
        math.radians(args.lat),
        args.h,
        window=window,
        format=args.format,
        axes=args.axes,
    ).as_dict()
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"coarse alignment on {result['samples']} samples ({result['t0']:.2f}-"
            f"{result['t1']:.2f} s):\n"
            f"  roll    {result['roll_deg']:10.4f} deg  +- {result['roll_sigma_deg']:.4f}\n"
            f"  pitch   {result['pitch_deg']:10.4f} deg  +- {result['pitch_sigma_deg']:.4f}\n"
            f"  heading {result['heading_deg']:10.4f} deg  +- {result['heading_sigma_deg']:.4f}\n"
            "(one sigma from the window's scatter; constant biases and drifts add "
            "bias/g of tilt and drift_E/(Omega cos lat) of heading)"
        )
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``schuler`` and its subcommands."""
    parser = argparse.ArgumentParser(
        prog="schuler",
        description="schuler: strapdown inertial navigation (Rust core, Python front).",
        epilog="Example: schuler demo",
    )
    parser.add_argument("--version", action="version", version=f"schuler {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    demo = sub.add_parser(
        "demo",
        help="run the built-in worked example",
        description="Run the built-in worked example: frames, attitude, position matrix and "
        "gravity at a few places, each computed by the core and checked by its inverse.",
        epilog="Example: schuler demo",
    )
    demo.set_defaults(func=_demo)
    errors_cmd = sub.add_parser(
        "attitude-errors",
        help="computational error of the attitude algorithms under coning",
        description="Run every incremental attitude algorithm on exact classical-coning "
        "increments, fit the attitude drift and compare it with the leading-order prediction; "
        "also shows the non-commutativity of finite rotations and compares fixed-increment "
        "(pulse) with fixed-time sampling.",
        epilog="Example: schuler attitude-errors --alpha-deg 0.1 --omega-h 0.3 0.6 "
        "--plot coning.png",
    )
    errors_cmd.add_argument("--alpha-deg", type=float, default=0.1, help="cone half-angle [deg]")
    errors_cmd.add_argument("--h-ms", type=float, default=5.0, help="sample interval [ms]")
    errors_cmd.add_argument(
        "--omega-h",
        type=float,
        nargs="+",
        default=[0.15, 0.3, 0.45, 0.6],
        help="coning frequency times sample interval (several values)",
    )
    errors_cmd.add_argument("--duration", type=float, default=60.0, help="seconds per run")
    errors_cmd.add_argument(
        "--quantum-urad", type=float, default=5.0, help="gyro pulse quantum [urad]"
    )
    errors_cmd.add_argument(
        "--plot",
        metavar="PNG",
        default="attitude-errors.png",
        help="where to write the plot (default attitude-errors.png)",
    )
    errors_cmd.add_argument(
        "--no-plot", dest="plot", action="store_const", const=None, help="do not write a plot"
    )
    errors_cmd.set_defaults(func=_attitude_errors)

    sim = sub.add_parser(
        "simulate",
        help="simulate a trajectory profile and its IMU outputs",
        description="Simulate a TOML trajectory profile (see examples/profiles/) on the rotating "
        "WGS-84 Earth: exact increments by quadrature of the analytic body rate and specific "
        "force, optionally corrupted by a sensor grade's error model. Writes imu.csv (contract "
        "format) and truth.csv (navigation CSV whose first row is the initial state).",
        epilog="Example: schuler simulate examples/profiles/flight.toml -o out --grade tactical "
        "--seed 1 --rate 200",
    )
    sim.add_argument("profile", nargs="?", help="the TOML profile")
    sim.add_argument(
        "--from-truth",
        metavar="TRUTH.csv",
        help="instead of a profile: fit a smooth interpolant through a navigation CSV (with or "
        "without header, e.g. Groves' profiles) and output its increments",
    )
    sim.add_argument(
        "--integrate-velocity",
        action="store_true",
        help="with --from-truth: integrate the sampled velocities from the first position "
        "instead of passing through every printed position (for quantised positions)",
    )
    sim.add_argument("-o", "--output", required=True, help="output directory")
    sim.add_argument("--rate", type=float, default=100.0, help="IMU rate [Hz] (default 100)")
    sim.add_argument("--grade", default=None, help="sensor grade preset (default: ideal)")
    sim.add_argument("--seed", type=int, default=None, help="random seed of the sensor errors")
    out_kind = sim.add_mutually_exclusive_group()
    out_kind.add_argument(
        "--rates",
        action="store_true",
        help="write rates instead of increments: the mean over each interval (navigate them "
        "with schuler navigate --rate-model mean)",
    )
    out_kind.add_argument(
        "--pulses", action="store_true", help="write pulse counts (quantised grades)"
    )
    sim.add_argument(
        "--pulse-events",
        metavar="QUANTUM_URAD",
        type=float,
        default=None,
        help="also write pulses.csv: fixed-increment gyro pulse events (t, axis, sign) of this "
        "quantum [urad]",
    )
    sim.add_argument("--time-jitter", type=float, default=0.0, help="time-tag jitter, 1 sigma [s]")
    sim.add_argument(
        "--drop-probability", type=float, default=0.0, help="probability of a dropped sample"
    )
    sim.add_argument("-q", "--quiet", action="store_true", help="no progress or summary")
    sim.set_defaults(func=_simulate)

    al = sub.add_parser(
        "allan",
        help="Allan deviation of an IMU file with the standard noise-term fits",
        description="Overlapping Allan deviation (IEEE Std 952) of each gyro and accelerometer "
        "axis of a contract IMU CSV, with the angle/velocity random walk (slope -1/2 read at "
        "1 s), bias instability (flat bottom / 0.664) and rate random walk (slope +1/2 read at "
        "3 s) fitted; a log-log plot per sensor.",
        epilog="Example: schuler allan out/imu.csv --plot allan.png",
    )
    al.add_argument("imu", help="IMU CSV (increments or rates)")
    al.add_argument("--dt", type=float, default=None, help="sample interval [s] (default: from t)")
    al.add_argument("--plot", metavar="PNG", default=None, help="write allan_gyro/_accel plots")
    al.add_argument("--json", action="store_true", help="print the fitted terms (SI) as JSON")
    al.set_defaults(func=_allan)

    nav = sub.add_parser(
        "navigate",
        help="navigate an IMU file (the geographic-frame strapdown navigator)",
        description="Navigate an IMU file from an initial state and write the navigation CSV "
        "(t,lat,lon,h,v_n,v_e,v_d,roll,pitch,heading; one row per update, time at its end). "
        "Reads the contract IMU CSV (increments, rates or counts, told apart by the header), "
        "PSINS text files with pulse counts and whitespace increment files (t, 3 angle and 3 "
        "velocity increments, FRD); gzip transparently. Block by block: memory does not grow "
        "with the file.",
        epilog="Example: schuler navigate out/imu.csv --init out/truth.csv -o nav.csv",
    )
    nav.add_argument("imu", help="the IMU file")
    nav.add_argument(
        "--init",
        metavar="INIT",
        help="initial state: a TOML file with [initial] (t, lat_deg, lon_deg, h, v_ned, "
        "roll_deg, pitch_deg, heading_deg) or a navigation CSV whose first row is taken "
        "(default: the config's [initial] or the file's header)",
    )
    nav.add_argument("-o", "--output", required=True, metavar="NAV.csv", help="output CSV")
    nav.add_argument("--config", metavar="CONFIG.toml", help="run configuration (see docs)")
    nav.add_argument("--format", choices=["auto", "csv", "psins", "text"], default=None)
    nav.add_argument(
        "--axes",
        default=None,
        help="the file's body axes, e.g. RFU, FLU (default: the format's own)",
    )
    nav.add_argument(
        "--mechanization",
        choices=["local-level", "wander-azimuth", "inertial", "esg"],
        default=None,
        help="the navigation frame (default local-level: geographic, NED)",
    )
    nav.add_argument(
        "--coning", choices=["optimal", "polynomial", "previous", "none", "two-speed"], default=None
    )
    nav.add_argument("--samples", type=int, default=None, help="samples per update (default 2)")
    nav.add_argument("--earth-terms", choices=["midpoint", "start"], default=None)
    nav.add_argument("--position", choices=["matrix", "lat-lon"], default=None)
    nav.add_argument("--vertical", choices=["free", "hold", "damp2", "damp3"], default=None)
    nav.add_argument("--hold-height", type=float, default=None, help="[m] (default: initial h)")
    nav.add_argument("--time-constant", type=float, default=None, help="damping loop [s]")
    nav.add_argument(
        "--reference-height", type=float, default=None, help="constant reference altitude [m]"
    )
    nav.add_argument("--baro", metavar="FILE", default=None, help="altitude CSV (t,h_baro)")
    nav.add_argument(
        "--esg",
        metavar="FILE",
        default=None,
        help="with --mechanization esg: the spin axes in the body frame, CSV "
        "t,a_x,a_y,a_z,b_x,b_y,b_z, a row at the initial time and one per IMU sample (the "
        "simulator's esg.csv)",
    )
    nav.add_argument(
        "--rate-model",
        choices=["sampled", "mean"],
        default="sampled",
        help="rate files: the rate at each time stamp (sampled, default; trapezoidal rule) or "
        "the mean over the interval ending there (mean; what schuler simulate --rates writes)",
    )
    nav.add_argument(
        "--no-magnitude-check",
        action="store_true",
        help="do not check that magnitudes fit increments or rates (free fall, no gravity)",
    )
    nav.add_argument(
        "--no-parameters",
        action="store_true",
        help="only the contract's ten columns (by default the navigation and guidance "
        "parameters follow: ground_speed, track_deg, ..., see docs/navigation.md)",
    )
    nav.add_argument("-q", "--quiet", action="store_true", help="no progress or summary")
    nav.set_defaults(func=_navigate)

    cc = sub.add_parser(
        "crosscheck",
        help="navigate the same IMU file with every mechanization and compare them",
        description="Run the same IMU data through every navigator the core offers (or those "
        "named) and tabulate their differences from the first: ECEF position, NED velocity and "
        "attitude, the largest over the run; optionally plotted over time.",
        epilog="Example: schuler crosscheck out/imu.csv --init out/truth.csv --plot cc.png",
    )
    cc.add_argument("imu", help="the IMU file")
    cc.add_argument("--init", metavar="INIT", help="initial state (as for schuler navigate)")
    cc.add_argument("--config", metavar="CONFIG.toml", help="run configuration")
    cc.add_argument("--format", choices=["auto", "csv", "psins", "text"], default=None)
    cc.add_argument("--axes", default=None, help="the file's body axes (default: the format's)")
    cc.add_argument(
        "--mechanizations",
        nargs="+",
        default=None,
        help="which navigators, the first the reference (default: all the core offers)",
    )
    cc.add_argument(
        "--esg", metavar="FILE", default=None, help="ESG readouts: adds the ESG navigator"
    )
    cc.add_argument("-o", "--output", default=None, help="keep the navigation CSVs here")
    cc.add_argument("--plot", metavar="PNG", default=None, help="plot the differences")
    cc.set_defaults(func=_crosscheck)

    al2 = sub.add_parser(
        "align",
        help="initial alignment of a static vehicle (levelling and gyrocompassing)",
        description="Coarse alignment on a quiet window of an IMU file: roll and pitch from the "
        "mean specific force, heading from the mean Earth rate (the double-vector solution), "
        "with one-sigma uncertainties from the window's scatter.",
        epilog="Example: schuler align lasergyro.imu.gz --lat 34.246 --lon 108.91 --h 380 "
        "--window 600:900 --json",
    )
    al2.add_argument("imu", help="the IMU file (any format schuler navigate reads)")
    al2.add_argument("--lat", type=float, required=True, help="latitude [deg]")
    al2.add_argument("--lon", type=float, required=True, help="longitude [deg]")
    al2.add_argument("--h", type=float, required=True, help="height [m]")
    al2.add_argument("--method", choices=["coarse", "inertial", "fine"], default="coarse")
    al2.add_argument("--window", default=None, metavar="T0:T1", help="seconds (default: all)")
    al2.add_argument("--format", choices=["auto", "csv", "psins", "text"], default="auto")
    al2.add_argument("--axes", default=None, help="the file's body axes (default: the format's)")
    al2.add_argument("--json", action="store_true", help="one JSON object (degrees)")
    al2.set_defaults(func=_align)

    from ._calibrate_cli import add_parsers as add_calibration_parsers

    add_calibration_parsers(sub)  # simulate-table, calibrate
    return parser


def _version() -> str:
    try:
        return metadata.version("schuler")
    except metadata.PackageNotFoundError:  # running from a source tree without installing
        return "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``schuler`` command."""
    # The work runs in Rust threads; numpy's BLAS threads (started when numpy loads, which the
    # native module does) would only spin against them on a small machine. The CLI does no
    # linear algebra large enough to need them. Set before anything imports numpy.
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    from .errors import SchulerError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except SchulerError as error:
        print(f"schuler: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
