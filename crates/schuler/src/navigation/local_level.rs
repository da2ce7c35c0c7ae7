//! One update of the geographic-frame (NED) mechanization from the body increments: Earth
//! terms, velocity, position, vertical channel and attitude, in that order. The equations are
//! in the [module docs](super#one-update); this file is their implementation.
//!
//! **Cost.** The sines and cosines of latitude are carried with the state, and those of the
//! nearby latitudes an update needs (the middle of the interval, the new latitude) follow from
//! them by the addition theorem with short series in the small offset; the radii at the middle
//! latitude follow from those at the Earth-term point by their first derivative. Latitude and
//! longitude are extracted from the propagated position matrix (seed eq 5) incrementally, by
//! the small angles between the old and new rows. Every [`RESYNC_EVERY`] updates the carried
//! values are recomputed exactly (`sin_cos`, [`lat_lon`]) and `C_e^n` re-orthonormalised, so
//! rounding cannot accumulate. One update then costs no trigonometric call besides the
//! rotation-vector conversions.

use nalgebra::{Matrix3, Quaternion, Vector3};

use super::body::BodyUpdate;
use super::config::{EarthTerms, NavConfig, PositionUpdate, Vertical};
use super::shared::{attitude_update, damp_vertical, specific_force_increment};
use super::state::{check_polar, NavState};
use super::vertical::DampingGains;
use crate::earth::{lat_lon, position_matrix, Gravity, GAMMA_E, SOMIGLIANA_K, WGS84};
use crate::error::Result;
use crate::rotation::{dcm_from_rotvec, orthonormalize, rotate_vector};

/// Updates between two exact recomputations of the carried sine and cosine of latitude, of
/// latitude and longitude from `C_e^n`, and re-orthonormalisations of `C_e^n`.
pub(crate) const RESYNC_EVERY: u32 = 256;

/// Offsets \[rad\] below which [`offset_sin_cos`] and [`small_asin`] use their series.
const SERIES_LIMIT: f64 = 1e-3;

/// Latitude offsets \[rad\] below which the radii are carried by their first derivative
/// (the second-order term, about `3 e² d²/2` relative, is then below 1e-14).
const RADII_TAYLOR_LIMIT: f64 = 1e-6;

const SIXTH: f64 = 1.0 / 6.0;
const TWENTY_FOURTH: f64 = 1.0 / 24.0;
const ONE_OVER_120: f64 = 1.0 / 120.0;
const THREE_FORTIETHS: f64 = 3.0 / 40.0;

/// The Earth quantities at one point, from `sin lat` and `cos lat`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EarthPoint {
    pub sin_lat: f64,
    pub cos_lat: f64,
    /// `1/w`, `w = √(1 - e² sin² lat)`.
    inv_w: f64,
    /// Meridian radius `R_M` \[m\].
    pub r_m: f64,
    /// Transverse radius `R_N` \[m\].
    pub r_n: f64,
}

impl EarthPoint {
    /// The WGS-84 radii `R_N = a/w`, `R_M = R_N (1 - e²)/w²`, `w = √(1 - e² sin² lat)` (the
    /// formulas of [`crate::earth::Ellipsoid::radii`], from the sine).
    #[inline]
    pub fn new(sin_lat: f64, cos_lat: f64) -> Self {
        let e2 = WGS84.e2();
        let inv_w = 1.0 / (1.0 - e2 * sin_lat * sin_lat).sqrt();
        let r_n = WGS84.a * inv_w;
        EarthPoint {
            sin_lat,
            cos_lat,
            inv_w,
            r_m: r_n * (1.0 - e2) * inv_w * inv_w,
            r_n,
        }
    }

    /// `(R_M, R_N)` \[m\] at the latitude `d` \[rad\] away, by the first derivatives
    /// `R_N' = R_N e² sin cos / w²` and `R_M' = 3 R_M e² sin cos / w²` for `|d| < 1e-6`, else
    /// exactly.
    #[inline]
    pub fn radii_at(&self, lat: f64, d: f64) -> (f64, f64) {
        if d.abs() < RADII_TAYLOR_LIMIT {
            let k = WGS84.e2() * self.sin_lat * self.cos_lat * self.inv_w * self.inv_w * d;
            (self.r_m * (1.0 + 3.0 * k), self.r_n * (1.0 + k))
        } else {
            let (s, c) = offset_sin_cos(self.sin_lat, self.cos_lat, lat, d);
            let p = EarthPoint::new(s, c);
            (p.r_m, p.r_n)
        }
    }

