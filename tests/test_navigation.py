"""The NED navigator from Python: exact simulated data navigated back to the truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from schuler import earth, errors, navigation, rotation
from schuler.simulate import simulate

FLIGHT = Path(__file__).resolve().parents[1] / "examples" / "profiles" / "flight.toml"


def test_flight_profile_round_trip():
    sim = simulate(FLIGHT, rate_hz=100.0)
    sol = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial)
    assert len(sol.t) == len(sim.t) // 2  # two samples per update by default
    truth_rows = slice(1, None, 2)
    r_true = earth.geodetic_to_ecef(sim.lat[truth_rows], sim.lon[truth_rows], sim.h[truth_rows])
    r_nav = earth.geodetic_to_ecef(sol.lat, sol.lon, sol.h)
    position_error = np.linalg.norm(r_nav - r_true, axis=1)
    velocity_error = np.linalg.norm(sol.v_n - sim.v_n[truth_rows], axis=1)
    q_err = rotation.quat_multiply(rotation.quat_conjugate(sim.q_nb[truth_rows]), sol.q_nb)
    attitude_error = np.linalg.norm(rotation.rotvec_from_quat(q_err), axis=1)
    # 489 s of take-off, climb, turns and vibration at 100 Hz with exact increments: only
    # computational error remains (measured: 6.0e-3 m, 2.6e-5 m/s, 1.9e-6 deg).
    assert position_error.max() < 0.02
    assert velocity_error.max() < 1e-4
    assert np.degrees(attitude_error.max()) < 1e-5


def test_bad_input():
    sim = simulate(FLIGHT, rate_hz=50.0)
    dtheta = sim.dtheta.copy()
    dtheta[10, 2] = np.nan
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(sim.t, dtheta, sim.dv, sim.initial)
    assert "10" in str(info.value)
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, coning="previous", samples=2)
    assert info.value.arg == "samples"
    with pytest.raises(errors.ShapeError):
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial[:7])


def _errors_model(**gyro_accel):
    from schuler.simulate import grade_model

    model = grade_model("ideal")
    for sensor, fields in gyro_accel.items():
        model[sensor].update(fields)
    return model


def _position_error(sol, sim, rows):
    r_true = earth.geodetic_to_ecef(sim.lat[rows], sim.lon[rows], sim.h[rows])
    r_nav = earth.geodetic_to_ecef(sol.lat, sol.lon, sol.h)
    return np.linalg.norm(r_nav - r_true, axis=1)


def test_streaming_equals_batch_whatever_the_blocks():
    sim = simulate(FLIGHT, rate_hz=50.0)
    batch = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, samples=3)
    nav = navigation.Navigator(sim.initial, samples=3)
    rng = np.random.default_rng(5)
    cuts = np.sort(rng.choice(np.arange(1, len(sim.t)), size=40, replace=False))
    parts = []
    start = 0
    for stop in [*cuts, len(sim.t)]:
        if stop - start == 1:  # a single sample pushed as (3,) vectors
            parts.append(nav.push(sim.t[start], sim.dtheta[start], sim.dv[start]).states())
        else:
            parts.append(
                nav.push(sim.t[start:stop], sim.dtheta[start:stop], sim.dv[start:stop]).states()
            )
        start = stop
    streamed = np.concatenate(parts)
    assert streamed.shape == batch.states().shape == (len(sim.t) // 3, 11)
    assert np.array_equal(streamed, batch.states())  # bit-identical
    assert np.array_equal(nav.state, batch.states()[-1])
    assert nav.updates == len(sim.t) // 3 and nav.buffered_samples == len(sim.t) % 3


def test_update_means_are_the_body_rate_and_specific_force():
    sim = simulate(FLIGHT, rate_hz=100.0)
    sol = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, samples=2)
    dt = np.diff(np.concatenate([[sim.initial[0]], sim.t]))
    w = (sim.dtheta[0::2] + sim.dtheta[1::2]) / (dt[0::2] + dt[1::2])[:, None]
    f = (sim.dv[0::2] + sim.dv[1::2]) / (dt[0::2] + dt[1::2])[:, None]
    np.testing.assert_allclose(sol.omega_ib_b, w, rtol=0, atol=1e-15)
    np.testing.assert_allclose(sol.f_b, f, rtol=0, atol=1e-12)


def test_calibration_removes_bias_scale_factor_and_misalignment():
    """Deterministic instrument errors (seed eq 17-21) simulated, then removed by the
    navigator's compensation; the compensated run must be as good as the exact one up to the
    second-order terms of the small-angle misalignment model."""
    arcsec = np.radians(1 / 3600)
    m_g = np.array([[0, 10, -20], [15, 0, 5], [-10, 25, 0]]) * arcsec
    m_a = np.array([[0, -12, 8], [20, 0, -6], [9, 14, 0]]) * arcsec
    model = _errors_model(
        gyro={
            "bias": [1e-6, -2e-6, 1.5e-6],
            "scale_factor": [5e-6, -8e-6, 3e-6],
            "misalignment": m_g.tolist(),
        },
        accel={
            "bias": [5e-4, -3e-4, 8e-4],
            "scale_factor": [5e-5, 2e-5, -4e-5],
            "misalignment": m_a.tolist(),
        },
    )
    sim = simulate(FLIGHT, rate_hz=100.0, errors=model)
    meas = sim.measured
    rows = slice(1, None, 2)
    exact = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial)
    raw = navigation.navigate(meas["t_tag"], meas["dtheta_meas"], meas["dv_meas"], sim.initial)
    calibration = navigation.Calibration(
        gyro_bias=(1e-6, -2e-6, 1.5e-6),
        accel_bias=(5e-4, -3e-4, 8e-4),
        gyro_scale_factor_error=(5e-6, -8e-6, 3e-6),
        accel_scale_factor_error=(5e-5, 2e-5, -4e-5),
        gyro_misalignment=tuple(map(tuple, m_g.T)),  # dC of seed eq 19 is the simulator's M^T
        accel_misalignment=tuple(map(tuple, m_a.T)),
    )
    fixed = navigation.navigate(
        meas["t_tag"], meas["dtheta_meas"], meas["dv_meas"], sim.initial, calibration=calibration
    )
    e_exact = _position_error(exact, sim, rows).max()
    e_raw = _position_error(raw, sim, rows).max()
    e_fixed = _position_error(fixed, sim, rows).max()
    # Uncompensated, the errors grow to hundreds of metres in 489 s; compensated, what is left
    # is the exact run's computational error plus the O(M^2) ~ 1e-8 relative model residual.
    assert e_raw > 100.0
    assert e_fixed < e_exact + 0.05
    assert np.abs(fixed.v_n - sim.v_n[rows]).max() < 1e-3


def test_third_order_damping_holds_height_and_estimates_the_accelerometer_bias():
    """A 1 mg vertical accelerometer bias at rest: the free channel runs away, the third-order
    loop on a perfect barometer (constant height) keeps the height and its a_c converges to
    the bias (navigation::vertical: no steady-state error for a constant acceleration error).
    In flight the bias's vertical projection changes with bank and pitch, so the loop only
    bounds the error there."""
    from schuler.profile import parse_profile

    bias = 1e-3 * 9.80665
    model = _errors_model(accel={"bias": [0.0, 0.0, bias]})
    static = parse_profile(
        {
            "initial": {
                "lat_deg": 55.0,
                "lon_deg": 10.0,
                "h": 100.0,
                "v_ned": [0.0, 0.0, 0.0],
                "heading_deg": 30.0,
                "pitch_deg": 0.0,
                "roll_deg": 0.0,
            },
            "segment": [{"type": "hold", "duration": 600.0}],
        }
    )
    sim = simulate(static, rate_hz=20.0, errors=model)
    meas = sim.measured
    free = navigation.navigate(meas["t_tag"], meas["dtheta_meas"], meas["dv_meas"], sim.initial)
    nav = navigation.Navigator(sim.initial, vertical="damp3", time_constant=30.0)
    damped = nav.push(meas["t_tag"], meas["dtheta_meas"], meas["dv_meas"], altitude=sim.h)
    rows = slice(1, None, 2)
    # Free: at least the double integral of the bias (the gravity feedback only adds to it).
    assert abs(free.h[-1] - sim.h[-1]) > 0.5 * bias * 600.0**2
    h_damped = np.abs(damped.h - sim.h[rows])
    # Linearised loop (navigation::vertical): a step a in the acceleration error reaches the
    # height through s/(s + 1/tau)^3 * 1/s, i.e. dh(t) = a t^2 exp(-t/tau) / 2, whose peak at
    # t = 2 tau is 2 a tau^2 / e^2 (2.39 m here); after 20 time constants it is 4e-6 m.
    tau = 30.0
    assert h_damped.max() == pytest.approx(2 * bias * tau**2 / np.e**2, rel=0.03)
    t_peak = damped.t[np.argmax(h_damped)]
    assert t_peak == pytest.approx(2 * tau, abs=1.0)
    assert h_damped[damped.t > 600.0 - 1.0].max() < 1e-4
    # Measured f_z is larger by +bias (FRD, z down): the navigator sees a spurious downward
    # acceleration, which the loop's correction a_c cancels.
    assert abs(nav.accel_correction + bias) < 1e-3 * bias
    k1, k2, k3 = nav.damping_gains
    assert k1 == pytest.approx(3 / 30.0) and k3 == pytest.approx(1 / 30.0**3)

    flight = simulate(FLIGHT, rate_hz=50.0, errors=model)
    m = flight.measured
    free = navigation.navigate(m["t_tag"], m["dtheta_meas"], m["dv_meas"], flight.initial)
    damped = navigation.navigate(
        m["t_tag"],
        m["dtheta_meas"],
        m["dv_meas"],
        flight.initial,
        vertical="damp3",
        time_constant=30.0,
        altitude=flight.h,
    )
    assert np.abs(free.h - flight.h[rows]).max() > 100.0
    assert np.abs(damped.h - flight.h[rows]).max() < 1.1 * 2 * bias * tau**2 / np.e**2


def test_bad_configuration_names_the_field():
    sim = simulate(FLIGHT, rate_hz=50.0)
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, vertical="damp3")
    assert info.value.arg == "time_constant"
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, vertical="hold")
    assert info.value.arg == "hold_height"
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(
            sim.t,
            sim.dtheta,
            sim.dv,
            sim.initial,
            calibration=navigation.Calibration(gyro_scale_factor_error=(0.7, 0.0, 0.0)),
        )
    assert info.value.arg == "gyro_scale_factor_error"
    with pytest.raises(TypeError, match="unknown navigation option"):
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, sampels=3)
    t = sim.t.copy()
    t[20] = t[19]
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(t, sim.dtheta, sim.dv, sim.initial)
    assert info.value.arg == "t" and info.value.index == 20


def test_navigation_parameters_against_pyproj_and_the_truth():
    """Motion and guidance parameters of the navigated flight against the truth computed by
    pyproj's geodesics (Karney's algorithm, an independent implementation) and numpy."""
    from pyproj import Geod

    geod = Geod(ellps="WGS84")
    sim = simulate(FLIGHT, rate_hz=50.0)
    sol = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial)
    lat0, lon0 = sim.initial[1], sim.initial[2]
    # A route: 20 km along the initial heading (30 deg), then a point off to the east.
    lon1, lat1, _ = geod.fwd(np.degrees(lon0), np.degrees(lat0), 30.0, 20_000.0)
    lon2, lat2, _ = geod.fwd(lon1, lat1, 100.0, 15_000.0)
    route = [(np.radians(lat1), np.radians(lon1), "A"), (np.radians(lat2), np.radians(lon2), "B")]
    p = navigation.parameters(sol, sim.initial, route=route)
    rows = slice(1, None, 2)
    v = sim.v_n[rows]
    speed = np.hypot(v[:, 0], v[:, 1])
    np.testing.assert_allclose(p["ground_speed"], speed, rtol=0, atol=1e-4)
    moving = speed > 1.0
    track = np.arctan2(v[:, 1], v[:, 0]) % (2 * np.pi)
    dtrack = np.angle(np.exp(1j * (p["track"][moving] - track[moving])))
    assert np.abs(dtrack).max() < 1e-5
    assert np.all(np.isnan(p["track"][speed < 1e-6]))
    lat_t, lon_t = np.degrees(sim.lat[rows]), np.degrees(sim.lon[rows])
    active = p["waypoint"] == 0
    assert active.sum() > 100
    az, _, dist = geod.inv(
        lon_t[active], lat_t[active], np.full(active.sum(), lon1), np.full(active.sum(), lat1)
    )
    np.testing.assert_allclose(p["distance_to_go"][active], dist, rtol=0, atol=0.05)
    dbearing = np.angle(np.exp(1j * (p["bearing"][active] - np.radians(az))))
    assert np.abs(dbearing[dist > 100.0]).max() < 1e-5
    # Distance flown: the sum of the geodesic steps between the truth's epochs.
    lat_all = np.concatenate([[np.degrees(lat0)], lat_t])
    lon_all = np.concatenate([[np.degrees(lon0)], lon_t])
    _, _, steps = geod.inv(lon_all[:-1], lat_all[:-1], lon_all[1:], lat_all[1:])
    np.testing.assert_allclose(p["distance_flown"], np.cumsum(steps), rtol=0, atol=0.05)
    # Control information: the update means, and heading rate in the 3 deg/s turn.
    np.testing.assert_array_equal(p["omega_x"], sol.omega_ib_b[:, 0])
    heading = sim.euler()[0][rows]
    rate = np.angle(np.exp(1j * np.diff(heading))) / np.diff(sim.t[rows])
    turning = np.abs(rate) > np.radians(2.9)
    assert turning.sum() > 100
    np.testing.assert_allclose(p["heading_rate"][1:][turning], rate[turning], rtol=0, atol=1e-4)


def test_reused_output_buffers_give_the_same_numbers():
    sim = simulate(FLIGHT, rate_hz=50.0)
    fresh = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial)
    n = len(sim.t) // 2
    out = (np.full((n + 5, 11), np.nan), np.full((n + 5, 6), np.nan))
    reused = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, out=out)
    assert np.array_equal(reused.states(), fresh.states())
    assert np.array_equal(reused.f_b, fresh.f_b)
    assert np.shares_memory(reused.t, out[0])
    with pytest.raises(errors.ShapeError) as info:
        navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, out=(out[0][:10], out[1]))
    assert info.value.arg == "out[0]"


def test_esg_navigator_from_python_equals_the_inertial_one_with_ideal_readouts():
    """The simulator's ideal ESG readouts (spin axes fixed in i, read in b at every sample)
    through the electrostatic-gyro navigator: the attitude comes from the two readouts, the
    accelerometers drive the inertial-frame mechanization, and the solution equals the inertial
    navigator's with exact gyro increments, both within the NED accuracy on this flight."""
    sim = simulate(FLIGHT, rate_hz=100.0)
    rows = slice(1, None, 2)
    inertial = navigation.navigate(sim.t, sim.dtheta, sim.dv, sim.initial, mechanization="inertial")
    esg = navigation.navigate(
        sim.t,
        sim.dtheta,
        sim.dv,
        sim.initial,
        mechanization="esg",
        esg=sim.esg,
        esg_reference=sim.initial_aiding[1:7],
    )
    # The readouts give the attitude at each sample's end, not the coning inside the interval
    # that the gyros' increments carry, so under the flight's 25 Hz vibration the two differ
    # by about as much as each differs from the truth (measured 1.6e-3 m against 6e-3 m).
    e_esg = _position_error(esg, sim, rows).max()
    e_inertial = _position_error(inertial, sim, rows).max()
    r_esg = earth.geodetic_to_ecef(esg.lat, esg.lon, esg.h)
    r_inertial = earth.geodetic_to_ecef(inertial.lat, inertial.lon, inertial.h)
    assert np.linalg.norm(r_esg - r_inertial, axis=1).max() <= e_esg + e_inertial
    assert e_esg < 0.02 and np.abs(esg.v_n - sim.v_n[rows]).max() < 1e-4
    q_err = rotation.quat_multiply(rotation.quat_conjugate(sim.q_nb[rows]), esg.q_nb)
    assert np.degrees(np.linalg.norm(rotation.rotvec_from_quat(q_err), axis=1).max()) < 1e-5
    bad = sim.esg.copy()
    bad[100, :3] *= 1.01  # not a unit vector
    with pytest.raises(errors.SchulerError) as info:
        navigation.navigate(
            sim.t,
            sim.dtheta,
            sim.dv,
            sim.initial,
            mechanization="esg",
            esg=bad,
            esg_reference=sim.initial_aiding[1:7],
        )
    assert info.value.arg == "a_b" and info.value.index == 100


def test_esg_streaming_equals_the_batch_call():
    sim = simulate(FLIGHT, rate_hz=50.0)
    reference = sim.initial_aiding[1:7]
    batch = navigation.navigate(
        sim.t,
        sim.dtheta,
        sim.dv,
        sim.initial,
        mechanization="esg",
        esg=sim.esg,
        esg_reference=reference,
    )
    nav = navigation.Navigator(sim.initial, mechanization="esg", esg_reference=reference)
    parts = [
        nav.push(sim.t[a:b], sim.dtheta[a:b], sim.dv[a:b], esg=sim.esg[a:b]).states()
        for a, b in [(0, 777), (777, 778), (778, len(sim.t))]
    ]
    assert np.array_equal(np.concatenate(parts), batch.states())
