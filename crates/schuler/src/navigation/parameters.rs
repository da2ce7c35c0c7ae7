//! Navigation, guidance and control parameters per output epoch (seed: 导航参数 — position,
//! velocity, attitude and heading, 偏流角, 已飞距离, 待飞距离, 航迹角; and 制导和控制信息的提取).
//!
//! Position, velocity, attitude and heading are the [`NavState`] itself (the navigation CSV's
//! `t,lat,lon,h,v_n,v_e,v_d,roll,pitch,heading`). From it, the navigator's last update and a
//! route of waypoints this module derives the rest, one flat [`NavParameters`] per epoch
//! whose [`NavParameters::row`] follows [`PARAMETER_COLUMNS`] (units in [`PARAMETER_UNITS`]).
//!
//! * [`MotionParameters`] (from the state alone): ground speed, track, drift and flight-path
//!   angles;
//! * [`ControlParameters`] (from the state and [`Navigator::last_update_means`]): body
//!   rate, specific force and Euler-angle rates;
//! * [`Guidance`] (streaming, over a [`Route`] of [`Waypoint`]s): distance flown, distance to
//!   go, bearing, desired track, cross-track and along-track distances, time to go, and the
//!   switching of the active waypoint; [`Guidance::parameters`] assembles all three;
//! * the ellipsoidal geodesic it rests on: [`geodesic_inverse`] and [`geodesic_direct`]
//!   (Vincenty 1975), with their checking `try_` forms.
//!
//! ## Motion (航迹角, 偏流角)
//!
//! With `v_n = [v_N, v_E, v_D]` and the heading `psi` of seed eq 7 (Kayton & Fried 1997,
//! *Avionics Navigation Systems*, 2nd ed., ch. 2, for the terms):
//!
//! * ground speed `V = hypot(v_N, v_E)`;
//! * track (course over ground) `chi = atan2(v_E, v_N)` in `[0, 2 pi)`, clockwise from north;
//! * drift angle `delta = chi - psi` wrapped to `(-pi, pi]`: positive when the velocity points
//!   right of the nose (wind from the left);
//! * flight-path angle `gamma = atan2(-v_D, V)` in `[-pi/2, pi/2]`, climbing positive (the
//!   trajectory generator's `gamma`, [`crate::sim::trajectory`]).
//!
//! **Standing still.** Below [`MIN_TRACK_SPEED`] (1 mm/s) of ground speed the direction of
//! motion is noise, so the track and drift angle are NaN; below it in total speed so is the
//! flight-path angle. No value is held over from an earlier epoch: a NaN says "undefined".
//!
//! ## Control information (制导和控制信息)
//!
//! The navigator's last update over `(t_{k-1}, t_k]` of length `T` gives the compensated sums
//! `α = ΣΔθ`, `υ = ΣΔv`; their means `ω_ib^b = α/T` and `f^b = υ/T` are the body rate and
//! specific force an autopilot or guidance law uses ([`Navigator::last_update_means`]; equal
//! to the rate and specific force at the middle of the interval to `O(T²)`: `T²/24` times
//! their second derivative). The rate of the body relative to the navigation frame is
//!
//! `ω_nb^b = ω_ib^b - C_n^b (ω_ie^n + ω_en^n)` (Groves 2013, *Principles of GNSS, Inertial,
//! and Multisensor Integrated Navigation Systems*, 2nd ed., §5.4.1 with eqs 2.123 and 5.44),
//!
//! with `C_n^b` and the Earth terms at the state `t_k`, and the Euler-angle rates follow from
//! the seed's Euler-angle differential equation (欧拉角微分方程) with `n` for `i`
//! ([`crate::attitude::euler_rates`]):
//! `psi' = (ω_y sin gamma_r + ω_z cos gamma_r)/cos theta`,
//! `theta' = ω_y cos gamma_r - ω_z sin gamma_r`, `gamma_r' = ω_x + psi' sin theta` (`gamma_r` the
//! roll). The attitude at the end of the interval meets the mean rate, so the rates are those
//! of the middle of the interval to first order in `T`; in a steady turn or at rest they are
//! exact. Within 1e-6 of ±90 deg pitch ([`crate::attitude::EULER_SINGULARITY_COS`]) the
//! Euler angles are singular and the three rates are NaN; before the first update all control
//! values are NaN.
//!
//! ## Geodesics (Vincenty 1975)
//!
//! Distances and azimuths between points are geodesics on the ellipsoid, by Vincenty's
//! nested-equation solutions (T. Vincenty, "Direct and inverse solutions of geodesics on the
//! ellipsoid with application of nested equations", Survey Review 23(176), 88-93, 1975):
//! on the auxiliary sphere of the reduced latitudes `tan U = (1 - f) tan lat`,
//!
//! ```text
//! u² = cos²α (a² - b²)/b²
//! A  = 1 + u²/16384 (4096 + u² (-768 + u² (320 - 175 u²)))                        (eq 3)
//! B  = u²/1024 (256 + u² (-128 + u² (74 - 47 u²)))                                (eq 4)
//! Δσ = B sin σ (cos 2σm + B/4 (cos σ (2 cos² 2σm - 1)
//!                              - B/6 cos 2σm (4 sin² σ - 3) (4 cos² 2σm - 3)))   (eq 6)
//! s  = b A (σ - Δσ)                                                               (eq 19)
//! ```
//!
//! The inverse problem iterates the longitude on the sphere (eqs 10, 11, 14-18)
//! `λ = L + (1 - C) f sin α (σ + C sin σ (cos 2σm + C cos σ (2 cos² 2σm - 1)))`,
//! `C = f/16 cos²α (4 + f (4 - 3 cos²α))`, from `λ = L` until it changes by less than 1e-14 of
//! the arc `σ` (or 4 ulp of `λ`), and evaluates the sphere (`σ`, `α`, `σm`) at the last `λ`,
//! so that short lines keep their relative accuracy; the direct problem (eqs 1-12) iterates
//! `σ = s/(bA) + Δσ`. On the equator (`cos²α = 0`) `cos 2σ_m = 0` (Vincenty's note).
//!
//! **Accuracy** (measured; `tests/navigation_parameters.rs` unless said otherwise). Vincenty's
//! own test lines (a)-(e) (1975, Table II; Bessel and International ellipsoids, 4,000 to
//! 19,960 km) are reproduced to 0.8 mm and 3e-5 arcsec (the printed values carry 1 mm and
//! 1e-5 arcsec; line (d)'s inverse azimuths, near the antipode, differ from the print by
//! 1e-3 arcsec, as Karney's exact solution of the printed positions does); Karney's WGS-84
//! examples (C. F. F. Karney, "Algorithms for geodesics", J. Geodesy 87, 43-55, 2013,
//! Tables 2 and 3: 10,000 km direct, 4.9 m inverse) to 1.5e-10 deg and 3e-7 m; meridian
//! arcs against Helmert's series in the third flattening to 3e-6 m over 7,700 km
//! (Vincenty's series stop at `u⁸`: 7e-13 of the length) and equatorial arcs `a Δλ` to
//! 1e-9 m. Against pyproj (`Geod(ellps="WGS84")`, Karney's algorithm, exact to 15 nm) on
//! 20,000 random lines of 1 m to 5,000 km, measured once outside the test suite: distance
//! 0.032 mm, azimuths 0.017 mm laterally (error times length), direct position 0.033 mm; on
//! 3,000 lines of 5,000 to 18,000 km: 0.073 mm, 0.46 mm and 0.089 mm, none failing.
//! Vincenty's iteration does not converge for nearly antipodal points (within about 0.7 deg
//! of the antipode, measured; Karney 2013, Table 4's line): the `try_` functions report it,
//! such route legs are refused, and the plain functions return NaN.
//!
//! ## Guidance (已飞距离, 待飞距离)
//!
//! The active leg runs from the previous waypoint (the start position for the first) to the
//! active waypoint `B`; for the present position `P`:
//!
//! * **distance flown**: the length of the ground track on the ellipsoid, the sum of the
//!   geodesic distances between the positions of successive epochs (height ignored: the
//!   ground distance the distances to go are measured in; the path at height `h` is longer by
//!   `h/R`). Each step is exact to Vincenty's accuracy and to about 1e-9 m of rounding (the
//!   positions themselves are doubles in radians; a geodesic cut into 10,000 steps of 5 m
//!   sums to its length within 2e-7 m, into 400 of 1 km within 2e-9 m, tested); between
//!   epochs the path is taken to be a geodesic, which cuts a turn of radius `r` by
//!   `Δs³/(24 r²)` per step. The sum is compensated (Knuth's two-sum);
//! * **distance to go** `s_PB` and **bearing** `beta`: the inverse geodesic `P -> B` (its
//!   length and its azimuth at `P`);
//! * **along-track** `s_AX` and **cross-track** distance, **desired track**: `X` is the foot of
//!   the perpendicular geodesic from `P` to the leg's geodesic. It is found by iterating on
//!   the ellipsoid the right spherical triangle `X P X'` (Napier's rules; the approach of
//!   Baselga & Martínez-Llario, "Intersection and point-to-line solutions for geodesics on the
//!   ellipsoid", Stud. Geophys. Geod. 62, 353-363, 2018): with `X = direct(A, alpha_A, s_AX)`
//!   and its azimuth `alpha_X`, the inverse `X -> P` of length `c` and azimuth `alpha_XP`,
//!   `A = alpha_XP - alpha_X` and the Gaussian radius `R = sqrt(R_M R_N)` at `X`,
//!   `s_AX += R atan2(sin(c/R) cos A, cos(c/R))` until the step is below 1 µm (two or three
//!   iterations from the last epoch's foot). Then the cross-track distance is
//!   `R asin(sin(c/R) sin A)`, which is `±c`, the perpendicular geodesic, at convergence:
//!   **positive right of the desired track** (looking along the leg); the **desired track** is
//!   the leg's azimuth `alpha_X` at the foot (it changes along a long leg);
//! * **time to go**: `s_PB` over the closing speed `v_N cos beta + v_E sin beta`, the rate at
//!   which the distance to go shrinks (the first variation of a geodesic's length); flying
//!   straight at `B` it is `s_PB / V`. It is `+inf` when not approaching (closing speed
//!   `<= 0`, or ground speed below [`MIN_TRACK_SPEED`]); with a cross-track offset it grows as
//!   `B` comes abeam, where `B` is passed.
//!
//! **Switching.** The active waypoint is passed when the along-track distance reaches the leg
//! length (the perpendicular through the waypoint is crossed: abeam, whatever the cross-track
//! offset) or the distance to go is within the capture radius of [`Guidance::new`] (0 for the
//! abeam rule alone); legs shorter than [`MIN_LEG_LENGTH`] are passed at once. Several
//! waypoints may pass in one epoch. After the last one the route is complete: the waypoint is
//! `None` and the waypoint quantities are NaN, while the distance flown goes on.
//!
//! **Cost.** No heap in a step (the route's vectors are allocated once by [`Route::new`]). An
//! epoch with a route takes 4 to 8 geodesic solutions (the step flown, the distance to go,
//! one or two foot iterations from the last foot): about 2 µs (the navigated-flight test,
//! release build).

