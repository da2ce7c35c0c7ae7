"""The files that configure a navigation run: the initial state and the run configuration.

**Initial state** (``schuler navigate --init INIT``): either a TOML file with an ``[initial]``
table:

```toml
[initial]
t = 0.0              # s, the time of the state; the first IMU sample after it is used
lat_deg = 34.25
lon_deg = 108.9
h = 380.0            # m above the WGS-84 ellipsoid
v_ned = [0.0, 0.0, 0.0]
roll_deg = 0.0
pitch_deg = 0.0
heading_deg = 30.0
# optional one-sigmas of this state, for schuler integrate (its --help says the defaults)
sigma_position_m = [3.0, 3.0, 5.0]        # north, east, down
sigma_velocity_mps = [0.1, 0.1, 0.1]      # north, east, down
sigma_attitude_deg = [0.5, 0.5, 2.0]      # roll, pitch, heading
```

or a navigation CSV (``t,lat,lon,h,v_n,v_e,v_d,roll,pitch,heading`` with a header, e.g. the
simulator's ``truth.csv``) whose first row is the initial state.

**Run configuration** (``--config CONFIG.toml``; every table optional, command-line options
override it):

```toml
[navigation]         # the algorithms (schuler.navigation.Config)
coning = "optimal"   # optimal | polynomial | previous | none | two-speed
samples = 2
earth_terms = "midpoint"
position = "matrix"  # matrix | lat-lon

[vertical]
mode = "damp3"       # free | hold | damp2 | damp3
time_constant = 100.0
reference_height = 0.0   # or omit and give a barometer file (--baro)
hold_height = 380.0      # for mode = "hold"

[input]
format = "auto"      # auto | csv | psins | text
axes = "FRD"         # the file's body axes, e.g. RFU, FLU

[calibration]        # instrument errors to remove (seed eq 17, 18, 19, 20, 21), instrument axes
gyro_bias_dph = [0.01, -0.02, 0.005]          # deg/h  (or gyro_bias in rad/s)
accel_bias_ug = [50.0, -30.0, 20.0]           # micro-g, g = 9.80665 (or accel_bias, m/s^2)
gyro_scale_factor_ppm = [5.0, 5.0, 5.0]       # (or gyro_scale_factor_error, dimensionless)
accel_scale_factor_ppm = [50.0, 50.0, 50.0]
gyro_misalignment_arcsec = [[0, 10, 10], [10, 0, 10], [10, 10, 0]]   # dC of seed eq 19
accel_misalignment_arcsec = [[0, 10, 10], [10, 0, 10], [10, 10, 0]]  # (or *_misalignment, rad)
gyro_g_sensitivity_dph_per_g = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]    # G, deg/h per g
                                             # (or gyro_g_sensitivity, rad/s per m/s^2)
accel_lever_arms_mm = [[20, 0, 0], [0, 20, 0], [0, 0, 20]]  # size effect: accelerometer i's
                                             # position, body axes (or accel_lever_arms, m)

[guidance]
capture_radius = 500.0   # m: a waypoint is passed within this distance, or abeam

[[waypoint]]         # a route for the guidance parameters
name = "A"
lat_deg = 34.30
lon_deg = 108.95

[integration]        # schuler integrate's filter (schuler.integrate.integrate's options)
gate_probability = 0.9999     # chi-square gate of every update (1 disables it)
propagation_interval = 1.0    # s between covariance propagations
max_lag = 0.5                 # s a measurement may precede its update
rest_window = 1.0             # s, the rest detector's window (--zupt)
zupt_sigma = 0.01             # m/s
zaru_sigma = 1e-4             # rad/s (default: the gyros' per-sample noise)
nhc_sigma = 0.05              # m/s (--nhc)
aid_interval = 1.0            # s between ZUPT/ZARU/NHC updates
odometer_sigma = 0.1          # m/s, the odometer's speed (--odometer; default the option's)
baro_sigma = 1.0              # m, the barometer's height (--baro)
```

Errors name the file, the table and the field.
"""

from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from .. import _toml_fields, rotation
from ..navigation import Calibration, Config
from ..units import ARCSEC, DEG, DEG_PER_H, DEG_PER_H_PER_G, MICRO_G, PPM
from .navigation import NAV_COLUMNS

