//! From truth, closed loop: Groves' Profile_1 (`shared/data/groves-profiles/`) through
//! [`TruthFit`] at 100 Hz, then navigated by a compact reference NED strapdown integrator
//! written here for the test (the crate's navigator comes later), compared with the profile
//! at every sample.
//!
//! The reference integrator, per 100 Hz interval `(t_{k-1}, t_k]` (Savage 2000, *Strapdown
//! Analytics* ch. 7; Titterton & Weston 2004 ch. 11; Groves 2013 §5.4):
//!
//! * body rotation vector `phi = dtheta_k + dtheta_{k-1} x dtheta_k / 12` (one-sample plus
//!   previous coning correction);
//! * velocity `v_k = v_{k-1} + (I - ½ [zeta x]) C_b^n(t_{k-1}) dv_rs + (g - (2 omega_ie +
//!   omega_en) x v) dt`, with the rotation and sculling terms `dv_rs = dv_k + ½ dtheta_k x dv_k +
//!   (dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k)/12`, `zeta = omega_in_n dt` and the gravity and
//!   Coriolis terms averaged over the interval (predictor-corrector);
//! * position by the trapezoidal rule on `lat' = v_N/(R_M + h)`, `lon' = v_E/((R_N + h) cos
//!   lat)`, `h' = -v_D`;
//! * attitude `q_nb,k = q(-zeta) ∘ q_nb,k-1 ∘ q(phi)`.
//!
//! Run with `--nocapture` to see the measured errors.

mod common;

use nalgebra::{Quaternion, Vector3};
use schuler::earth::{omega_en_n, omega_ie_n, Gravity, WGS84};
use schuler::rotation::{
    quat_conjugate, quat_from_rotvec, quat_multiply, rotate_vector, rotvec_from_quat,
};
use schuler::sim::from_truth::TruthFit;
use schuler::sim::ExactSample;

use common::{departure, Profile};

/// The reference integrator's state.
#[derive(Clone, Copy)]
struct Nav {
    lat: f64,
    lon: f64,
    h: f64,
    v_n: Vector3<f64>,
    q_nb: Quaternion<f64>,
    dtheta_prev: Vector3<f64>,
    dv_prev: Vector3<f64>,
}

/// `omega_in_n` and the non-specific-force acceleration `g - (2 omega_ie + omega_en) x v`.
fn earth_terms(lat: f64, h: f64, v_n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let omega_ie = omega_ie_n(&WGS84, lat);
    let omega_en = omega_en_n(&WGS84, lat, h, v_n);
    let accel = Gravity::default().gravity_n(lat, h) - (2.0 * omega_ie + omega_en).cross(v_n);
    (omega_ie + omega_en, accel)
}

/// Trapezoidal position update from `(lat0, lon0, h0, v0)` with end velocity `v1`.
fn position(nav: &Nav, v1: &Vector3<f64>, lat1_guess: f64, dt: f64) -> (f64, f64, f64) {
    let h1 = nav.h - 0.5 * dt * (nav.v_n.z + v1.z);
    let (r_m0, r_n0) = WGS84.radii(nav.lat);
    let (r_m1, r_n1) = WGS84.radii(lat1_guess);
    let lat1 = nav.lat + 0.5 * dt * (nav.v_n.x / (r_m0 + nav.h) + v1.x / (r_m1 + h1));
    let lon1 = nav.lon
        + 0.5
            * dt
            * (nav.v_n.y / ((r_n0 + nav.h) * nav.lat.cos()) + v1.y / ((r_n1 + h1) * lat1.cos()));
    (lat1, lon1, h1)
}

fn step(nav: &Nav, s: &ExactSample) -> Nav {
    let (dtheta, dv, dt) = (s.delta_theta_b, s.delta_v_b, s.dt);
    let phi = dtheta + nav.dtheta_prev.cross(&dtheta) / 12.0;
    let dv_rs = dv
        + 0.5 * dtheta.cross(&dv)
        + (nav.dtheta_prev.cross(&dv) + nav.dv_prev.cross(&dtheta)) / 12.0;
    let dv_n0 = rotate_vector(&nav.q_nb, &dv_rs);
    let (omega_in0, accel0) = earth_terms(nav.lat, nav.h, &nav.v_n);
    // Predictor with start-of-interval Earth terms, corrector with their average.
    let mut omega_in = omega_in0;
    let mut accel = accel0;
    let mut v1 = nav.v_n;
    let mut pos = (nav.lat, nav.lon, nav.h);
    for _ in 0..2 {
        let zeta = omega_in * dt;
        v1 = nav.v_n + dv_n0 - 0.5 * zeta.cross(&dv_n0) + accel * dt;
        pos = position(nav, &v1, pos.0, dt);
        let (omega_in1, accel1) = earth_terms(pos.0, pos.2, &v1);
        omega_in = 0.5 * (omega_in0 + omega_in1);
        accel = 0.5 * (accel0 + accel1);
    }
    let zeta = omega_in * dt;
    let q_nb = quat_multiply(
        &quat_multiply(&quat_from_rotvec(&-zeta), &nav.q_nb),
        &quat_from_rotvec(&phi),
    );
    Nav {
        lat: pos.0,
        lon: pos.1,
        h: pos.2,
        v_n: v1,
        q_nb: q_nb / q_nb.norm(),
        dtheta_prev: dtheta,
        dv_prev: dv,
    }
}