use std::f64::consts::{PI, TAU};

use nalgebra::Vector3;

use super::state::NavState;
#[cfg(doc)]
use super::Navigator;
use crate::attitude::euler_rates;
use crate::earth::{omega_en_n, omega_ie_n, Ellipsoid, WGS84};
use crate::error::{check_all_finite, check_finite, check_latitude, Error, Result};
use crate::rotation::{check_unit_quaternion, dcm_from_quat};

/// Ground speed \[m/s\] below which the track and drift angle are NaN (and the total speed
/// below which the flight-path angle is): the direction of a motion slower than 1 mm/s is
/// noise.
pub const MIN_TRACK_SPEED: f64 = 1e-3;

/// Length \[m\] below which a leg has no direction: its waypoint is passed at once.
pub const MIN_LEG_LENGTH: f64 = 1e-3;

/// Iterations of Vincenty's inverse before it gives up (nearly antipodal points).
const INVERSE_ITERATIONS: usize = 200;

/// Change of `λ`, relative to the arc `σ`, that ends Vincenty's inverse iteration (or 4 ulp
/// of `λ`, whichever is larger; the sphere is then evaluated once more at the last `λ`, so
/// that `σ` is good to about `f` times this).
const INVERSE_TOLERANCE: f64 = 1e-14;

/// Iterations of Vincenty's direct problem (it converges in a few).
const DIRECT_ITERATIONS: usize = 50;

/// Iterations of the foot-of-perpendicular search.
const FOOT_ITERATIONS: usize = 30;

/// Step \[m\] that ends the foot-of-perpendicular search.
const FOOT_TOLERANCE: f64 = 1e-6;

// ---------------------------------------------------------------------------------------------
// Columns
// ---------------------------------------------------------------------------------------------

/// The unit of a column of [`PARAMETER_COLUMNS`], SI and radians as in the core. The writer
/// converts the angular ones ([`ParameterUnit::is_angular`]) at the edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterUnit {
    /// Metre.
    Metre,
    /// Metre per second.
    MetrePerSecond,
    /// Metre per second squared.
    MetrePerSecondSquared,
    /// Second.
    Second,
    /// Radian.
    Radian,
    /// Radian per second.
    RadianPerSecond,
    /// An index without unit (the active waypoint).
    Index,
}

impl ParameterUnit {
    /// The unit's symbol (`"m"`, `"m/s"`, `"m/s^2"`, `"s"`, `"rad"`, `"rad/s"`, `"-"`).
    pub fn symbol(&self) -> &'static str {
        match self {
            ParameterUnit::Metre => "m",
            ParameterUnit::MetrePerSecond => "m/s",
            ParameterUnit::MetrePerSecondSquared => "m/s^2",
            ParameterUnit::Second => "s",
            ParameterUnit::Radian => "rad",
            ParameterUnit::RadianPerSecond => "rad/s",
            ParameterUnit::Index => "-",
        }
    }

    /// Whether the column is an angle or an angular rate (radians inside the core).
    pub fn is_angular(&self) -> bool {
        matches!(self, ParameterUnit::Radian | ParameterUnit::RadianPerSecond)
    }
}

/// Number of columns of a [`NavParameters::row`].
pub const PARAMETER_COUNT: usize = 21;