    /// Gravity magnitude \[m/s^2\] of `gravity` here at height `h` \[m\] (`lat` only for
    /// models other than WGS-84 normal gravity, which is evaluated from the sine with the
    /// formula of [`crate::earth::normal_gravity`]).
    #[inline]
    pub fn gravity(&self, gravity: &Gravity, lat: f64, h: f64) -> f64 {
        match gravity {
            Gravity::Wgs84Normal => {
                let s2 = self.sin_lat * self.sin_lat;
                let (a, f) = (WGS84.a, WGS84.f);
                let surface = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) * self.inv_w;
                let linear = 2.0 / a * (1.0 + f + WGS84.m());
                let quadratic = 3.0 / (a * a);
                surface * (1.0 - (linear - 4.0 * f / a * s2) * h + quadratic * h * h)
            }
            other => other.magnitude(lat, h),
        }
    }

    /// Earth rate `ω_ie^n = Ω [cos lat, 0, -sin lat]` (Groves 2013 eq 2.123).
    #[inline]
    pub fn omega_ie_n(&self) -> Vector3<f64> {
        WGS84.omega_ie * Vector3::new(self.cos_lat, 0.0, -self.sin_lat)
    }
}

/// `(sin(lat + d), cos(lat + d))` from `s = sin lat`, `c = cos lat` by the addition theorem,
/// with `sin d`, `cos d` by their series to `d⁵`, `d⁴` for `|d| < 1e-3` (relative error below
/// 1e-21), else directly.
#[inline]
pub(crate) fn offset_sin_cos(s: f64, c: f64, lat: f64, d: f64) -> (f64, f64) {
    if d == 0.0 {
        (s, c)
    } else if d.abs() < SERIES_LIMIT {
        let d2 = d * d;
        let cos_d = 1.0 - 0.5 * d2 + d2 * d2 * TWENTY_FOURTH;
        let sin_d = d * (1.0 - d2 * SIXTH + d2 * d2 * ONE_OVER_120);
        (s * cos_d + c * sin_d, c * cos_d - s * sin_d)
    } else {
        (lat + d).sin_cos()
    }
}

/// `asin(x)` for `|x| < 1e-3` by its series `x + x³/6 + 3x⁵/40` (relative error below 1e-17),
/// `None` beyond.
#[inline]
fn small_asin(x: f64) -> Option<f64> {
    if x.abs() < SERIES_LIMIT {
        let x2 = x * x;
        Some(x * (1.0 + x2 * (SIXTH + x2 * THREE_FORTIETHS)))
    } else {
        None
    }
}

/// `angle` in `(-pi, pi]` (for angles in `(-3 pi, 3 pi]`).
#[inline]
fn wrap_pi(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > PI {
        angle - TAU
    } else if angle <= -PI {
        angle + TAU
    } else {
        angle
    }
}

/// The dynamic state of the mechanization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LocalLevel {
    pub lat: f64,
    pub lon: f64,
    pub h: f64,
    pub v_n: Vector3<f64>,
    pub q_nb: Quaternion<f64>,
    /// `C_e^n`, maintained with [`PositionUpdate::PositionMatrix`].
    pub c_ne: Matrix3<f64>,
    pub sin_lat: f64,
    pub cos_lat: f64,
    /// Changes over the last update and its length (0 before the first), for the
    /// extrapolation of [`EarthTerms::Midpoint`].
    d_lat: f64,
    d_h: f64,
    d_v: Vector3<f64>,
    last_interval: f64,
    /// The third-order loop's correction to the down acceleration `a_c` \[m/s^2\].
    pub accel_correction: f64,
    /// Updates since the last exact recomputation ([`RESYNC_EVERY`]).
    since_resync: u32,
}

/// What an update needs besides the state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub config: NavConfig,
    pub gains: Option<DampingGains>,
    pub time_constant: f64,
}

impl LocalLevel {
    /// The mechanization state at `initial` (checked), with the held height and zero vertical
    /// velocity for [`Vertical::Hold`].
    pub fn new(initial: &NavState, config: &NavConfig) -> Self {
        let mut s = *initial;
        if let Vertical::Hold { h } = config.vertical {
            s.h = h;
            s.v_n.z = 0.0;
        }
        let (sin_lat, cos_lat) = s.lat.sin_cos();
        LocalLevel {
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: s.v_n,
            q_nb: s.q_nb,
            c_ne: position_matrix(s.lat, s.lon),
            sin_lat,
            cos_lat,
            d_lat: 0.0,
            d_h: 0.0,
            d_v: Vector3::zeros(),
            last_interval: 0.0,
            accel_correction: 0.0,
            since_resync: 0,
        }
    }