/// Largest (position [m], velocity [m/s], attitude [deg]) error against the samples.
fn navigate(p: &Profile, fit: &TruthFit, rate_hz: f64) -> (f64, f64, f64) {
    let mut nav = Nav {
        lat: p.lat[0],
        lon: p.lon[0],
        h: p.h[0],
        v_n: p.v_n[0],
        q_nb: p.q_nb[0],
        dtheta_prev: Vector3::zeros(),
        dv_prev: Vector3::zeros(),
    };
    let per_sample = ((p.t[1] - p.t[0]) * rate_hz).round() as usize;
    let (mut dr, mut dv, mut da) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (k, (sample, _)) in fit.increments(rate_hz).expect("rate").enumerate() {
        nav = step(&nav, &sample);
        if (k + 1) % per_sample != 0 {
            continue;
        }
        let i = (k + 1) / per_sample;
        let (r_m, r_n) = WGS84.radii(p.lat[i]);
        let north = (nav.lat - p.lat[i]) * (r_m + p.h[i]);
        let east = (nav.lon - p.lon[i]) * (r_n + p.h[i]) * p.lat[i].cos();
        let down = p.h[i] - nav.h;
        dr = dr.max(Vector3::new(north, east, down).norm());
        dv = dv.max((nav.v_n - p.v_n[i]).norm());
        let dq = quat_multiply(&quat_conjugate(&p.q_nb[i]), &nav.q_nb);
        da = da.max(rotvec_from_quat(&dq).norm().to_degrees());
    }
    (dr, dv, da)
}

#[test]
fn groves_profile_1_round_trip_at_100_hz() {
    let Some(p) = Profile::load("Profile_1.csv") else {
        return;
    };
    let fit = TruthFit::new(&p.t, &p.lat, &p.lon, &p.h, &p.v_n, &p.q_nb).expect("fit");
    // The interpolant passes through the samples.
    for i in (0..p.t.len()).step_by(97) {
        let s = fit.state(p.t[i]).expect("in range");
        assert!((s.lat - p.lat[i]).abs() < 1e-15 && (s.h - p.h[i]).abs() < 1e-9);
        assert!((s.v_n - p.v_n[i]).amax() < 1e-9);
    }
    let (dr, dv, da) = navigate(&p, &fit, 100.0);
    println!(
        "Profile_1 from truth at 100 Hz, reference integrator: position {dr:.3e} m, velocity \
         {dv:.3e} m/s, attitude {da:.3e} deg (max over 60 s)"
    );
    assert!(dr < 1e-3, "position {dr} m");
    assert!(dv < 5e-5, "velocity {dv} m/s");
    assert!(da < 5e-6, "attitude {da} deg");
}

#[test]
fn groves_profile_1_limit_is_the_integrator() {
    // The same interpolant sampled faster: the reference integrator's errors shrink towards
    // zero, so the interpolant's increments reproduce the profile and what remains at 100 Hz
    // is the integrator's (measured: 1.8e-6 m, 7.6e-8 m/s, 7.2e-10 deg at 1000 Hz).
    let Some(p) = Profile::load("Profile_1.csv") else {
        return;
    };
    let fit = TruthFit::new(&p.t, &p.lat, &p.lon, &p.h, &p.v_n, &p.q_nb).expect("fit");
    let coarse = navigate(&p, &fit, 100.0);
    let fine = navigate(&p, &fit, 1000.0);
    println!(
        "Profile_1 at 1000 Hz: position {:.3e} m, velocity {:.3e} m/s, attitude {:.3e} deg",
        fine.0, fine.1, fine.2
    );
    assert!(fine.0 < 1e-5 && fine.1 < 5e-7 && fine.2 < 1e-8, "{fine:?}");
    assert!(fine.0 < coarse.0 / 30.0 && fine.1 < coarse.1 / 30.0 && fine.2 < coarse.2 / 300.0);
}

#[test]
fn groves_profile_2_quantised_positions_prefer_the_velocity_fit() {
    // Profile_2 prints latitude to 1e-8 deg (1.1 mm): through the printed positions the
    // interpolant wiggles between samples and the 100 Hz integrator suffers; integrated from
    // the velocities it stays within the print precision of the positions and navigates better
    // (measured: 7.6e-2 m, 1.1e-3 m/s against 2.5e-2 m, 2.3e-4 m/s; departure 1.1e-3 m).
    let Some(p) = Profile::load("Profile_2.csv") else {
        return;
    };
    let through = TruthFit::new(&p.t, &p.lat, &p.lon, &p.h, &p.v_n, &p.q_nb).expect("fit");
    let integrated =
        TruthFit::from_velocities(&p.t, &p.lat, &p.lon, &p.h, &p.v_n, &p.q_nb).expect("fit");
    let (a, b) = (
        navigate(&p, &through, 100.0),
        navigate(&p, &integrated, 100.0),
    );
    let gap = departure(&p, &integrated);
    println!(
        "Profile_2 at 100 Hz through the positions: {:.3e} m, {:.3e} m/s, {:.3e} deg; from the \
         velocities: {:.3e} m, {:.3e} m/s, {:.3e} deg (departure from the printed positions \
         {gap:.3e} m)",
        a.0, a.1, a.2, b.0, b.1, b.2
    );
    assert!(departure(&p, &through) < 1e-8 && gap < 2e-3);
    assert!(b.0 < 5e-2 && b.1 < 5e-4 && b.2 < 1e-6, "{b:?}");
    assert!(b.0 < a.0 && b.1 < a.1);
}