/// The column names of [`NavParameters::row`], in order (after the navigation CSV's
/// `t,lat,lon,h,v_n,v_e,v_d,roll,pitch,heading`). Angles (radians inside the core): `track`,
/// `drift_angle`, `flight_path_angle`, `bearing`, `desired_track`; angular rates (rad/s):
/// `omega_x..z`, `heading_rate`, `pitch_rate`, `roll_rate`. `omega_*` and `f_*` are body
/// (FRD) axes. `waypoint` is the index of the active waypoint (NaN when none).
pub const PARAMETER_COLUMNS: &[&str] = &[
    "ground_speed",
    "track",
    "drift_angle",
    "flight_path_angle",
    "distance_flown",
    "waypoint",
    "distance_to_go",
    "bearing",
    "desired_track",
    "cross_track",
    "along_track",
    "time_to_go",
    "omega_x",
    "omega_y",
    "omega_z",
    "f_x",
    "f_y",
    "f_z",
    "heading_rate",
    "pitch_rate",
    "roll_rate",
];

/// The units of [`PARAMETER_COLUMNS`], column by column.
pub const PARAMETER_UNITS: &[ParameterUnit] = {
    use ParameterUnit::*;
    &[
        MetrePerSecond,
        Radian,
        Radian,
        Radian,
        Metre,
        Index,
        Metre,
        Radian,
        Radian,
        Metre,
        Metre,
        Second,
        RadianPerSecond,
        RadianPerSecond,
        RadianPerSecond,
        MetrePerSecondSquared,
        MetrePerSecondSquared,
        MetrePerSecondSquared,
        RadianPerSecond,
        RadianPerSecond,
        RadianPerSecond,
    ]
};

const _: () = assert!(PARAMETER_COLUMNS.len() == PARAMETER_COUNT);
const _: () = assert!(PARAMETER_UNITS.len() == PARAMETER_COUNT);

// ---------------------------------------------------------------------------------------------
// Motion and control
// ---------------------------------------------------------------------------------------------

/// Ground speed, track, drift and flight-path angles of a state
/// ([module docs](self#motion-航迹角-偏流角)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionParameters {
    /// Horizontal speed over the ground `hypot(v_N, v_E)` \[m/s\].
    pub ground_speed: f64,
    /// Track (course over ground, 航迹角) `atan2(v_E, v_N)` in `[0, 2 pi)` \[rad\]; NaN below
    /// [`MIN_TRACK_SPEED`].
    pub track: f64,
    /// Drift angle (偏流角) `track - heading` in `(-pi, pi]` \[rad\]; NaN with the track.
    pub drift_angle: f64,
    /// Flight-path angle `atan2(-v_D, ground_speed)` in `[-pi/2, pi/2]` \[rad\], climbing
    /// positive; NaN when the speed is below [`MIN_TRACK_SPEED`].
    pub flight_path_angle: f64,
}

impl MotionParameters {
    /// The motion parameters of `state` (not checked: NaN in gives NaN out).
    ///
    /// ```
    /// use nalgebra::{Quaternion, Vector3};
    /// use schuler::navigation::{MotionParameters, NavState};
    /// let state = NavState {
    ///     t: 0.0, lat: 0.6, lon: 0.1, h: 3000.0,
    ///     v_n: Vector3::new(0.0, 200.0, -10.0), q_nb: Quaternion::identity(), // heading 0
    /// };
    /// let m = MotionParameters::from_state(&state);
    /// assert_eq!(m.ground_speed, 200.0);
    /// assert!((m.track - std::f64::consts::FRAC_PI_2).abs() < 1e-15); // flying east
    /// assert!((m.drift_angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15); // nose north
    /// assert!((m.flight_path_angle - 0.05_f64.atan()).abs() < 1e-15);
    /// ```
    pub fn from_state(state: &NavState) -> Self {
        let v = &state.v_n;
        let ground_speed = v.x.hypot(v.y);
        let (track, drift_angle) = if ground_speed >= MIN_TRACK_SPEED {
            let track = wrap_two_pi(v.y.atan2(v.x));
            let (heading, _, _) = state.heading_pitch_roll();
            (track, wrap_pi(track - heading))
        } else {
            (f64::NAN, f64::NAN)
        };
        let flight_path_angle = if ground_speed.hypot(v.z) >= MIN_TRACK_SPEED {
            (-v.z).atan2(ground_speed)
        } else {
            f64::NAN
        };
        MotionParameters {
            ground_speed,
            track,
            drift_angle,
            flight_path_angle,
        }
    }
}

/// Body rate, specific force and Euler-angle rates of an epoch
/// ([module docs](self#control-information-制导和控制信息)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlParameters {
    /// Mean body rate `ω_ib^b` over the last update \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Mean specific force `f^b` over the last update \[m/s^2\].
    pub f_b: Vector3<f64>,
    /// Heading rate `psi'` \[rad/s\].
    pub heading_rate: f64,
    /// Pitch rate `theta'` \[rad/s\].
    pub pitch_rate: f64,
    /// Roll rate `gamma'` \[rad/s\].
    pub roll_rate: f64,
}

