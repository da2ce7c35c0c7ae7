"""``schuler simulate``: a trajectory profile (or a sampled truth) and its IMU outputs (the work
is [`schuler.simulate`][schuler.simulate])."""

from __future__ import annotations

import argparse
import logging
from typing import Any

from ._common import Subcommands, UsageError, command, floats

log = logging.getLogger("schuler")


def add_parser(sub: Subcommands) -> None:
    """Register ``simulate``."""
    parser = command(
        sub,
        "simulate",
        run,
        help="simulate a trajectory profile and its IMU outputs",
        description="Simulate a TOML trajectory profile (see examples/profiles/) on the rotating "
        "WGS-84 Earth: exact increments by quadrature of the analytic body rate and specific "
        "force, optionally corrupted by a sensor grade's error model. Writes imu.csv (contract "
        "format) and truth.csv (navigation CSV whose first row is the initial state).",
    )
    parser.add_argument("profile", nargs="?", help="the TOML profile")
    parser.add_argument(
        "--from-truth",
        metavar="TRUTH.csv",
        help="instead of a profile: fit a smooth interpolant through a navigation CSV (with or "
        "without header, e.g. Groves' profiles) and output its increments",
    )
    parser.add_argument(
        "--integrate-velocity",
        action="store_true",
        help="with --from-truth: integrate the sampled velocities from the first position "
        "instead of passing through every printed position (for quantised positions)",
    )
    add_sensor_options(parser)
    parser.add_argument(
        "--pulse-events",
        metavar="QUANTUM_URAD",
        type=float,
        default=None,
        help="also write pulses.csv: fixed-increment gyro pulse events (t, axis, sign) of this "
        "quantum [urad]",
    )
    parser.add_argument(
        "--time-jitter", type=float, default=0.0, help="time-tag jitter, 1 sigma [s]"
    )
    parser.add_argument(
        "--drop-probability", type=float, default=0.0, help="probability of a dropped sample"
    )
    add_gnss_options(parser)


def add_gnss_options(parser: argparse.ArgumentParser) -> None:
    """The GNSS receiver (gnss.csv) and the wheel odometer (odometer.csv)."""
    group = parser.add_argument_group("GNSS and odometer (profiles only)")
    group.add_argument("--gnss-rate", type=float, metavar="HZ", help="write gnss.csv: fixes at HZ")
    group.add_argument(
        "--gnss-sigma",
        type=floats("2,3"),
        metavar="H,V[,VEL]",
        help="white noise one-sigmas: horizontal and vertical [m], velocity [m/s] (without VEL "
        "the file has no velocity columns); required with --gnss-rate",
    )
    for flag, what in [("--lever-arm", "antenna"), ("--odometer-lever-arm", "wheel")]:
        group.add_argument(
            flag,
            type=floats("3"),
            metavar="X,Y,Z",
            default=(0.0, 0.0, 0.0),
            help=f"{what} position from the IMU, body FRD [m]",
        )
    group.add_argument(
        "--outages", metavar="START:LENGTH:EVERY", help="no fixes in these windows [s]"
    )
    group.add_argument(
        "--gnss-markov",
        type=floats("3"),
        metavar="H,V,TAU",
        help="Gauss-Markov position error: one-sigmas [m] and correlation time [s]",
    )
    group.add_argument(
        "--gnss-outliers",
        type=floats("2"),
        metavar="P,SIZE",
        help="outliers: probability and size [m]",
    )
    group.add_argument("--gnss-latency", type=float, default=0.0, help="fix latency [s]")
    group.add_argument(
        "--gnss-clock-offset",
        type=float,
        default=0.0,
        help="the receiver's clock minus the IMU's [s]",
    )
    group.add_argument(
        "--odometer-rate", type=float, metavar="HZ", help="write odometer.csv: speeds at HZ"
    )
    group.add_argument(
        "--odometer-errors",
        type=floats("2,3"),
        metavar="SCALE,NOISE[,PULSE]",
        default=(0.0, 0.0),
        help="odometer scale factor error, noise [m/s] and distance per pulse [m]",
    )


