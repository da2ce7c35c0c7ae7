//! Kalman-filter fine alignment of a static vehicle with zero-velocity measurements (seed:
//! 初始对准, 精对准).
//!
//! From a coarse attitude the NED mechanization runs at the known, fixed position (latitude and
//! height held, so only the attitude and the velocity are integrated, with two-sample coning and
//! sculling; Titterton & Weston 2004, *Strapdown Inertial Navigation Technology*, 2nd ed.,
//! §11.2; Yan Gongmin 2019, 严恭敏 *捷联惯导算法与组合导航原理*, ch. 6). At rest the navigated
//! velocity is the velocity error, and it is the measurement of a linear error-state Kalman
//! filter with twelve states `x = [φ, δv, ε, ∇]`: the misalignment `φ` (the contract's), the
//! velocity error, the gyro drift `ε` and the accelerometer bias `∇`, all resolved in NED. After
//! every update the attitude and velocity estimates are fed back and those states reset; the
//! drift and bias estimates stay in the state. Per step there is no heap allocation
//! (fixed-size nalgebra matrices).
//!
//! **Limits.** At rest the model has three unobservable directions: along them the estimate
//! keeps its prior, and with the default priors the filter converges to the errors
//! [`super::coarse_alignment_limits`] states, the heading last (through the Earth rate). The
//! start must be within a few degrees (the model is linear): start from
//! [`super::coarse_alignment`] or [`super::inertial_frame_alignment`].
//!
//! **Consistency.** The reported `φ` covariance is the filter's, inflated when the innovations
//! over the second half of the run are larger than the model allows (a disturbed window,
//! somebody walking about, a gust): the reported uncertainty grows with them rather than giving
//! a confident wrong answer.
//!
//! The mechanization, the system matrix and why it is linearised about the known truth, the
//! discretisation, the measurement, the observability and the measured convergence and
//! consistency (`tests/alignment.rs`):
//! `docs/derivations/alignment.md#kalman-fine-alignment-with-zero-velocity-updates-initfiners`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::coarse::STATIC_SPECIFIC_FORCE_TOLERANCE;
use crate::earth::{normal_gravity, omega_ie_n, WGS84};
use crate::error::{check_finite, check_latitude, Error, Result, Row};
use crate::rotation::{
    check_rotation, dcm_from_quat, euler_angles, quat_from_dcm, quat_from_rotvec, quat_multiply,
    rotate_vector, skew,
};

type Mat12 = SMatrix<f64, 12, 12>;
type Vec12 = SVector<f64, 12>;

/// An aligned attitude with its one-sigma uncertainty (the result of the inertial-frame and the
/// fine alignment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignedAttitude {
    /// `C_b^n` (body FRD to NED).
    pub c_nb: Matrix3<f64>,
    /// `q_nb`, scalar first, `q0 >= 0`.
    pub q_nb: nalgebra::Quaternion<f64>,
    /// Heading \[rad\] (seed eq 7).
    pub heading: f64,
    /// Pitch \[rad\].
    pub pitch: f64,
    /// Roll \[rad\].
    pub roll: f64,
    /// Covariance of `φ` (NED) \[rad²\].
    pub phi_covariance: Matrix3<f64>,
    /// One-sigma uncertainty of the roll \[rad\].
    pub roll_sigma: f64,
    /// One-sigma uncertainty of the pitch \[rad\].
    pub pitch_sigma: f64,
    /// One-sigma uncertainty of the heading \[rad\].
    pub heading_sigma: f64,
}

impl AlignedAttitude {
    /// The attitude `C_b^n` with the covariance `p_phi` of its `φ`, turned into roll, pitch and
    /// heading sigmas: a perturbation of the Euler angles rotates `C_b^n` by
    /// `δψ e_D + δθ [-sin ψ, cos ψ, 0] + δγ [cos ψ cos θ, sin ψ cos θ, -sin θ]`, which equals
    /// `-φ`; the Euler covariance is `J P J^T` with `J = -M^{-1}` of those columns. At
    /// `|θ| = 90 deg` heading and roll are not separable and their sigmas are infinite.
    pub fn new(c_nb: &Matrix3<f64>, p_phi: &Matrix3<f64>) -> Self {
        let (heading, pitch, roll) = euler_angles(&c_nb.transpose());
        let q_nb = quat_from_dcm(c_nb);
        let (sp, cp) = pitch.sin_cos();
        let (sh, ch) = heading.sin_cos();
        let m = Matrix3::from_columns(&[
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(-sh, ch, 0.0),
            Vector3::new(ch * cp, sh * cp, -sp),
        ]);
        let (heading_sigma, pitch_sigma, roll_sigma) = match m.try_inverse() {
            Some(inv) if cp.abs() > 1e-9 => {
                let p = inv * p_phi * inv.transpose();
                (p[(0, 0)].sqrt(), p[(1, 1)].sqrt(), p[(2, 2)].sqrt())
            }
            _ => (
                f64::INFINITY,
                p_phi[(0, 0)].max(p_phi[(1, 1)]).sqrt(),
                f64::INFINITY,
            ),
        };
        AlignedAttitude {
            c_nb: *c_nb,
            q_nb,
            heading,
            pitch,
            roll,
            phi_covariance: *p_phi,
            roll_sigma,
            pitch_sigma,
            heading_sigma,
        }
    }
}