impl ControlParameters {
    /// The control parameters at `state` from the mean body rate `omega_ib_b` \[rad/s\] and
    /// specific force `f_b` \[m/s^2\] of the last update (the pair of
    /// [`Navigator::last_update_means`]): the Euler-angle rates from
    /// `ω_nb^b = ω_ib^b - C_n^b (ω_ie^n + ω_en^n)` at `state` (WGS-84). NaN rates when the
    /// means are not finite (before the first update) or at gimbal lock; `state` is not
    /// checked.
    ///
    /// ```
    /// use nalgebra::{Quaternion, Vector3};
    /// use schuler::earth::{omega_ie_n, WGS84};
    /// use schuler::navigation::{ControlParameters, NavState};
    /// let state = NavState {
    ///     t: 0.0, lat: 0.7, lon: 0.0, h: 0.0, v_n: Vector3::zeros(), q_nb: Quaternion::identity(),
    /// };
    /// // At rest, level and north: the gyros see the Earth rate and nothing turns.
    /// let f_b = Vector3::new(0.0, 0.0, -9.8);
    /// let c = ControlParameters::new(&state, &omega_ie_n(&WGS84, 0.7), &f_b);
    /// assert!(c.heading_rate.abs() < 1e-20 && c.pitch_rate.abs() < 1e-20);
    /// assert!(c.roll_rate.abs() < 1e-20);
    /// ```
    pub fn new(state: &NavState, omega_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) -> Self {
        let c_bn = dcm_from_quat(&state.q_nb).transpose();
        let omega_in_n =
            omega_ie_n(&WGS84, state.lat) + omega_en_n(&WGS84, state.lat, state.h, &state.v_n);
        let omega_nb_b = omega_ib_b - c_bn * omega_in_n;
        let (heading, pitch, roll) = state.heading_pitch_roll();
        // NaN means (before the first update) and gimbal lock both leave the rates undefined.
        let rates =
            euler_rates(heading, pitch, roll, &omega_nb_b).unwrap_or(Vector3::repeat(f64::NAN));
        ControlParameters {
            omega_ib_b: *omega_ib_b,
            f_b: *f_b,
            heading_rate: rates.x,
            pitch_rate: rates.y,
            roll_rate: rates.z,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Geodesics
// ---------------------------------------------------------------------------------------------

/// The solution of the inverse geodesic problem between two points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodesic {
    /// Length of the geodesic on the ellipsoid \[m\].
    pub distance: f64,
    /// Its azimuth at the first point, clockwise from north in `[0, 2 pi)` \[rad\] (NaN for
    /// coincident points).
    pub azimuth1: f64,
    /// Its forward azimuth at the second point (the direction of travel there) \[rad\].
    pub azimuth2: f64,
}

/// The end of a geodesic: the solution of the direct problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeodesicPoint {
    /// Geodetic latitude \[rad\].
    pub lat: f64,
    /// Longitude in `(-pi, pi]` \[rad\].
    pub lon: f64,
    /// Forward azimuth of the geodesic there, in `[0, 2 pi)` \[rad\].
    pub azimuth: f64,
}

/// `(sin U, cos U)` of the reduced latitude, `tan U = (1 - f) tan lat`, without the tangent.
#[inline]
fn reduced_latitude(f: f64, lat: f64) -> (f64, f64) {
    let (s, c) = lat.sin_cos();
    let s = (1.0 - f) * s;
    let r = s.hypot(c);
    (s / r, c / r)
}

/// The auxiliary-sphere quantities of Vincenty's inverse at one longitude `λ`.
#[derive(Debug, Clone, Copy)]
struct Sphere {
    sin_sigma: f64,
    cos_sigma: f64,
    sigma: f64,
    sin_alpha: f64,
    cos2_alpha: f64,
    cos_2sm: f64,
}

/// Vincenty's `A` and `B` (1975 eqs 3, 4) of `u²`.
#[inline]
fn vincenty_a_b(u2: f64) -> (f64, f64) {
    let a = 1.0 + u2 / 16384.0 * (4096.0 + u2 * (-768.0 + u2 * (320.0 - 175.0 * u2)));
    let b = u2 / 1024.0 * (256.0 + u2 * (-128.0 + u2 * (74.0 - 47.0 * u2)));
    (a, b)
}

/// Vincenty's `Δσ` (1975 eq 6).
#[inline]
fn delta_sigma(b: f64, sin_sigma: f64, cos_sigma: f64, cos_2sm: f64) -> f64 {
    let c2 = cos_2sm * cos_2sm;
    b * sin_sigma
        * (cos_2sm
            + b / 4.0
                * (cos_sigma * (2.0 * c2 - 1.0)
                    - b / 6.0 * cos_2sm * (4.0 * sin_sigma * sin_sigma - 3.0) * (4.0 * c2 - 3.0)))
}

/// The geodesic from `(lat1, lon1)` to `(lat2, lon2)` \[rad\] on `ellipsoid` by Vincenty's
/// inverse solution ([module docs](self#geodesics-vincenty-1975)): length and the azimuths
/// at both ends. The input is not checked; NaN fields when the iteration does not converge
/// (nearly antipodal points). Coincident points give distance 0 and NaN azimuths.
///
/// ```
/// use schuler::earth::WGS84;
/// use schuler::navigation::geodesic_inverse;
/// // Along the equator the geodesic is the equator (for less than (1 - f) pi of longitude).
/// let g = geodesic_inverse(&WGS84, 0.0, 0.0, 0.0, 0.5);
/// assert!((g.distance - WGS84.a * 0.5).abs() < 1e-8);
/// assert!((g.azimuth1 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
#[must_use]
pub fn geodesic_inverse(
    ellipsoid: &Ellipsoid,
    lat1: f64,
    lon1: f64,
    lat2: f64,
    lon2: f64,
) -> Geodesic {
    let f = ellipsoid.f;
    let (a, b) = (ellipsoid.a, ellipsoid.b());
    let l = wrap_pi(lon2 - lon1);
    let (su1, cu1) = reduced_latitude(f, lat1);
    let (su2, cu2) = reduced_latitude(f, lat2);
    let failed = Geodesic {
        distance: f64::NAN,
        azimuth1: f64::NAN,
        azimuth2: f64::NAN,
    };
    // Vincenty 1975 eqs 14-18 at the longitude `lambda` on the sphere.
    let sphere = |lambda: f64| {
        let (sl, cl) = lambda.sin_cos();
        let sin_sigma = (cu2 * sl).hypot(cu1 * su2 - su1 * cu2 * cl);
        let cos_sigma = su1 * su2 + cu1 * cu2 * cl;
        let sin_alpha = if sin_sigma > 0.0 {
            cu1 * cu2 * sl / sin_sigma
        } else {
            0.0
        };
        let cos2_alpha = (1.0 - sin_alpha * sin_alpha).max(0.0);
        let cos_2sm = if cos2_alpha > 0.0 {
            cos_sigma - 2.0 * su1 * su2 / cos2_alpha
        } else {
            0.0
        };
        Sphere {
            sin_sigma,
            cos_sigma,
            sigma: sin_sigma.atan2(cos_sigma),
            sin_alpha,
            cos2_alpha,
            cos_2sm,
        }
    };
    let mut lambda = l;
    let mut p = sphere(lambda);
    let mut converged = false;
    for _ in 0..INVERSE_ITERATIONS {
        if p.sin_sigma == 0.0 {
            if p.cos_sigma > 0.0 {
                return Geodesic {
                    distance: 0.0,
                    azimuth1: f64::NAN,
                    azimuth2: f64::NAN,
                };
            }
            return failed;
        }
        // Eqs 10, 11.
        let c = f / 16.0 * p.cos2_alpha * (4.0 + f * (4.0 - 3.0 * p.cos2_alpha));
        let next = l
            + (1.0 - c)
                * f
                * p.sin_alpha
                * (p.sigma
                    + c * p.sin_sigma
                        * (p.cos_2sm + c * p.cos_sigma * (2.0 * p.cos_2sm * p.cos_2sm - 1.0)));
        if next.abs() > PI {
            return failed;
        }
        let change = (next - lambda).abs();
        let tolerance = (INVERSE_TOLERANCE * p.sigma).max(4.0 * f64::EPSILON * next.abs());
        lambda = next;
        // The sphere at the new longitude: its error is then about f times the last change.
        p = sphere(lambda);
        if change <= tolerance {
            converged = true;
            break;
        }
    }
    if !converged || p.sin_sigma == 0.0 {
        return failed;
    }
    let Sphere {
        sin_sigma,
        cos_sigma,
        sigma,
        cos2_alpha,
        cos_2sm,
        ..
    } = p;
    // Eqs 3, 4, 6, 19-21.
    let u2 = cos2_alpha * (a * a - b * b) / (b * b);
    let (big_a, big_b) = vincenty_a_b(u2);
    let distance = b * big_a * (sigma - delta_sigma(big_b, sin_sigma, cos_sigma, cos_2sm));
    let (sl, cl) = lambda.sin_cos();
    let azimuth1 = wrap_two_pi((cu2 * sl).atan2(cu1 * su2 - su1 * cu2 * cl));
    let azimuth2 = wrap_two_pi((cu1 * sl).atan2(cu1 * su2 * cl - su1 * cu2));
    Geodesic {
        distance,
        azimuth1,
        azimuth2,
    }
}

/// [`geodesic_inverse`] with the input checked.
///
/// # Errors
/// - [`Error::NonFinite`] naming `"lat1"`, `"lon1"`, `"lat2"` or `"lon2"`, and
///   [`Error::OutOfRange`] for a latitude outside `[-pi/2, pi/2]`;
/// - [`Error::Invalid`] naming `"lat2"` when the points are nearly antipodal and Vincenty's
///   iteration does not converge.
pub fn try_geodesic_inverse(
    ellipsoid: &Ellipsoid,
    lat1: f64,
    lon1: f64,
    lat2: f64,
    lon2: f64,
) -> Result<Geodesic> {
    check_latitude("lat1", lat1)?;
    check_finite("lon1", lon1)?;
    check_latitude("lat2", lat2)?;
    check_finite("lon2", lon2)?;
    let g = geodesic_inverse(ellipsoid, lat1, lon1, lat2, lon2);
    if g.distance.is_nan() {
        return Err(antipodal("lat2", lat1, lon1, lat2, lon2));
    }
    Ok(g)
}

/// The end of the geodesic that leaves `(lat1, lon1)` \[rad\] at azimuth `azimuth1` \[rad\]
/// and runs for `distance` \[m\] (negative runs backwards) on `ellipsoid`, by Vincenty's
/// direct solution (1975 eqs 1-12; [module docs](self#geodesics-vincenty-1975)). The input
/// is not checked.
///
/// ```
/// use schuler::earth::WGS84;
/// use schuler::navigation::{geodesic_direct, geodesic_inverse};
/// let p = geodesic_direct(&WGS84, 0.7, 0.1, 1.0, 250_000.0);
/// let g = geodesic_inverse(&WGS84, 0.7, 0.1, p.lat, p.lon);
/// assert!((g.distance - 250_000.0).abs() < 1e-8 && (g.azimuth1 - 1.0).abs() < 1e-14);
/// ```
#[must_use]
pub fn geodesic_direct(
    ellipsoid: &Ellipsoid,
    lat1: f64,
    lon1: f64,
    azimuth1: f64,
    distance: f64,
) -> GeodesicPoint {
    let f = ellipsoid.f;
    let (a, b) = (ellipsoid.a, ellipsoid.b());
    let (su1, cu1) = reduced_latitude(f, lat1);
    let (sa1, ca1) = azimuth1.sin_cos();
    // Eqs 1, 2.
    let sigma1 = su1.atan2(cu1 * ca1);
    let sin_alpha = cu1 * sa1;
    let cos2_alpha = (1.0 - sin_alpha * sin_alpha).max(0.0);
    let u2 = cos2_alpha * (a * a - b * b) / (b * b);
    let (big_a, big_b) = vincenty_a_b(u2);
    // Eqs 5-7.
    let first = distance / (b * big_a);
    let mut sigma = first;
    for _ in 0..DIRECT_ITERATIONS {
        let (ss, cs) = sigma.sin_cos();
        let next = first + delta_sigma(big_b, ss, cs, (2.0 * sigma1 + sigma).cos());
        let change = (next - sigma).abs();
        sigma = next;
        if change < 1e-15 {
            break;
        }
    }
    let (ss, cs) = sigma.sin_cos();
    let cos_2sm = (2.0 * sigma1 + sigma).cos();
    // Eqs 8-12.
    let x = su1 * ss - cu1 * cs * ca1;
    let lat = (su1 * cs + cu1 * ss * ca1).atan2((1.0 - f) * sin_alpha.hypot(x));
    let lambda = (ss * sa1).atan2(cu1 * cs - su1 * ss * ca1);
    let c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha));
    let l = lambda
        - (1.0 - c)
            * f
            * sin_alpha
            * (sigma + c * ss * (cos_2sm + c * cs * (2.0 * cos_2sm * cos_2sm - 1.0)));
    GeodesicPoint {
        lat,
        lon: wrap_pi(lon1 + l),
        azimuth: wrap_two_pi(sin_alpha.atan2(-x)),
    }
}

