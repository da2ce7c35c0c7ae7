"""Attitude algorithms against closed-form motion, scipy and the published coning results."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from schuler import attitude, errors, rotation

DEG = math.pi / 180


def attitude_error(q_true: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Angle [rad] of q_true* o q."""
    e = rotation.quat_multiply(rotation.quat_conjugate(q_true), q)
    return np.linalg.norm(rotation.rotvec_from_quat(e), axis=-1)


def test_constant_rate_is_exact_for_closed_forms(rng):
    omega = np.array([0.3, -0.2, 0.5])
    h, n = 0.01, 400
    dtheta = np.tile(omega * h, (n, 1))
    q0 = rotation.quat_normalize(rng.normal(size=4))
    t = h * np.arange(1, n + 1)
    # Truth from scipy: q_ib(t) = q0 o exp(omega t).
    truth = (
        Rotation.from_quat(q0[[1, 2, 3, 0]]) * Rotation.from_rotvec(np.outer(t, omega))
    ).as_quat()
    truth = rotation.quat_normalize(truth[:, [3, 0, 1, 2]])
    for method, samples, coning in [
        ("quaternion", 1, None),
        ("dcm", 1, None),
        ("rotation-vector", 1, "previous"),
        ("rotation-vector", 4, "optimal"),
        ("rotation-vector", 3, "polynomial"),
        ("two-speed", 4, None),
    ]:
        q = attitude.integrate(dtheta, q0, method=method, samples=samples, coning=coning)
        assert q.shape == (n // samples, 4)
        assert attitude_error(truth[samples - 1 :: samples], q).max() < 1e-13, method


def test_default_call_of_the_issue():
    dtheta = attitude.coning_increments(1 * DEG, 2 * np.pi, 0.01, 1000)
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q = attitude.integrate(dtheta, q0, method="rotation-vector", samples=2, coning="optimal")
    assert q.shape == (500, 4)
    assert np.array_equal(q, attitude.integrate(dtheta, q0))  # those are the defaults


def test_coning_accuracy_improves_with_the_algorithm():
    alpha, omega, h, n = 1 * DEG, 2 * np.pi * 10, 0.002, 6000
    dtheta = attitude.coning_increments(alpha, omega, h, n)
    q0 = attitude.coning_attitude(alpha, omega, 0.0)
    truth = attitude.coning_attitude(alpha, omega, n * h)
    errors_by = {}
    for label, kwargs in {
        "none": {"samples": 1, "coning": "none"},
        "previous": {"samples": 1, "coning": "previous"},
        "optimal-2": {"samples": 2},
        "optimal-3": {"samples": 3},
    }.items():
        q = attitude.integrate(dtheta, q0, **kwargs)
        errors_by[label] = attitude_error(truth, q[-1])
    assert errors_by["none"] > 100 * errors_by["previous"]
    assert errors_by["previous"] > errors_by["optimal-3"]
    assert errors_by["optimal-2"] > 10 * errors_by["optimal-3"]


@pytest.mark.parametrize(
    ("samples", "published"),
    [
        (2, [2 / 3]),
        (3, [9 / 20, 27 / 20]),
        (4, [54 / 105, 92 / 105, 214 / 105]),
        (5, [250 / 504, 525 / 504, 650 / 504, 1375 / 504]),
        (6, [2315 / 4620, 4558 / 4620, 7296 / 4620, 7834 / 4620, 15797 / 4620]),
    ],
)
def test_optimal_coefficients_match_the_published_table(samples, published):
    k = attitude.coning_coefficients("optimal", samples)
    # The optimal sets weight earlier samples against the last one: (sum c_i dtheta_i) x dtheta_N.
    assert np.abs(k[: samples - 1, samples - 1] - published).max() < 1e-12


def test_polynomial_coefficients_match_qin():
    k3 = attitude.coning_coefficients("polynomial", 3)
    assert np.abs([k3[0, 2], k3[0, 1], k3[1, 2]] - np.array([33, 57, 57]) / 80).max() < 1e-12
    k4 = attitude.coning_coefficients("polynomial", 4)
    got = [k4[0, 1], k4[2, 3], k4[0, 2], k4[1, 3], k4[0, 3], k4[1, 2]]
    assert np.abs(got - np.array([736, 736, 334, 334, 526, 654]) / 945).max() < 1e-12


@pytest.mark.parametrize(
    ("samples", "denominator", "power"), [(2, 960, 4), (3, 204120, 6), (4, 82575360, 8)]
)
def test_residual_drift_formula_is_the_published_one(samples, denominator, power):
    alpha, omega, h = 0.1 * DEG, 60.0, 0.005
    big_t = samples * h
    published = alpha**2 * omega * (omega * big_t) ** power / denominator
    predicted = attitude.residual_coning_drift("optimal", samples, alpha, omega, h)
    assert abs(abs(predicted) / published - 1) < 1e-12


@pytest.mark.parametrize("samples", [2, 3, 4])
def test_simulated_drift_matches_prediction(samples):
    h = 0.005
    d = attitude.coning_drift(0.1 * DEG, 0.3 / h, h, 60.0, samples=samples)
    assert 0.9 < d.ratio < 1.1, d


def test_rk_orders_on_sampled_coning_rates():
    alpha, omega = 5 * DEG, 2 * np.pi
    # Not a whole number of coning periods: there RK1's leading error cancels.
    duration = 1.37
    for representation, method, expected in [
        ("quaternion", "rk1", 2),
        ("dcm", "rk2", 4),
        ("rotation-vector", "rk4", 16),
        ("euler", "rk4", 16),
    ]:
        errs = []
        for n in (200, 400):
            dt = duration / n
            t = dt * np.arange(n + 1)
            # The coning rate, sampled (written out here from its definition).
            s_a = np.sin(alpha)
            omega_b = np.column_stack(
                [
                    np.full_like(t, -2 * omega * np.sin(alpha / 2) ** 2),
                    -omega * s_a * np.sin(omega * t),
                    omega * s_a * np.cos(omega * t),
                ]
            )
            q0 = attitude.coning_attitude(alpha, omega, 0.0)
            q = attitude.integrate_rates(
                omega_b, q0, dt, representation=representation, method=method
            )
            errs.append(attitude_error(attitude.coning_attitude(alpha, omega, duration), q[-1]))
        ratio = errs[0] / errs[1]
        assert 0.8 * expected < ratio < 1.2 * expected, (representation, method, ratio)


def test_rate_extraction():
    alpha, omega, h, n = 2 * DEG, 2 * np.pi * 3, 0.002, 500
    dtheta = attitude.coning_increments(alpha, omega, h, n)
    t_end = h * np.arange(1, n + 1)
    s_a = np.sin(alpha)
    true_end = np.column_stack(
        [
            np.full(n, -2 * omega * np.sin(alpha / 2) ** 2),
            -omega * s_a * np.sin(omega * t_end),
            omega * s_a * np.cos(omega * t_end),
        ]
    )
    linear = attitude.extract_rates(dtheta, h, "linear")
    assert np.abs(linear - true_end)[1:].max() < 1e-3 * np.abs(true_end).max()
    q0 = attitude.coning_attitude(alpha, omega, 0.0)
    truth = attitude.coning_attitude(alpha, omega, n * h)
    e_lin = attitude_error(
        truth, attitude.integrate_increments_rk(dtheta, q0, h, extraction="linear")[-1]
    )
    e_const = attitude_error(
        truth, attitude.integrate_increments_rk(dtheta, q0, h, extraction="constant")[-1]
    )
    assert e_lin < e_const / 10


def test_fixed_increment_algorithm_on_coning():
    alpha, omega, quantum = 1 * DEG, 2 * np.pi * 2, 5e-6
    t, axis, sign = attitude.coning_pulse_events(alpha, omega, 3.0, quantum)
    assert len(t) > 1000 and np.all(np.diff(t) >= 0)
    assert set(np.unique(axis)) <= {0, 1, 2} and set(np.unique(sign)) <= {-1, 1}
    q0 = attitude.coning_attitude(alpha, omega, 0.0)
    q = attitude.integrate_pulses(t, axis, sign, q0, quantum)
    err = attitude_error(attitude.coning_attitude(alpha, omega, t), q)
    # Each axis is at most one quantum behind, so the error stays of the order of the quantum
    # plus the accumulated non-commutativity of the single-axis steps.
    assert err.max() < 20 * quantum


def test_bad_input():
    q0 = np.array([1.0, 0, 0, 0])
    dtheta = np.zeros((10, 3))
    dtheta[7, 1] = np.nan
    with pytest.raises(errors.NonFiniteError) as info:
        attitude.integrate(dtheta, q0)
    assert info.value.index == 7
    with pytest.raises(errors.NotUnitQuaternionError):
        attitude.integrate(np.zeros((4, 3)), [1.0, 1.0, 0, 0])
    for samples in (0, 7):
        with pytest.raises(errors.SchulerError) as info:
            attitude.integrate(np.zeros((14, 3)), q0, samples=samples)
        assert info.value.arg == "samples"
    with pytest.raises(errors.SchulerError) as info:
        attitude.integrate(np.zeros((4, 3)), q0, method="euler")  # type: ignore[arg-type]
    assert info.value.arg == "method"
    with pytest.raises(errors.SchulerError) as info:
        attitude.integrate(np.zeros((4, 3)), q0, coning="best")  # type: ignore[arg-type]
    assert info.value.arg == "coning"
    with pytest.raises(errors.ShapeError):
        attitude.integrate(np.zeros((4, 2)), q0)
    with pytest.raises(errors.ShapeError):
        attitude.integrate(np.zeros((4, 3)), [1.0, 0, 0])


def test_angles_after_every_update():
    heading, pitch, roll = 0.3, -0.2, 1.0
    c_bi = rotation.attitude_matrix(heading, pitch, roll)  # C_i^b, same convention as C_n^b
    q_ib = rotation.quat_from_dcm(c_bi.T)
    q = attitude.integrate(np.zeros((6, 3)), q_ib, samples=2)
    h, p, r = attitude.angles(q)
    assert h.shape == (3,)
    assert np.abs(h - heading).max() < 1e-14
    assert np.abs(p - pitch).max() < 1e-14
    assert np.abs(r - roll).max() < 1e-14


def test_double_vector_attitude_against_scipy_align_vectors(rng):
    """Wahba's problem with two weighted, noisy vector pairs: the closed form equals scipy's
    ``Rotation.align_vectors`` (Kabsch/SVD, an independent implementation) on 500 random cases,
    and is exact for consistent data."""
    from scipy.spatial.transform import Rotation

    n = 500
    c_ib = Rotation.random(n, random_state=1).as_matrix()
    a_b = rng.normal(size=(n, 3))
    b_b = rng.normal(size=(n, 3))
    a_b /= np.linalg.norm(a_b, axis=1, keepdims=True)
    b_b /= np.linalg.norm(b_b, axis=1, keepdims=True)
    a_i = np.einsum("nij,nj->ni", c_ib, a_b)
    b_i = np.einsum("nij,nj->ni", c_ib, b_b)
    exact = attitude.from_vector_pairs(a_b, b_b, a_i, b_i)
    assert np.abs(exact - c_ib).max() < 1e-12
    # Noisy body vectors, unequal weights.
    noisy_a = a_b + 1e-3 * rng.normal(size=(n, 3))
    noisy_b = b_b + 3e-3 * rng.normal(size=(n, 3))
    noisy_a /= np.linalg.norm(noisy_a, axis=1, keepdims=True)
    noisy_b /= np.linalg.norm(noisy_b, axis=1, keepdims=True)
    w_a, w_b = 1.0 / 1e-3**2, 1.0 / 3e-3**2
    ours = attitude.from_vector_pairs(noisy_a, noisy_b, a_i, b_i, weights=(w_a, w_b))
    worst = 0.0
    for k in range(n):
        ref, _ = Rotation.align_vectors(
            np.stack([a_i[k], b_i[k]]), np.stack([noisy_a[k], noisy_b[k]]), weights=[w_a, w_b]
        )
        worst = max(worst, np.abs(ours[k] - ref.as_matrix()).max())
    assert worst < 1e-10


def test_double_vector_covariance_and_bad_pairs():
    a_b, b_b = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    p = attitude.vector_pair_covariance(a_b, b_b, 1e-4, 1e-4)
    # Orthogonal pair, equal noise: sigma^2 about each vector's own axis (only the other sees
    # it), sigma^2 / 2 about their normal.
    np.testing.assert_allclose(np.diag(p), [1e-8, 1e-8, 0.5e-8], rtol=1e-12)
    with pytest.raises(errors.SchulerError) as info:
        attitude.from_vector_pairs(a_b, a_b * 1.0 + [0.0, 1e-4, 0.0], a_b, b_b)
    assert info.value.arg == "b_b"
    with pytest.raises(errors.SchulerError) as info:
        attitude.from_vector_pairs(a_b * 2.0, b_b, a_b, b_b)
    assert info.value.arg == "a_b"