/// The settings of [`fine_alignment`]: the noise densities and priors of the filter (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FineConfig {
    /// Filter update interval \[s\], rounded to a whole number of samples (at least one).
    pub update_period: f64,
    /// Angle random walk \[rad/√s\] (default 0.01 deg/√h).
    pub arw: f64,
    /// Velocity random walk \[m/s/√s\] (default 50 µg/√Hz).
    pub vrw: f64,
    /// Prior one-sigma of each gyro drift component \[rad/s\] (default 0.02 deg/h).
    pub gyro_bias_sigma: f64,
    /// Prior one-sigma of each accelerometer bias component \[m/s²\] (default 200 µg).
    pub accel_bias_sigma: f64,
    /// Prior one-sigma of `φ` (N, E, D) \[rad\] (default 1, 1, 10 deg).
    pub attitude_sigma: Vector3<f64>,
    /// One-sigma of the zero-velocity measurement \[m/s\] (default 0.01 m/s: the residual
    /// motion of a vehicle at rest).
    pub velocity_sigma: f64,
}

const DEG: f64 = std::f64::consts::PI / 180.0;
const UG: f64 = 9.80665e-6;

impl Default for FineConfig {
    fn default() -> Self {
        FineConfig {
            update_period: 0.1,
            arw: 0.01 * DEG / 60.0,
            vrw: 50.0 * UG,
            gyro_bias_sigma: 0.02 * DEG / 3600.0,
            accel_bias_sigma: 200.0 * UG,
            attitude_sigma: Vector3::new(1.0, 1.0, 10.0) * DEG,
            velocity_sigma: 0.01,
        }
    }
}

impl FineConfig {
    fn check(&self) -> Result<()> {
        let positive = |arg: &'static str, v: f64| {
            check_finite(arg, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(arg, format!("must be positive, got {v}")))
            }
        };
        positive("update_period", self.update_period)?;
        positive("arw", self.arw)?;
        positive("vrw", self.vrw)?;
        positive("gyro_bias_sigma", self.gyro_bias_sigma)?;
        positive("accel_bias_sigma", self.accel_bias_sigma)?;
        positive("velocity_sigma", self.velocity_sigma)?;
        for &s in self.attitude_sigma.iter() {
            positive("attitude_sigma", s)?;
        }
        Ok(())
    }
}

/// The result of [`fine_alignment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FineAlignment {
    /// The attitude at the last sample and its uncertainty (inflated by the innovation
    /// consistency, see the module docs).
    pub attitude: AlignedAttitude,
    /// Estimated gyro drift (body) \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Its one-sigma \[rad/s\].
    pub gyro_bias_sigma: Vector3<f64>,
    /// Estimated accelerometer bias (body) \[m/s²\].
    pub accel_bias: Vector3<f64>,
    /// Its one-sigma \[m/s²\].
    pub accel_bias_sigma: Vector3<f64>,
    /// Mean normalised innovation squared over the second half of the updates, divided by its
    /// expectation 3 (near 1 when the data fit the model).
    pub innovation_ratio: f64,
    /// The factor the `φ` covariance was multiplied by (1, or `innovation_ratio` when that
    /// exceeds its 99 % bound).
    pub covariance_inflation: f64,
    /// Number of filter updates.
    pub updates: usize,
    /// The filter's covariance at the end, states `φ`, `δv`, gyro drift, accelerometer bias,
    /// all NED, with the `φ` rows and columns scaled by the square root of
    /// [`FineAlignment::covariance_inflation`] (so that its `φ` block is the attitude's
    /// `phi_covariance`): the correlations of the attitude with the drift and bias that
    /// stay unobservable at rest, for a filter that starts from the alignment.
    pub covariance: SMatrix<f64, 12, 12>,
}