/// [`geodesic_direct`] with the input checked.
///
/// # Errors
/// [`Error::NonFinite`] naming `"lat1"`, `"lon1"`, `"azimuth1"` or `"distance"`, and
/// [`Error::OutOfRange`] naming `"lat1"` outside `[-pi/2, pi/2]`.
pub fn try_geodesic_direct(
    ellipsoid: &Ellipsoid,
    lat1: f64,
    lon1: f64,
    azimuth1: f64,
    distance: f64,
) -> Result<GeodesicPoint> {
    check_latitude("lat1", lat1)?;
    check_finite("lon1", lon1)?;
    check_finite("azimuth1", azimuth1)?;
    check_finite("distance", distance)?;
    Ok(geodesic_direct(ellipsoid, lat1, lon1, azimuth1, distance))
}

#[cold]
#[inline(never)]
fn antipodal(arg: &'static str, lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> Error {
    Error::invalid(
        arg,
        format!(
            "({:.6}, {:.6}) deg and ({:.6}, {:.6}) deg are nearly antipodal: Vincenty's \
             inverse geodesic does not converge there; split the leg",
            lat1.to_degrees(),
            lon1.to_degrees(),
            lat2.to_degrees(),
            lon2.to_degrees()
        ),
    )
}

// ---------------------------------------------------------------------------------------------
// Route
// ---------------------------------------------------------------------------------------------

/// A waypoint of a [`Route`]: geodetic position \[rad\], optional height \[m\] and name.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// Geodetic latitude \[rad\], in `[-pi/2, pi/2]`.
    pub lat: f64,
    /// Longitude \[rad\] (any finite value).
    pub lon: f64,
    /// Height above the WGS-84 ellipsoid \[m\], if given (carried for the edges; the
    /// guidance here is horizontal).
    pub h: Option<f64>,
    /// A name, if given.
    pub name: Option<String>,
}

impl Waypoint {
    /// A waypoint at `(lat, lon)` \[rad\] without height or name.
    pub fn new(lat: f64, lon: f64) -> Self {
        Waypoint {
            lat,
            lon,
            h: None,
            name: None,
        }
    }

    /// The same waypoint with height `h` \[m\].
    #[must_use]
    pub fn with_height(mut self, h: f64) -> Self {
        self.h = Some(h);
        self
    }

    /// The same waypoint named `name`.
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }
}

/// A leg of a route: the geodesic from its start to a waypoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    /// Latitude of the start \[rad\].
    pub lat: f64,
    /// Longitude of the start \[rad\].
    pub lon: f64,
    /// Azimuth of the leg at its start \[rad\] (NaN for a leg shorter than
    /// [`MIN_LEG_LENGTH`]).
    pub azimuth: f64,
    /// Length \[m\].
    pub length: f64,
}

impl Leg {
    /// The leg from `(lat1, lon1)` to `(lat2, lon2)`; `None` if Vincenty's inverse fails.
    fn between(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> Option<Leg> {
        let g = geodesic_inverse(&WGS84, lat1, lon1, lat2, lon2);
        if g.distance.is_nan() {
            return None;
        }
        Some(Leg {
            lat: lat1,
            lon: lon1,
            azimuth: if g.distance < MIN_LEG_LENGTH {
                f64::NAN
            } else {
                g.azimuth1
            },
            length: g.distance,
        })
    }
}

/// A validated route of waypoints with the geodesic legs between them (WGS-84).
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    waypoints: Vec<Waypoint>,
    /// `legs[k]` runs from waypoint `k` to waypoint `k + 1`.
    legs: Vec<Leg>,
}