def add_sensor_options(parser: argparse.ArgumentParser) -> None:
    """What ``simulate`` and ``simulate-table`` share: ``-o`` (the output directory), the rate,
    the grade and seed of the sensor errors, and increments, rates or pulse counts."""
    parser.add_argument("-o", "--output", required=True, help="output directory")
    parser.add_argument("--rate", type=float, default=100.0, help="IMU rate [Hz] (default 100)")
    parser.add_argument("--grade", default=None, help="sensor grade preset (default: ideal)")
    parser.add_argument("--seed", type=int, default=None, help="random seed of the sensor errors")
    kind = parser.add_mutually_exclusive_group()
    kind.add_argument(
        "--rates",
        action="store_true",
        help="write rates instead of increments: the mean over each interval (navigate them "
        "with schuler navigate --rate-model mean)",
    )
    kind.add_argument("--pulses", action="store_true", help="write pulse counts (quantised grades)")


def run(args: argparse.Namespace) -> int:
    """Simulate, write the files, say what was written."""
    from .. import profile, simulate
    from ._progress import Progress

    if (args.profile is None) == (args.from_truth is None):
        raise UsageError("give either PROFILE.toml or --from-truth TRUTH.csv")
    errors = _sensor_errors(args)
    gnss, odometer = _gnss_odometer(args)
    if args.from_truth is not None:
        if gnss is not None or odometer is not None:
            raise UsageError("--gnss-rate and --odometer-rate need a profile, not --from-truth")
        sim = simulate.simulate_from_truth(
            args.from_truth,
            rate_hz=args.rate,
            errors=errors,
            through_positions=not args.integrate_velocity,
            aiding_grade=args.grade,
        )
    else:
        with Progress("simulate", quiet=args.quiet) as bar:
            sim = simulate.simulate(
                profile.load_profile(args.profile),
                rate_hz=args.rate,
                errors=errors,
                progress=bar.update,
                aiding_grade=args.grade,
                gnss=gnss,
                odometer=odometer,
            )
    log.info(
        "simulate: %d samples at %g Hz, sensor errors %s",
        len(sim.t),
        args.rate,
        "none (exact increments)" if errors is None else f"of grade {args.grade or 'ideal'}",
    )
    quantum = args.pulse_events * 1e-6 if args.pulse_events else None  # urad -> rad
    written = simulate.write_outputs(
        sim, args.output, rates=args.rates, pulses=args.pulses, pulse_quantum=quantum
    )
    if not args.quiet:
        grade = args.grade or "ideal"
        print(
            f"simulated {len(sim.t)} samples ({sim.t[-1]:.1f} s at {args.rate:g} Hz, {grade} IMU): "
            + ", ".join(str(p) for p in written)
        )
    return 0


def _gnss_odometer(
    args: argparse.Namespace,
) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    """The receiver and the odometer the options ask for (seeds from --seed)."""
    from ..simulate import gnss_model, odometer_model

    seed = args.seed or 0
    gnss = None
    if args.gnss_rate is not None:
        if args.gnss_sigma is None:
            raise UsageError("--gnss-rate needs --gnss-sigma H,V[,VEL] (no silent default)")
        extra: dict[str, float] = {
            "latency": args.gnss_latency,
            "clock_offset": args.gnss_clock_offset,
        }
        if args.gnss_markov is not None:
            h, v, tau = args.gnss_markov
            extra.update(markov_horizontal=h, markov_vertical=v, markov_time=tau)
        if args.gnss_outliers is not None:
            extra.update(
                outlier_probability=args.gnss_outliers[0], outlier_size=args.gnss_outliers[1]
            )
        gnss = gnss_model(
            args.gnss_rate,
            args.gnss_sigma,
            lever_arm=args.lever_arm,
            outages=args.outages,
            seed=seed + 3003,
            **extra,
        )
    elif args.gnss_sigma is not None or args.outages is not None:
        raise UsageError("--gnss-sigma and --outages go with --gnss-rate")
    odometer = None
    if args.odometer_rate is not None:
        scale, noise, *pulse = args.odometer_errors
        odometer = odometer_model(
            args.odometer_rate,
            lever_arm=args.odometer_lever_arm,
            scale_factor=scale,
            noise=noise,
            pulse_distance=pulse[0] if pulse else 0.0,
            seed=seed + 4004,
        )
    return gnss, odometer


def _sensor_errors(args: argparse.Namespace) -> dict[str, Any] | None:
    """The sensor model of ``--grade`` with ``--time-jitter`` and ``--drop-probability``, or
    None for exact increments."""
    from ..simulate import grade_model

    errors = None
    if args.grade is not None and args.grade != "ideal":
        errors = grade_model(args.grade, seed=args.seed)
    if args.time_jitter or args.drop_probability:
        errors = errors if errors is not None else grade_model("ideal", seed=args.seed)
        errors["time_jitter"] = args.time_jitter
        errors["drop_probability"] = args.drop_probability
    return errors