INITIAL_FIELDS = ("t", "lat_deg", "lon_deg", "h", "v_ned", "roll_deg", "pitch_deg", "heading_deg")
SIGMA_FIELDS = ("sigma_position_m", "sigma_velocity_mps", "sigma_attitude_deg")
"""The optional one-sigmas of an ``[initial]`` table (read by `schuler integrate`)."""
INTEGRATION_FIELDS = (
    "gate_probability",
    "propagation_interval",
    "max_lag",
    "rest_window",
    "zupt_sigma",
    "zaru_sigma",
    "nhc_sigma",
    "aid_interval",
    "odometer_sigma",
    "baro_sigma",
)
"""The fields of the ``[integration]`` table: numbers, in the units of the module docs."""


class ConfigError(ValueError):
    """A configuration or initial-state file that cannot be used; the message says where."""


_number = partial(_toml_fields.number, ConfigError)
_unknown = partial(_toml_fields.unknown, ConfigError)


@dataclass(frozen=True)
class Waypoint:
    """A route point (radians)."""

    lat: float
    lon: float
    name: str = ""


@dataclass(frozen=True)
class InitialSigma:
    """The one-sigmas an ``[initial]`` table gives (None where it gives none): north, east,
    down [m]; NED velocity [m/s]; roll, pitch, heading [deg]."""

    position_m: tuple[float, float, float] | None = None
    velocity_mps: tuple[float, float, float] | None = None
    attitude_deg: tuple[float, float, float] | None = None


@dataclass
class RunConfig:
    """Everything a configuration file sets."""

    navigation: Config = field(default_factory=Config)
    calibration: Calibration | None = None
    input_format: str = "auto"
    axes: str | None = None
    route: list[Waypoint] = field(default_factory=list)
    capture_radius: float = 0.0
    initial: np.ndarray | None = None
    initial_sigma: InitialSigma = field(default_factory=InitialSigma)
    integration: dict[str, float] = field(default_factory=dict)
    """The ``[integration]`` table's numbers by field name."""


def state_from_angles(
    t: float,
    lat: float,
    lon: float,
    h: float,
    v_ned: tuple[float, float, float],
    roll: float,
    pitch: float,
    heading: float,
) -> np.ndarray:
    """The 11-number state (radians) from position, velocity and Euler angles (radians)."""
    q_nb = rotation.quat_from_euler(heading, pitch, roll)
    return np.array([t, lat, lon, h, *v_ned, *q_nb], dtype=np.float64)


def _vector(where: str, name: str, value: Any) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise ConfigError(f"{where}: field {name!r} must be 3 numbers, got {value!r}")
    return tuple(_number(where, name, v) for v in value)  # type: ignore[return-value]


def _matrix(where: str, name: str, value: Any) -> tuple[tuple[float, ...], ...]:
    if not isinstance(value, list) or len(value) != 3:
        raise ConfigError(f"{where}: field {name!r} must be 3 rows of 3 numbers, got {value!r}")
    return tuple(_vector(where, name, row) for row in value)