impl Route {
    /// The route through `waypoints`, in order (the first leg starts where the guidance
    /// starts, see [`Guidance::new`]). Consecutive waypoints closer than [`MIN_LEG_LENGTH`]
    /// make an empty leg, passed at once.
    ///
    /// # Errors
    /// - [`Error::Invalid`] naming `"waypoints"` for an empty route;
    /// - [`Error::NonFinite`] naming `"waypoint_lat"`, `"waypoint_lon"` or `"waypoint_h"`,
    ///   and [`Error::OutOfRange`] naming `"waypoint_lat"` beyond ±pi/2, at the waypoint's
    ///   index ([`Error::index`]);
    /// - [`Error::Invalid`] naming `"waypoint_lat"` at index `k` when waypoints `k - 1` and
    ///   `k` are nearly antipodal.
    ///
    /// ```
    /// use schuler::navigation::{Route, Waypoint};
    /// let deg = f64::to_radians;
    /// let route = Route::new(vec![
    ///     Waypoint::new(deg(30.0), deg(114.0)).with_name("WP1"),
    ///     Waypoint::new(deg(31.0), deg(114.0)).with_height(3000.0),
    /// ])?;
    /// assert_eq!(route.len(), 2);
    /// // One degree of meridian, 30 to 31 deg N (pyproj's exact geodesic: 110,860.926 m).
    /// assert!((route.legs()[0].length - 110_860.926).abs() < 1e-3);
    /// let bad = Route::new(vec![Waypoint::new(0.1, 0.2), Waypoint::new(f64::NAN, 0.0)]);
    /// let e = bad.unwrap_err();
    /// assert_eq!((e.arg(), e.index()), ("waypoint_lat", Some(1)));
    /// # Ok::<(), schuler::Error>(())
    /// ```
    pub fn new(waypoints: Vec<Waypoint>) -> Result<Route> {
        if waypoints.is_empty() {
            return Err(Error::invalid(
                "waypoints",
                "the route has no waypoints; give at least one",
            ));
        }
        for (k, w) in waypoints.iter().enumerate() {
            check_latitude("waypoint_lat", w.lat).map_err(|e| e.at(k))?;
            check_finite("waypoint_lon", w.lon).map_err(|e| e.at(k))?;
            if let Some(h) = w.h {
                check_finite("waypoint_h", h).map_err(|e| e.at(k))?;
            }
        }
        let mut legs = Vec::with_capacity(waypoints.len() - 1);
        for (k, pair) in waypoints.windows(2).enumerate() {
            let (p, q) = (&pair[0], &pair[1]);
            let leg = Leg::between(p.lat, p.lon, q.lat, q.lon)
                .ok_or_else(|| antipodal("waypoint_lat", p.lat, p.lon, q.lat, q.lon).at(k + 1))?;
            legs.push(leg);
        }
        Ok(Route { waypoints, legs })
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints
    }

    /// The legs between the waypoints: `legs()[k]` runs from waypoint `k` to `k + 1`.
    pub fn legs(&self) -> &[Leg] {
        &self.legs
    }

    /// Number of waypoints (at least 1).
    pub fn len(&self) -> usize {
        self.waypoints.len()
    }

    /// Always false: a route has at least one waypoint.
    pub fn is_empty(&self) -> bool {
        self.waypoints.is_empty()
    }
}

// ---------------------------------------------------------------------------------------------
// Guidance
// ---------------------------------------------------------------------------------------------

/// The guidance quantities of an epoch ([module docs](self#guidance-已飞距离-待飞距离)); the
/// waypoint quantities are NaN without a route or after its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceParameters {
    /// Ground distance flown since the start (已飞距离) \[m\].
    pub distance_flown: f64,
    /// Index of the active waypoint in the route (`None` without a route or after its end).
    pub waypoint: Option<usize>,
    /// Geodesic distance to the active waypoint (待飞距离) \[m\].
    pub distance_to_go: f64,
    /// Azimuth of the geodesic to the active waypoint, here, in `[0, 2 pi)` \[rad\].
    pub bearing: f64,
    /// Azimuth of the leg at the foot of the perpendicular, in `[0, 2 pi)` \[rad\].
    pub desired_track: f64,
    /// Perpendicular geodesic distance from the leg, positive right of the desired track \[m\].
    pub cross_track: f64,
    /// Distance along the leg from its start to the foot of the perpendicular \[m\] (negative
    /// before the start).
    pub along_track: f64,
    /// Time to the active waypoint at the present closing speed \[s\] (`+inf` when not
    /// approaching).
    pub time_to_go: f64,
}

/// All the parameters of an epoch, flat, in the order of [`PARAMETER_COLUMNS`] (after the
/// time): the fields of [`MotionParameters`], [`GuidanceParameters`] and
/// [`ControlParameters`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavParameters {
    /// Time of the state \[s\].
    pub t: f64,
    /// See [`MotionParameters::ground_speed`] \[m/s\].
    pub ground_speed: f64,
    /// See [`MotionParameters::track`] \[rad\].
    pub track: f64,
    /// See [`MotionParameters::drift_angle`] \[rad\].
    pub drift_angle: f64,
    /// See [`MotionParameters::flight_path_angle`] \[rad\].
    pub flight_path_angle: f64,
    /// See [`GuidanceParameters::distance_flown`] \[m\].
    pub distance_flown: f64,
    /// See [`GuidanceParameters::waypoint`].
    pub waypoint: Option<usize>,
    /// See [`GuidanceParameters::distance_to_go`] \[m\].
    pub distance_to_go: f64,
    /// See [`GuidanceParameters::bearing`] \[rad\].
    pub bearing: f64,
    /// See [`GuidanceParameters::desired_track`] \[rad\].
    pub desired_track: f64,
    /// See [`GuidanceParameters::cross_track`] \[m\].
    pub cross_track: f64,
    /// See [`GuidanceParameters::along_track`] \[m\].
    pub along_track: f64,
    /// See [`GuidanceParameters::time_to_go`] \[s\].
    pub time_to_go: f64,
    /// See [`ControlParameters::omega_ib_b`] \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// See [`ControlParameters::f_b`] \[m/s^2\].
    pub f_b: Vector3<f64>,
    /// See [`ControlParameters::heading_rate`] \[rad/s\].
    pub heading_rate: f64,
    /// See [`ControlParameters::pitch_rate`] \[rad/s\].
    pub pitch_rate: f64,
    /// See [`ControlParameters::roll_rate`] \[rad/s\].
    pub roll_rate: f64,
}