    /// Apply the update `body`, with `altitude` the latest external altitude.
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] naming `"lat"` when the update would cross
    /// [`super::MAX_LATITUDE`], `"altitude"` when a damped loop with an external reference has
    /// none yet, and `"time_constant"` when the damping time constant is shorter than
    /// [`super::vertical::MIN_TIME_CONSTANT_RATIO`] update intervals. The state is unchanged
    /// then.
    #[inline]
    pub fn update(
        &mut self,
        settings: &Settings,
        body: &BodyUpdate,
        altitude: Option<f64>,
    ) -> Result<()> {
        let config = &settings.config;
        let t = body.interval;
        let resync = self.since_resync + 1 >= RESYNC_EVERY;

        // Earth terms at the start or (extrapolated) at the middle of the interval.
        let ratio = match config.earth_terms {
            EarthTerms::Midpoint if self.last_interval > 0.0 => 0.5 * t / self.last_interval,
            _ => 0.0,
        };
        let d_lat_e = ratio * self.d_lat;
        let lat_e = self.lat + d_lat_e;
        let h_e = self.h + ratio * self.d_h;
        let v_e = self.v_n + ratio * self.d_v;
        let (s_e, c_e) = offset_sin_cos(self.sin_lat, self.cos_lat, self.lat, d_lat_e);
        let point = EarthPoint::new(s_e, c_e);
        let omega_ie = point.omega_ie_n();
        // ω_en^n = [v_E/(R_N + h), -v_N/(R_M + h), -v_E tan lat/(R_N + h)] (Groves eq 5.44).
        // One division for the three reciprocals 1/(R_M + h), 1/(R_N + h), 1/cos lat.
        let (meridian_e, transverse_e) = (point.r_m + h_e, (point.r_n + h_e) * c_e);
        let inv_e = 1.0 / (meridian_e * transverse_e);
        let inv_rm_e = transverse_e * inv_e;
        let lon_rate_e = v_e.y * meridian_e * inv_e; // v_E/((R_N + h) cos lat)
        let omega_en = Vector3::new(lon_rate_e * c_e, -v_e.x * inv_rm_e, -lon_rate_e * s_e);
        let zeta = (omega_ie + omega_en) * t;
        let g = point.gravity(&config.gravity, lat_e, h_e);

        // Velocity: v_k = v_{k-1} + Δv_sf^n + (g - (2ω_ie + ω_en) × v) T, with
        // Δv_sf^n = W - ½ ζ × W + ζ × (((2ζ - a)/12) × W), W = C_b^n Δv_sf, a = C_b^n α.
        let w = rotate_vector(&self.q_nb, &body.dv_sf);
        let a = rotate_vector(&self.q_nb, &body.alpha);
        let dv_sf_n = specific_force_increment(&zeta, &w, &a);
        let coriolis = (2.0 * omega_ie + omega_en).cross(&v_e);
        let mut v_n = self.v_n + dv_sf_n - coriolis * t;
        v_n.z += g * t;
        let hold = matches!(config.vertical, Vertical::Hold { .. });
        if hold {
            v_n.z = 0.0;
        }

        // Position with the mean velocity; radii and cosine at the middle latitude.
        let v_mean = 0.5 * (self.v_n + v_n);
        let mut h = if hold { self.h } else { self.h - v_mean.z * t };
        let h_mid = 0.5 * (self.h + h);
        let half = 0.5 * t * v_mean.x * inv_rm_e;
        let (r_m, r_n) = point.radii_at(lat_e, half - d_lat_e);
        let (s_m, c_m) = offset_sin_cos(self.sin_lat, self.cos_lat, self.lat, half);
        let (meridian, transverse) = (r_m + h_mid, (r_n + h_mid) * c_m);
        let inv = 1.0 / (meridian * transverse);
        let north_rate = v_mean.x * transverse * inv; // lat' = v_N/(R_M + h)
        let lon_rate = v_mean.y * meridian * inv; // lon' = v_E/((R_N + h) cos lat)
        let (lat, lon, sin_lat, cos_lat, c_ne) = match config.position {
            PositionUpdate::LatLon => {
                let d_lat = north_rate * t;
                let lat = self.lat + d_lat;
                let lon = wrap_pi(self.lon + lon_rate * t);
                check_polar("lat", lat)?;
                let (s, c) = if resync {
                    lat.sin_cos()
                } else {
                    offset_sin_cos(self.sin_lat, self.cos_lat, self.lat, d_lat)
                };
                (lat, lon, s, c, self.c_ne)
            }
            PositionUpdate::PositionMatrix => {
                // C_n^e(k) = C_n^e(k-1) R(ξ), ξ = ω_en^n T (seed eq 15).
                let xi = Vector3::new(lon_rate * c_m, -north_rate, -lon_rate * s_m) * t;
                let mut c_ne = dcm_from_rotvec(&xi).transpose() * self.c_ne;
                if resync {
                    c_ne = orthonormalize(&c_ne);
                }
                let s = -c_ne[(2, 2)];
                let c = (c_ne[(2, 0)] * c_ne[(2, 0)] + c_ne[(2, 1)] * c_ne[(2, 1)]).sqrt();
                // Seed eq 5 incrementally: sin(Δlat) from the third rows, sin(Δlon) from the
                // east rows [-sin lon, cos lon, 0] of the old and new matrices.
                let old = &self.c_ne;
                let sin_d_lat = s * self.cos_lat - c * self.sin_lat;
                let sin_d_lon = old[(1, 0)] * c_ne[(1, 1)] - c_ne[(1, 0)] * old[(1, 1)];
                let (lat, lon) = match (resync, small_asin(sin_d_lat), small_asin(sin_d_lon)) {
                    (false, Some(d_lat), Some(d_lon)) => {
                        (self.lat + d_lat, wrap_pi(self.lon + d_lon))
                    }
                    _ => lat_lon(&c_ne),
                };
                check_polar("lat", lat)?;
                (lat, lon, s, c, c_ne)
            }
        };

        // Vertical channel damping (module `vertical`).
        let mut accel_correction = self.accel_correction;
        damp_vertical(
            settings,
            altitude,
            t,
            &mut h,
            &mut v_n.z,
            &mut accel_correction,
        )?;

        // Attitude: q_nb(k) = q(-ζ) ∘ q_nb(k-1) ∘ q(φ).
        let q_nb = attitude_update(&self.q_nb, &zeta, &body.phi);

        // Commit (nothing can fail from here on).
        self.d_lat = lat - self.lat;
        self.d_h = h - self.h;
        self.d_v = v_n - self.v_n;
        self.last_interval = t;
        self.lat = lat;
        self.lon = lon;
        self.h = h;
        self.v_n = v_n;
        self.q_nb = q_nb;
        self.c_ne = c_ne;
        self.sin_lat = sin_lat;
        self.cos_lat = cos_lat;
        self.accel_correction = accel_correction;
        self.since_resync = if resync { 0 } else { self.since_resync + 1 };
        Ok(())
    }

    /// The navigation state at time `t`.
    #[inline]
    pub fn state(&self, t: f64) -> NavState {
        NavState {
            t,
            lat: self.lat,
            lon: self.lon,
            h: self.h,
            v_n: self.v_n,
            q_nb: self.q_nb,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::{normal_gravity, omega_en_n, omega_ie_n};

    #[test]
    fn earth_point_matches_the_earth_module() {
        for &(lat, h) in &[(0.0_f64, 0.0), (0.96, 120.0), (-1.3, 9000.0), (1.55, -50.0)] {
            let (s, c) = lat.sin_cos();
            let p = EarthPoint::new(s, c);
            let (r_m, r_n) = WGS84.radii(lat);
            assert!((p.r_m / r_m - 1.0).abs() < 1e-15 && (p.r_n / r_n - 1.0).abs() < 1e-15);
            let g = p.gravity(&Gravity::Wgs84Normal, lat, h);
            assert!((g / normal_gravity(lat, h) - 1.0).abs() < 1e-15);
            assert!((p.omega_ie_n() - omega_ie_n(&WGS84, lat)).amax() < 1e-20);
            let v = Vector3::new(12.0, -30.0, 2.0);
            let east = v.y / (p.r_n + h);
            let omega_en = Vector3::new(east, -v.x / (p.r_m + h), -east * s / c);
            assert!((omega_en - omega_en_n(&WGS84, lat, h, &v)).amax() < 1e-18);
            let sph = Gravity::spherical(6.4e6, 9.8);
            assert_eq!(p.gravity(&sph, lat, h), sph.magnitude(lat, h));
            for d in [3e-7, -8e-7, 2e-3] {
                let (m, n) = p.radii_at(lat, d);
                let (m2, n2) = WGS84.radii(lat + d);
                let (em, en) = ((m / m2 - 1.0).abs(), (n / n2 - 1.0).abs());
                assert!(em < 1e-14 && en < 1e-14, "{d}: {em:e} {en:e} at {lat}");
            }
        }
    }

    #[test]
    fn offset_sine_and_cosine() {
        let lat = 0.9_f64;
        let (s, c) = lat.sin_cos();
        for d in [0.0, 1e-9, -3e-6, 9e-4, 0.2] {
            let (so, co) = offset_sin_cos(s, c, lat, d);
            let (se, ce) = (lat + d).sin_cos();
            assert!((so - se).abs() < 3e-16 && (co - ce).abs() < 3e-16, "{d}");
        }
        for x in [0.0, 1e-9, -7e-4] {
            let a = small_asin(x).unwrap();
            assert!((a - x.asin()).abs() <= 1e-18 + 1e-16 * x.abs(), "{x}");
        }
        assert!(small_asin(0.01).is_none());
        assert_eq!(wrap_pi(4.0), 4.0 - std::f64::consts::TAU);
        assert_eq!(wrap_pi(-4.0), -4.0 + std::f64::consts::TAU);
    }
}