def initial_from_table(table: Any, where: str) -> np.ndarray:
    """The state of an ``[initial]`` table (see the module docs)."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: missing table [initial]")
    missing = [f for f in INITIAL_FIELDS if f not in table]
    if missing:
        raise ConfigError(
            f"{where} [initial]: missing field(s) {', '.join(map(repr, missing))} "
            f"(an initial state needs {', '.join(INITIAL_FIELDS)})"
        )
    _unknown(f"{where} [initial]", table, [*INITIAL_FIELDS, *SIGMA_FIELDS])
    w = f"{where} [initial]"
    lat = _number(w, "lat_deg", table["lat_deg"])
    if abs(lat) > 90:
        raise ConfigError(f"{w}: field 'lat_deg' must be within [-90, 90], got {lat}")
    return state_from_angles(
        _number(w, "t", table["t"]),
        lat * DEG,
        _number(w, "lon_deg", table["lon_deg"]) * DEG,
        _number(w, "h", table["h"]),
        _vector(w, "v_ned", table["v_ned"]),
        _number(w, "roll_deg", table["roll_deg"]) * DEG,
        _number(w, "pitch_deg", table["pitch_deg"]) * DEG,
        _number(w, "heading_deg", table["heading_deg"]) * DEG,
    )


def initial_sigma_from_table(table: Any, where: str) -> InitialSigma:
    """The optional one-sigmas of an ``[initial]`` table (each 3 positive numbers)."""
    if not isinstance(table, dict):
        return InitialSigma()
    w = f"{where} [initial]"
    values: list[tuple[float, float, float] | None] = []
    for name in SIGMA_FIELDS:
        if name not in table:
            values.append(None)
            continue
        v = _vector(w, name, table[name])
        if not all(x > 0 and math.isfinite(x) for x in v):
            raise ConfigError(
                f"{w}: field {name!r} must be 3 positive one-sigmas, got {table[name]!r} (a "
                "zero sigma tells the filter the value is exact)"
            )
        values.append(v)
    return InitialSigma(*values)


def initial_from_csv(path: Path) -> np.ndarray:
    """The first row of a navigation CSV (with its header) as a state."""
    with path.open(newline="") as f:
        reader = csv.reader(line for line in f if not line.startswith("#"))
        header = next(reader, None)
        row = next(reader, None)
    if header is None or [h.strip() for h in header[:10]] != NAV_COLUMNS:
        raise ConfigError(
            f"{path}: line 1: not a navigation CSV header (expected {','.join(NAV_COLUMNS)}, "
            "more columns may follow)"
        )
    if row is None:
        raise ConfigError(f"{path}: no data row after the header")
    try:
        values = [float(x) for x in row[:10]]
    except ValueError:
        raise ConfigError(f"{path}: line 2: a field is not a number: {','.join(row)}") from None
    if len(values) < 10 or not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{path}: line 2: need 10 finite numbers, got {','.join(row)}")
    t, lat, lon, h, vn, ve, vd, roll, pitch, heading = values
    return state_from_angles(
        t, lat * DEG, lon * DEG, h, (vn, ve, vd), roll * DEG, pitch * DEG, heading * DEG
    )


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from None


def load_initial(path: str | Path) -> np.ndarray:
    """The initial state of ``--init``: a TOML ``[initial]`` table or a navigation CSV."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: no such file")
    if path.suffix.lower() == ".toml":
        return initial_from_table(_read_toml(path).get("initial"), str(path))
    return initial_from_csv(path)


def load_initial_sigma(path: str | Path) -> InitialSigma:
    """The one-sigmas of ``--init``'s ``[initial]`` table (none for a navigation CSV)."""
    path = Path(path)
    if path.suffix.lower() != ".toml":
        return InitialSigma()
    return initial_sigma_from_table(_read_toml(path).get("initial"), str(path))


# [calibration] fields: TOML name -> (core field, scale, kind)
_CALIBRATION = {
    "gyro_bias": ("gyro_bias", 1.0, "vector"),
    "gyro_bias_dph": ("gyro_bias", DEG_PER_H, "vector"),
    "accel_bias": ("accel_bias", 1.0, "vector"),
    "accel_bias_ug": ("accel_bias", MICRO_G, "vector"),
    "gyro_scale_factor_error": ("gyro_scale_factor_error", 1.0, "vector"),
    "gyro_scale_factor_ppm": ("gyro_scale_factor_error", PPM, "vector"),
    "accel_scale_factor_error": ("accel_scale_factor_error", 1.0, "vector"),
    "accel_scale_factor_ppm": ("accel_scale_factor_error", PPM, "vector"),
    "gyro_misalignment": ("gyro_misalignment", 1.0, "matrix"),
    "gyro_misalignment_arcsec": ("gyro_misalignment", ARCSEC, "matrix"),
    "accel_misalignment": ("accel_misalignment", 1.0, "matrix"),
    "accel_misalignment_arcsec": ("accel_misalignment", ARCSEC, "matrix"),
    "gyro_quantum": ("gyro_quantum", 1.0, "vector"),
    "gyro_quantum_arcsec": ("gyro_quantum", ARCSEC, "vector"),
    "accel_quantum": ("accel_quantum", 1.0, "vector"),
    "gyro_g_sensitivity": ("gyro_g_sensitivity", 1.0, "matrix"),
    "accel_lever_arms": ("accel_lever_arms", 1.0, "matrix"),
    "accel_lever_arms_mm": ("accel_lever_arms", 1e-3, "matrix"),
    "gyro_g_sensitivity_dph_per_g": ("gyro_g_sensitivity", DEG_PER_H_PER_G, "matrix"),
}