impl NavParameters {
    /// The three parts of epoch `t` \[s\] in one record.
    pub fn new(
        t: f64,
        motion: &MotionParameters,
        guidance: &GuidanceParameters,
        control: &ControlParameters,
    ) -> Self {
        NavParameters {
            t,
            ground_speed: motion.ground_speed,
            track: motion.track,
            drift_angle: motion.drift_angle,
            flight_path_angle: motion.flight_path_angle,
            distance_flown: guidance.distance_flown,
            waypoint: guidance.waypoint,
            distance_to_go: guidance.distance_to_go,
            bearing: guidance.bearing,
            desired_track: guidance.desired_track,
            cross_track: guidance.cross_track,
            along_track: guidance.along_track,
            time_to_go: guidance.time_to_go,
            omega_ib_b: control.omega_ib_b,
            f_b: control.f_b,
            heading_rate: control.heading_rate,
            pitch_rate: control.pitch_rate,
            roll_rate: control.roll_rate,
        }
    }

    /// The values in the order of [`PARAMETER_COLUMNS`] (SI and radians; the waypoint index
    /// as a number, NaN when none).
    pub fn row(&self) -> [f64; PARAMETER_COUNT] {
        let (w, f) = (&self.omega_ib_b, &self.f_b);
        [
            self.ground_speed,
            self.track,
            self.drift_angle,
            self.flight_path_angle,
            self.distance_flown,
            self.waypoint.map_or(f64::NAN, |k| k as f64),
            self.distance_to_go,
            self.bearing,
            self.desired_track,
            self.cross_track,
            self.along_track,
            self.time_to_go,
            w.x,
            w.y,
            w.z,
            f.x,
            f.y,
            f.z,
            self.heading_rate,
            self.pitch_rate,
            self.roll_rate,
        ]
    }
}

/// Streaming guidance along a [`Route`] (or just the distance flown, without one): give it
/// every output state in time order ([module docs](self#guidance-已飞距离-待飞距离)).
///
/// It holds the route (allocated once), the active leg, the last position and the distance
/// flown; [`Guidance::update`] allocates nothing. A failed update changes nothing.
///
/// ```
/// use nalgebra::{Quaternion, Vector3};
/// use schuler::navigation::{Guidance, NavState, Route, Waypoint};
/// let deg = f64::to_radians;
/// let start = NavState {
///     t: 0.0, lat: 0.0, lon: 0.0, h: 1000.0,
///     v_n: Vector3::new(0.0, 100.0, 0.0), q_nb: Quaternion::identity(),
/// };
/// let route = Route::new(vec![Waypoint::new(0.0, deg(1.0)), Waypoint::new(deg(1.0), deg(1.0))])?;
/// let mut guidance = Guidance::new(&start, route, 0.0)?;
/// // 10 km east along the equator, 100 m south of it.
/// let (lat, lon) = (deg(-100.0 / 110_574.4), 10_000.0 / 6_378_137.0);
/// let here = NavState { t: 100.0, lat, lon, ..start };
/// let g = guidance.update(&here)?;
/// assert_eq!(g.waypoint, Some(0));
/// assert!((g.along_track - 10_000.0).abs() < 1e-6 && (g.cross_track - 100.0).abs() < 1e-2);
/// assert!((g.desired_track - deg(90.0)).abs() < 1e-12); // east
/// # Ok::<(), schuler::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Guidance {
    route: Option<Route>,
    capture_radius: f64,
    /// Index of the active waypoint (`route.len()` when complete).
    active: usize,
    /// The active leg.
    leg: Leg,
    /// The last foot of the perpendicular on the active leg \[m\] (the next search's start).
    along_track: f64,
    /// The last position \[rad\].
    lat: f64,
    lon: f64,
    /// Distance flown and the compensation of its sum \[m\].
    distance_flown: f64,
    distance_error: f64,
}

impl Guidance {
    /// Guidance along `route` from `start` (the first leg runs from the start position to the
    /// first waypoint), passing a waypoint when it comes abeam or within `capture_radius`
    /// \[m\] (0 for the abeam rule alone).
    ///
    /// # Errors
    /// - those of the state's check (naming `"t"`, `"lat"`, `"lon"`, `"h"`, `"v_n"` or
    ///   `"q_nb"`, see [`Guidance::update`]);
    /// - [`Error::Invalid`] naming `"capture_radius"` unless it is finite and `>= 0`;
    /// - [`Error::Invalid`] naming `"waypoint_lat"` at index 0 when the start and the first
    ///   waypoint are nearly antipodal.
    pub fn new(start: &NavState, route: Route, capture_radius: f64) -> Result<Guidance> {
        check_state(start)?;
        if !(capture_radius.is_finite() && capture_radius >= 0.0) {
            return Err(Error::invalid(
                "capture_radius",
                format!("the capture radius must be finite and >= 0 m, got {capture_radius}"),
            ));
        }
        let first = &route.waypoints[0];
        let leg = Leg::between(start.lat, start.lon, first.lat, first.lon).ok_or_else(|| {
            antipodal("waypoint_lat", start.lat, start.lon, first.lat, first.lon).at(0)
        })?;
        Ok(Guidance {
            route: Some(route),
            capture_radius,
            active: 0,
            leg,
            along_track: 0.0,
            lat: start.lat,
            lon: start.lon,
            distance_flown: 0.0,
            distance_error: 0.0,
        })
    }

    /// Only the distance flown from `start`: the waypoint quantities are NaN.
    ///
    /// # Errors
    /// Those of the state's check, see [`Guidance::update`].
    pub fn without_route(start: &NavState) -> Result<Guidance> {
        check_state(start)?;
        Ok(Guidance {
            route: None,
            capture_radius: 0.0,
            active: 0,
            leg: Leg {
                lat: start.lat,
                lon: start.lon,
                azimuth: f64::NAN,
                length: 0.0,
            },
            along_track: 0.0,
            lat: start.lat,
            lon: start.lon,
            distance_flown: 0.0,
            distance_error: 0.0,
        })
    }