/// Check two increment series: equal lengths, at least `min` samples, finite (naming the row).
pub(crate) fn check_increments(
    delta_theta: &[Vector3<f64>],
    delta_v: &[Vector3<f64>],
    dt: f64,
    min: usize,
) -> Result<()> {
    if delta_v.len() != delta_theta.len() {
        return Err(Error::Shape {
            arg: "delta_v",
            expected: format!("({}, 3) to match delta_theta", delta_theta.len()),
            found: format!("({}, 3)", delta_v.len()),
        });
    }
    if delta_theta.len() < min {
        return Err(Error::Shape {
            arg: "delta_theta",
            expected: format!("at least {min} samples"),
            found: format!("({}, 3)", delta_theta.len()),
        });
    }
    check_finite("dt", dt)?;
    if dt <= 0.0 {
        return Err(Error::invalid(
            "dt",
            format!("must be positive, got {dt} s"),
        ));
    }
    for (arg, series) in [("delta_theta", delta_theta), ("delta_v", delta_v)] {
        for (i, v) in series.iter().enumerate() {
            for &value in v.iter() {
                if !value.is_finite() {
                    return Err(Error::NonFinite {
                        arg,
                        row: Row(Some(i)),
                        value,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Check that the data are those of a vehicle at rest in m/s and rad increments: the mean
/// specific force within [`STATIC_SPECIFIC_FORCE_TOLERANCE`] of gravity in magnitude, and that
/// of every block of `block` samples within it of the whole window's mean vector (naming
/// `delta_v` and the block's first row), the mean rate below `3 Ω` (naming `delta_theta`).
fn check_static(
    delta_theta: &[Vector3<f64>],
    delta_v: &[Vector3<f64>],
    dt: f64,
    g: f64,
    block: usize,
) -> Result<()> {
    let n = delta_v.len();
    let mean_f = delta_v.iter().sum::<Vector3<f64>>() / (n as f64 * dt);
    if (mean_f.norm() - g).abs() > STATIC_SPECIFIC_FORCE_TOLERANCE {
        return Err(Error::invalid(
            "delta_v",
            format!(
                "the mean |f| = {:.4} m/s^2 is not the {g:.4} m/s^2 of gravity: not static, or \
                 not velocity increments in m/s (rates? wrong dt?)",
                mean_f.norm()
            ),
        ));
    }
    for (k, chunk) in delta_v.chunks(block).enumerate() {
        let f = chunk.iter().sum::<Vector3<f64>>() / (chunk.len() as f64 * dt);
        if (f - mean_f).norm() > STATIC_SPECIFIC_FORCE_TOLERANCE {
            return Err(Error::Invalid {
                arg: "delta_v",
                row: Row(Some(k * block)),
                reason: format!(
                    "the mean specific force over {} samples from here differs by {:.4} m/s^2 \
                     from that of the whole window: the vehicle moves; fine alignment needs it \
                     at rest",
                    chunk.len(),
                    (f - mean_f).norm()
                ),
            });
        }
    }
    let mean_w = delta_theta.iter().sum::<Vector3<f64>>() / (n as f64 * dt);
    if mean_w.norm() > 3.0 * WGS84.omega_ie {
        return Err(Error::invalid(
            "delta_theta",
            format!(
                "the mean rate {:.3e} rad/s is far above the Earth rate {:.3e}: not at rest, or \
                 not angle increments in rad (rates? degrees?)",
                mean_w.norm(),
                WGS84.omega_ie
            ),
        ));
    }
    Ok(())
}

/// The two-sample coning and sculling compensated rotation vector and velocity increment of a
/// sample, in the body frame at the start of its interval (the formulas:
/// `docs/derivations/alignment.md#kalman-fine-alignment-with-zero-velocity-updates-initfiners`).
#[inline]
pub(crate) fn compensated(
    dtheta: &Vector3<f64>,
    dv: &Vector3<f64>,
    dtheta_prev: &Vector3<f64>,
    dv_prev: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let alpha = dtheta + dtheta_prev.cross(dtheta) / 12.0;
    let dv_rot =
        dv + 0.5 * dtheta.cross(dv) + (dtheta_prev.cross(dv) + dv_prev.cross(dtheta)) / 12.0;
    (alpha, dv_rot)
}

/// The 99 % upper bound of the mean of `count` independent χ²(3) values divided by 3
/// (Wilson & Hilferty 1931: `χ²_p(k) ≈ k (1 - 2/(9k) + z_p √(2/(9k)))³`, `z_0.99 = 2.3263`).
fn chi2_mean_bound(count: usize) -> f64 {
    let k = 3.0 * count.max(1) as f64;
    let a = 2.0 / (9.0 * k);
    (1.0 - a + 2.3263 * a.sqrt()).powi(3)
}

/// Kalman fine alignment on the increments `delta_theta` \[rad\] and `delta_v` \[m/s\] (body,
/// one row per sample of interval `dt` \[s\]) of a vehicle at rest at latitude `lat` \[rad\],
/// height `h` \[m\], starting from the attitude `c_nb0` (`C_b^n`, e.g. a coarse alignment on
/// the same or earlier data) with the filter settings `config` (module docs). The attitude
/// returned is that at the last sample.
///
/// # Errors
/// - [`Error::Shape`] naming `delta_v` when the lengths differ, `delta_theta` for fewer than 10
///   samples;
/// - [`Error::NonFinite`] naming `delta_theta` or `delta_v` and the row, `dt`, `lat`, `h` or a
///   config field; [`Error::Invalid`] for a non-positive `dt` or config value;
/// - [`Error::NotRotation`] naming `c_nb0`;
/// - [`Error::Invalid`] naming `delta_v` when the mean specific force is not gravity (not m/s,
///   not at rest), and the first row of a one-second block whose mean differs from the
///   window's by more than [`STATIC_SPECIFIC_FORCE_TOLERANCE`] (the vehicle moves);
///   `delta_theta` when the mean rate is above `3 Ω` (not at rest, or not rad), `lat` within
///   about 3 deg of a pole (the heading is not observable there).
pub fn fine_alignment(
    delta_theta: &[Vector3<f64>],
    delta_v: &[Vector3<f64>],
    dt: f64,
    lat: f64,
    h: f64,
    c_nb0: &Matrix3<f64>,
    config: &FineConfig,
) -> Result<FineAlignment> {
    check_increments(delta_theta, delta_v, dt, 10)?;
    check_latitude("lat", lat)?;
    check_finite("h", h)?;
    if lat.cos() < super::coarse::MIN_HORIZONTAL_EARTH_RATE {
        return Err(Error::invalid(
            "lat",
            "too near a pole: the heading is not observable from the Earth rate",
        ));
    }
    check_rotation("c_nb0", c_nb0)?;
    config.check()?;
    let g = normal_gravity(lat, h);
    let block = ((1.0 / dt).round() as usize).max(1);
    check_static(delta_theta, delta_v, dt, g, block)?;

    let n = delta_theta.len();
    let m = ((config.update_period / dt).round() as usize).clamp(1, n);
    let omega_ie_n = omega_ie_n(&WGS84, lat);
    let g_n = Vector3::new(0.0, 0.0, g);
    // The navigation frame at the start of a sample seen from the one at its end.
    let earth_turn = quat_from_rotvec(&(-omega_ie_n * dt));
    let mut q_nb = quat_from_dcm(c_nb0);
    let mut v = Vector3::zeros();
    let mut x_bias = Vec12::zeros();

    let mut p = Mat12::zeros();
    for i in 0..3 {
        p[(i, i)] = config.attitude_sigma[i].powi(2);
        p[(6 + i, 6 + i)] = config.gyro_bias_sigma.powi(2);
        p[(9 + i, 9 + i)] = config.accel_bias_sigma.powi(2);
    }
    let mut q_c = Mat12::zeros();
    for i in 0..3 {
        q_c[(i, i)] = config.arw.powi(2);
        q_c[(3 + i, 3 + i)] = config.vrw.powi(2);
    }
    let r = Matrix3::identity() * config.velocity_sigma.powi(2);
    let total_updates = n.div_ceil(m);
    let mut nis_sum = 0.0;
    let mut nis_count = 0usize;
    let mut updates = 0usize;

    let (mut dtheta_prev, mut dv_prev) = (Vector3::zeros(), Vector3::zeros());
    let mut in_interval = 0usize;
    for k in 0..n {
        let dtheta = delta_theta[k];
        let dv = delta_v[k];
        let (alpha, dv_b) = compensated(&dtheta, &dv, &dtheta_prev, &dv_prev);
        let dv_n = rotate_vector(&q_nb, &dv_b);
        v += dv_n + (g_n - 2.0 * omega_ie_n.cross(&v)) * dt;
        q_nb = quat_multiply(
            &quat_multiply(&earth_turn, &q_nb),
            &quat_from_rotvec(&alpha),
        );
        q_nb /= q_nb.norm();
        dtheta_prev = dtheta;
        dv_prev = dv;
        in_interval += 1;
        if in_interval < m && k + 1 < n {
            continue;
        }
        // Predict over the interval.
        let t = in_interval as f64 * dt;
        // At rest the true specific force is -g^n: linearising about it rather than about the
        // computed f^n (tilted by the attitude error still to be found) keeps the unobservable
        // directions of the model fixed, so that early large errors do not feed spurious
        // information into the heading through products of tilt and heading errors.
        let f_n = -g_n;
        let mut f = Mat12::zeros();
        f.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-skew(&omega_ie_n)));
        f.fixed_view_mut::<3, 3>(0, 6)
            .copy_from(&(-Matrix3::identity()));
        f.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&f_n));
        f.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-2.0 * skew(&omega_ie_n)));
        f.fixed_view_mut::<3, 3>(3, 9)
            .copy_from(&Matrix3::identity());
        let ft = f * t;
        let phi = Mat12::identity() + ft + ft * ft * 0.5;
        let q_d = (phi * q_c * phi.transpose() + q_c) * (0.5 * t);
        p = phi * p * phi.transpose() + q_d;
        // Zero-velocity update: z = v, H = [0 I 0 0].
        let s = p.fixed_view::<3, 3>(3, 3) + r;
        let Some(s_inv) = s.try_inverse() else {
            return Err(Error::invalid(
                "config",
                "the innovation covariance became singular: noise densities too small?",
            ));
        };
        let p_h = p.fixed_view::<12, 3>(0, 3).into_owned();
        let gain = p_h * s_inv;
        // Prediction of the state: φ and δv are zero after the last feedback, the drift and
        // bias states carry over.
        let x_pred: Vec12 = phi * x_bias;
        let innovation = v - x_pred.fixed_rows::<3>(3);
        let x: Vec12 = x_pred + gain * innovation;
        let nis = innovation.dot(&(s_inv * innovation));
        if 2 * (updates + 1) > total_updates {
            nis_sum += nis;
            nis_count += 1;
        }
        let mut i_kh = Mat12::identity();
        let mut columns = i_kh.fixed_view_mut::<12, 3>(0, 3);
        columns -= gain;
        p = i_kh * p * i_kh.transpose() + gain * r * gain.transpose();
        p = (p + p.transpose()) * 0.5;
        // Close the loop on the attitude and the velocity; the drift and bias estimates stay in
        // the state (the increments are not compensated during the run).
        let dphi = x.fixed_rows::<3>(0).into_owned();
        q_nb = quat_multiply(&quat_from_rotvec(&dphi), &q_nb);
        v -= x.fixed_rows::<3>(3);
        x_bias = x;
        x_bias.fixed_rows_mut::<6>(0).fill(0.0);
        updates += 1;
        in_interval = 0;
    }
    let innovation_ratio = nis_sum / (3.0 * nis_count.max(1) as f64);
    let covariance_inflation = if innovation_ratio > chi2_mean_bound(nis_count) {
        innovation_ratio
    } else {
        1.0
    };
    let mut covariance = p;
    for k in 0..3 {
        covariance.row_mut(k).scale_mut(covariance_inflation.sqrt());
        covariance
            .column_mut(k)
            .scale_mut(covariance_inflation.sqrt());
    }
    let p_phi = covariance.fixed_view::<3, 3>(0, 0).into_owned();
    let c_nb = dcm_from_quat(&q_nb);
    // The drift and bias states are resolved in NED (constant for a vehicle at rest, so that the
    // model's unobservable directions do not turn with the attitude corrections); in body axes:
    let c_bn = c_nb.transpose();
    let gyro_bias = c_bn * x_bias.fixed_rows::<3>(6);
    let accel_bias = c_bn * x_bias.fixed_rows::<3>(9);
    let body_sigma = |i: usize| {
        let p_n = p.fixed_view::<3, 3>(i, i).into_owned();
        (c_bn * p_n * c_nb).diagonal().map(f64::sqrt)
    };
    Ok(FineAlignment {
        attitude: AlignedAttitude::new(&c_nb, &p_phi),
        gyro_bias,
        gyro_bias_sigma: body_sigma(6),
        accel_bias,
        accel_bias_sigma: body_sigma(9),
        innovation_ratio,
        covariance_inflation,
        updates,
        covariance,
    })
}