def calibration_from_table(table: dict[str, Any], where: str) -> Calibration:
    """The [`Calibration`][schuler.navigation.Calibration] of a ``[calibration]`` table (units by
    suffix)."""
    _unknown(where, table, list(_CALIBRATION))
    values: dict[str, Any] = {}
    for name, value in table.items():
        core, scale, kind = _CALIBRATION[name]
        if core in values:
            raise ConfigError(f"{where}: {core} is given twice (in two units)")
        if kind == "vector":
            values[core] = tuple(scale * x for x in _vector(where, name, value))
        else:
            values[core] = tuple(
                tuple(scale * x for x in row) for row in _matrix(where, name, value)
            )
    return Calibration(**values)


_NAVIGATION = ["mechanization", "coning", "samples", "earth_terms", "position", "gravity"]
_VERTICAL = ["mode", "hold_height", "time_constant", "reference_height"]
_INPUT = ["format", "axes"]


def load_config(path: str | Path) -> RunConfig:
    """Read and check a run configuration (see the module docs)."""
    path = Path(path)
    doc = _read_toml(path)
    _unknown(
        str(path),
        doc,
        [
            "navigation",
            "vertical",
            "input",
            "calibration",
            "guidance",
            "waypoint",
            "initial",
            "integration",
        ],
    )
    run = RunConfig()
    nav = doc.get("navigation", {})
    _unknown(f"{path} [navigation]", nav, _NAVIGATION)
    options: dict[str, Any] = dict(nav)
    if "samples" in options:
        samples = options["samples"]
        if isinstance(samples, bool) or not isinstance(samples, int):
            raise ConfigError(f"{path} [navigation]: field 'samples' must be an integer")
    vertical = doc.get("vertical", {})
    _unknown(f"{path} [vertical]", vertical, _VERTICAL)
    for name in ("hold_height", "time_constant", "reference_height"):
        if name in vertical:
            options[name] = _number(f"{path} [vertical]", name, vertical[name])
    if "mode" in vertical:
        options["vertical"] = vertical["mode"]
    run.navigation = replace(Config(), **options)
    inp = doc.get("input", {})
    _unknown(f"{path} [input]", inp, _INPUT)
    run.input_format = inp.get("format", "auto")
    run.axes = inp.get("axes")
    if "calibration" in doc:
        run.calibration = calibration_from_table(doc["calibration"], f"{path} [calibration]")
    for index, wp in enumerate(doc.get("waypoint", [])):
        where = f"{path} [[waypoint]] {index}"
        _unknown(where, wp, ["name", "lat_deg", "lon_deg"])
        for name in ("lat_deg", "lon_deg"):
            if name not in wp:
                raise ConfigError(f"{where}: missing field {name!r}")
        lat = _number(where, "lat_deg", wp["lat_deg"])
        if abs(lat) > 90:
            raise ConfigError(f"{where}: field 'lat_deg' must be within [-90, 90], got {lat}")
        run.route.append(
            Waypoint(
                lat * DEG, _number(where, "lon_deg", wp["lon_deg"]) * DEG, str(wp.get("name", ""))
            )
        )
    guidance = doc.get("guidance", {})
    _unknown(f"{path} [guidance]", guidance, ["capture_radius"])
    if "capture_radius" in guidance:
        run.capture_radius = _number(
            f"{path} [guidance]", "capture_radius", guidance["capture_radius"]
        )
    if "initial" in doc:
        run.initial = initial_from_table(doc["initial"], str(path))
        run.initial_sigma = initial_sigma_from_table(doc["initial"], str(path))
    integration = doc.get("integration", {})
    _unknown(f"{path} [integration]", integration, list(INTEGRATION_FIELDS))
    for name, value in integration.items():
        x = _number(f"{path} [integration]", name, value)
        if not x > 0:
            raise ConfigError(f"{path} [integration]: field {name!r} must be positive, got {x}")
        run.integration[name] = x
    return run


__all__ = [
    "INTEGRATION_FIELDS",
    "SIGMA_FIELDS",
    "ConfigError",
    "InitialSigma",
    "RunConfig",
    "Waypoint",
    "calibration_from_table",
    "initial_from_csv",
    "initial_from_table",
    "initial_sigma_from_table",
    "load_config",
    "load_initial",
    "load_initial_sigma",
    "state_from_angles",
]