    /// The guidance quantities at `state`, the next output state: the distance flown grows by
    /// the ground distance from the last position, the active waypoint is passed by the
    /// switching rule (possibly several in one call), and the quantities refer to the waypoint
    /// active after that.
    ///
    /// # Errors
    /// - [`Error::NonFinite`] naming `"t"`, `"lat"`, `"lon"`, `"h"`, `"v_n"` or `"q_nb"`,
    ///   [`Error::OutOfRange`] naming `"lat"` beyond ±pi/2, [`Error::NotUnitQuaternion`]
    ///   naming `"q_nb"`;
    /// - [`Error::Invalid`] naming `"lat"` when the position and the active waypoint (or the
    ///   last position) are nearly antipodal, or the foot of the perpendicular on the leg is
    ///   not found (the position a quarter of the Earth away from the leg).
    ///
    /// On error nothing changes.
    pub fn update(&mut self, state: &NavState) -> Result<GuidanceParameters> {
        check_state(state)?;
        let step = geodesic_inverse(&WGS84, self.lat, self.lon, state.lat, state.lon).distance;
        if step.is_nan() {
            return Err(antipodal("lat", self.lat, self.lon, state.lat, state.lon));
        }
        let (distance_flown, distance_error) =
            two_sum(self.distance_flown, step + self.distance_error);
        let mut out = GuidanceParameters {
            distance_flown: distance_flown + distance_error,
            waypoint: None,
            distance_to_go: f64::NAN,
            bearing: f64::NAN,
            desired_track: f64::NAN,
            cross_track: f64::NAN,
            along_track: f64::NAN,
            time_to_go: f64::NAN,
        };
        let (mut active, mut leg, mut along_guess) = (self.active, self.leg, self.along_track);
        if let Some(route) = &self.route {
            while active < route.len() {
                let target = &route.waypoints[active];
                let to_go = geodesic_inverse(&WGS84, state.lat, state.lon, target.lat, target.lon);
                if to_go.distance.is_nan() {
                    return Err(antipodal(
                        "lat", state.lat, state.lon, target.lat, target.lon,
                    ));
                }
                // `None` when the waypoint is passed.
                let remaining =
                    if leg.length < MIN_LEG_LENGTH || to_go.distance <= self.capture_radius {
                        None
                    } else {
                        let foot = perpendicular_foot(&leg, state.lat, state.lon, along_guess)?;
                        (foot.along_track < leg.length).then_some(foot)
                    };
                match remaining {
                    Some(foot) => {
                        out.waypoint = Some(active);
                        out.distance_to_go = to_go.distance;
                        out.bearing = to_go.azimuth1;
                        out.desired_track = foot.azimuth;
                        out.cross_track = foot.cross_track;
                        out.along_track = foot.along_track;
                        out.time_to_go = time_to_go(&state.v_n, to_go.distance, to_go.azimuth1);
                        along_guess = foot.along_track;
                        break;
                    }
                    None => {
                        // The waypoint is passed: the next leg starts there.
                        active += 1;
                        along_guess = 0.0;
                        if let Some(next) = route.legs.get(active - 1) {
                            leg = *next;
                        }
                    }
                }
            }
        }
        self.active = active;
        self.leg = leg;
        self.along_track = along_guess;
        self.lat = state.lat;
        self.lon = state.lon;
        self.distance_flown = distance_flown;
        self.distance_error = distance_error;
        Ok(out)
    }

    /// All parameters at `state`: [`MotionParameters::from_state`], [`Guidance::update`] and
    /// [`ControlParameters::new`] with `means`, the pair of [`Navigator::last_update_means`]
    /// after the update that produced `state`.
    ///
    /// # Errors
    /// Those of [`Guidance::update`].
    pub fn parameters(
        &mut self,
        state: &NavState,
        means: (Vector3<f64>, Vector3<f64>),
    ) -> Result<NavParameters> {
        let guidance = self.update(state)?;
        Ok(NavParameters::new(
            state.t,
            &MotionParameters::from_state(state),
            &guidance,
            &ControlParameters::new(state, &means.0, &means.1),
        ))
    }

    /// The route, if any.
    pub fn route(&self) -> Option<&Route> {
        self.route.as_ref()
    }

    /// Index of the active waypoint (`None` without a route or after its end).
    pub fn active_waypoint(&self) -> Option<usize> {
        self.route
            .as_ref()
            .and_then(|r| (self.active < r.len()).then_some(self.active))
    }

    /// The active leg (`None` without a route or after its end).
    pub fn active_leg(&self) -> Option<&Leg> {
        self.active_waypoint().map(|_| &self.leg)
    }

    /// Ground distance flown so far \[m\].
    pub fn distance_flown(&self) -> f64 {
        self.distance_flown + self.distance_error
    }

    /// The capture radius \[m\].
    pub fn capture_radius(&self) -> f64 {
        self.capture_radius
    }
}

/// The foot of the perpendicular from a point to a leg's geodesic.
#[derive(Debug, Clone, Copy)]
struct Foot {
    along_track: f64,
    cross_track: f64,
    azimuth: f64,
}

/// The foot of the perpendicular geodesic from `(lat, lon)` to the geodesic of `leg`, from the
/// along-track distance `guess` \[m\] ([module docs](self#guidance-已飞距离-待飞距离)).
fn perpendicular_foot(leg: &Leg, lat: f64, lon: f64, guess: f64) -> Result<Foot> {
    let mut along_track = guess;
    for _ in 0..FOOT_ITERATIONS {
        let x = geodesic_direct(&WGS84, leg.lat, leg.lon, leg.azimuth, along_track);
        let to_point = geodesic_inverse(&WGS84, x.lat, x.lon, lat, lon);
        if to_point.distance.is_nan() {
            break;
        }
        if to_point.distance == 0.0 {
            return Ok(Foot {
                along_track,
                cross_track: 0.0,
                azimuth: x.azimuth,
            });
        }
        let (r_m, r_n) = WGS84.radii(x.lat);
        let r = (r_m * r_n).sqrt();
        let (sin_c, cos_c) = (to_point.distance / r).sin_cos();
        let (sin_a, cos_a) = (to_point.azimuth1 - x.azimuth).sin_cos();
        // Napier's rules in the right triangle with hypotenuse c and angle A at X.
        let step = r * (sin_c * cos_a).atan2(cos_c);
        along_track += step;
        if step.abs() < FOOT_TOLERANCE {
            return Ok(Foot {
                along_track,
                cross_track: r * (sin_c * sin_a).clamp(-1.0, 1.0).asin(),
                azimuth: x.azimuth,
            });
        }
    }
    Err(Error::invalid(
        "lat",
        format!(
            "no foot of the perpendicular from ({:.6}, {:.6}) deg to the leg from ({:.6}, \
             {:.6}) deg: the position is too far from the leg",
            lat.to_degrees(),
            lon.to_degrees(),
            leg.lat.to_degrees(),
            leg.lon.to_degrees()
        ),
    ))
}

/// `distance / closing speed`, the closing speed `v_N cos(bearing) + v_E sin(bearing)`;
/// `+inf` when not approaching or standing still.
fn time_to_go(v_n: &Vector3<f64>, distance: f64, bearing: f64) -> f64 {
    let (s, c) = bearing.sin_cos();
    let closing = v_n.x * c + v_n.y * s;
    if v_n.x.hypot(v_n.y) < MIN_TRACK_SPEED || closing <= 0.0 {
        f64::INFINITY
    } else {
        distance / closing
    }
}

/// `(s, e)` with `s = a + b` rounded and `e` its rounding error (Knuth 1998, TAOCP 2
/// §4.2.2).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bp = s - a;
    (s, (a - (s - bp)) + (b - bp))
}

/// The state checked: finite, latitude in range, unit quaternion.
fn check_state(state: &NavState) -> Result<()> {
    check_finite("t", state.t)?;
    check_latitude("lat", state.lat)?;
    check_finite("lon", state.lon)?;
    check_finite("h", state.h)?;
    check_all_finite("v_n", state.v_n.iter())?;
    check_unit_quaternion("q_nb", &state.q_nb)?;
    Ok(())
}

/// Any finite angle wrapped into `(-pi, pi]`.
fn wrap_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

/// Any finite angle wrapped into `[0, 2 pi)` (a result that rounds to `2 pi` becomes 0).
fn wrap_two_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a >= TAU {
        0.0
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping() {
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(7.0) - (7.0 - TAU)).abs() < 1e-15);
        assert_eq!(wrap_two_pi(-1e-300), 0.0);
        assert!((wrap_two_pi(-0.5) - (TAU - 0.5)).abs() < 1e-15);
    }

    #[test]
    fn two_sum_is_exact() {
        let (s, e) = two_sum(1e16, 1.0);
        assert_eq!(s, 1e16);
        assert_eq!(e, 1.0);
    }
}
