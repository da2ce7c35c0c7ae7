"""``schuler align``: coarse alignment of a static vehicle, against the theoretical limits of
constant sensor errors and on the PSINS laser-gyro recording."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import shared_data

from schuler import align, earth, errors, rotation

OMEGA = 7.292115e-5


def test_constant_errors_give_the_published_limits_and_white_noise_the_sigma(rng):
    """Titterton & Weston §10.2 in the contract's signs (phi_N = bias_E/g, phi_E = -bias_N/g,
    phi_D = drift_E/(Omega cos L) - bias_E tan L/g), through the Python surface, for a level
    vehicle heading north: C_b^n = (I - [phi x]) I is a rotation by -phi, so the computed roll,
    pitch and heading are -phi_N, -phi_E, -phi_D."""
    lat, h, dt, n = math.radians(40.0), 100.0, 0.01, 60_000
    g = float(earth.normal_gravity(lat, h))
    bias = np.array([4e-4, -6e-4, 2e-4])  # m/s^2, body = NED here
    drift = np.radians(np.array([0.0, 0.015, 0.0]) / 3600)
    f = np.array([0.0, 0.0, -g]) + bias
    w = np.array([OMEGA * math.cos(lat), 0.0, -OMEGA * math.sin(lat)]) + drift
    t = dt * np.arange(1, n + 1)
    a = align.coarse(t, np.tile(w * dt, (n, 1)), np.tile(f * dt, (n, 1)), lat, h)
    phi_n, phi_e = bias[1] / g, -bias[0] / g
    phi_d = drift[1] / (OMEGA * math.cos(lat)) - bias[1] * math.tan(lat) / g
    # C_b^n = (I - [phi x]) I: roll (about N) = -phi_N, pitch (about E) = -phi_E, heading = -phi_D.
    assert a.roll == pytest.approx(-phi_n, rel=0.01)
    assert a.pitch == pytest.approx(-phi_e, rel=0.01)
    assert (a.heading + math.pi) % (2 * math.pi) - math.pi == pytest.approx(-phi_d, rel=0.01)
    # White noise only: the reported sigma is the scatter of the estimate over many windows.
    sigma_f, sigma_w = 0.02, 2e-6
    headings, rolls = [], []
    for _ in range(40):
        wn = w - drift + sigma_w * rng.normal(size=(2000, 3))
        fn = f - bias + sigma_f * rng.normal(size=(2000, 3))
        b = align.coarse(t[:2000], wn * dt, fn * dt, lat, h)
        headings.append((b.heading + math.pi) % (2 * math.pi) - math.pi)
        rolls.append(b.roll)
    assert np.std(headings) == pytest.approx(b.heading_sigma, rel=0.35)
    assert np.std(rolls) == pytest.approx(b.roll_sigma, rel=0.35)


def test_laser_gyro_quiet_windows_find_the_nominal_heading():
    """PSINS lasergyro.imu: nominal yaw -90.6 deg (ENU, counter-clockwise; approximate), i.e. a
    NED heading of 90.6 deg. Quiet windows: within 1 deg, pitch and roll under 1 deg; disturbed
    windows report a larger sigma instead of a confident wrong answer."""
    path = shared_data("psins", "lasergyro.imu.gz")
    lat = math.radians(34.246048)
    quiet = [align.coarse_from_file(path, lat, 380.0, window=w) for w in [(600, 900), (1100, 1500)]]
    for a in quiet:
        assert abs(math.degrees(a.heading) - 90.6) < 1.0
        assert abs(math.degrees(a.pitch)) < 1.0 and abs(math.degrees(a.roll)) < 1.0
    disturbed = align.coarse_from_file(path, lat, 380.0, window=(0, 300))
    assert disturbed.heading_sigma > 2 * max(a.heading_sigma for a in quiet)
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "schuler.cli",
            "align",
            str(path),
            "--lat",
            "34.246048",
            "--lon",
            "108.909664",
            "--h",
            "380",
            "--window",
            "600:900",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    d = json.loads(out.stdout)
    assert set(d) >= {
        "roll_deg",
        "pitch_deg",
        "heading_deg",
        "roll_sigma_deg",
        "pitch_sigma_deg",
        "heading_sigma_deg",
    }
    assert abs(d["heading_deg"] - 90.6) < 1.0


def test_bad_windows_are_refused():
    lat, dt, n = 0.6, 0.01, 1000
    t = dt * np.arange(1, n + 1)
    f = np.tile([0.0, 0.0, -9.8 * dt], (n, 1))
    w = np.tile(rotation.rotate_vector([1.0, 0, 0, 0], [OMEGA * math.cos(lat) * dt, 0, 0]), (n, 1))
    with pytest.raises(errors.SchulerError) as info:
        align.coarse(t, w, f * 3.0, lat, 0.0)  # not static
    assert info.value.arg == "f_b"
    with pytest.raises(errors.SchulerError) as info:
        align.coarse(t, w / dt, f, lat, 0.0)  # rates given as increments
    assert info.value.arg == "omega_b"
    with pytest.raises(ValueError, match="at least 10"):
        align.coarse(t, w, f, lat, 0.0, window=(0.0, 0.05))
