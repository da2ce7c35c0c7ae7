//! The in-motion start (`integration::start::InMotionStart`) on the simulated land drive
//! (`common::drives::land_drive`: 20 s at rest, then 12 m/s straight) with a consumer IMU
//! drawn per run (`analysis::montecarlo::draw`) and 1 Hz GNSS fixes of the antenna with
//! velocity (`sim::gnss`: 1 m, 0.1 m/s, a 1.5 m lever arm), against the exact truth: the
//! attitude error at the start within its covariance over the runs, then the filter started
//! there converging; and the error when the vehicle never moves.
//!
//! Measured (`cargo test -p schuler --release --test integration_start -- --nocapture`): the
//! start comes at 25 s (7.5 m/s, accelerating); over 40 runs the attitude NEES mean 3.05 (95 %
//! bound of the mean 3.81), heading error RMS 1.18 deg against a mean sigma of 0.99 deg, 40 of
//! 40 within 3 sigma; the 21-state filter from there ends the drive with its heading error
//! within 1.6 sigma in all 20 runs.

mod common;

use common::drives::land_drive;
use nalgebra::{Matrix3, Vector3};
use schuler::analysis::covariance::ErrorSpec;
use schuler::analysis::montecarlo::{draw, navigation_error};
use schuler::earth::{omega_en_n, omega_ie_n, WGS84};
use schuler::integration::start::{AntennaFix, InMotionStart, Started};
use schuler::integration::{Block, Integrator, IntegratorConfig, Measurement, StateLayout};
use schuler::navigation::{Compensation, NavConfig, Sample};
use schuler::rotation::dcm_from_quat;
use schuler::sim::gnss::{Gnss, GnssSim};
use schuler::sim::sensors::{grade, ImuSimulator};
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};
use schuler::sim::{ExactSample, TruthState};

const LEVER_ARM: Vector3<f64> = Vector3::new(1.2, 0.3, -0.8);

fn omega_nb_b(exact: &ExactSample, truth: &TruthState) -> Vector3<f64> {
    let c_nb = dcm_from_quat(&truth.q_nb);
    let w = omega_ie_n(&WGS84, truth.lat) + omega_en_n(&WGS84, truth.lat, truth.h, &truth.v_n);
    exact.omega_ib_b - c_nb.transpose() * w
}

fn spec() -> ErrorSpec {
    let mut imu = grade("consumer").unwrap();
    imu.gyro.misalignment = Matrix3::zeros();
    imu.accel.misalignment = Matrix3::zeros();
    imu.g_sensitivity = Matrix3::zeros();
    ErrorSpec {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        attitude: Vector3::zeros(),
        imu,
    }
}

/// One run: the start, then (with `filter`) the filter from it to the end; returns the start,
/// the truth there, and the filter's last heading error over its sigma.
fn run(
    samples: &[(ExactSample, TruthState)],
    run: u64,
    filter: bool,
) -> Result<(Started, TruthState, Option<f64>), schuler::Error> {
    let spec = spec();
    let drawn = draw(&spec, 3, run);
    let mut imu = ImuSimulator::for_run(drawn.imu, run)?;
    let mut gnss = Gnss::white(1.0, 1.0, 2.0, 0.1, 100 + run);
    gnss.lever_arm_b = LEVER_ARM;
    let mut receiver = GnssSim::new(gnss)?;
    let a = &spec.imu.accel;
    let accel_bias = a.bias.amax().hypot(a.bias_instability.amax());
    let mut start = InMotionStart::new(5.0, 0.02, 0.005, accel_bias, &LEVER_ARM)?;
    let mut found: Option<(Started, TruthState, usize)> = None;
    for (k, (exact, truth)) in samples.iter().enumerate() {
        if let Some(f) = receiver.measure(truth, &omega_nb_b(exact, truth)) {
            start.fix(&AntennaFix {
                t: f.t,
                position: Vector3::new(f.lat, f.lon, f.h),
                sigma_position: f.sigma_position_n,
                v_n: f.v_n,
                sigma_velocity: f.sigma_velocity_n,
            })?;
        }
        let Some(m) = imu.try_apply(exact)? else {
            continue;
        };
        if let Some(s) = start.push(&Sample::increments(m.t, m.delta_theta_b, m.delta_v_b))? {
            found = Some((s, *truth, k));
            break;
        }
    }
    let Some((s, truth, at)) = found else {
        return Err(start.finish());
    };
    if !filter {
        return Ok((s, truth, None));
    }
    let mut config = IntegratorConfig::new(ErrorSpec {
        position: s.sigma_position,
        velocity: s.sigma_velocity,
        attitude: s.p_attitude.diagonal().map(|v| v.sqrt()),
        imu: spec.imu,
    });
    config.sensors.gnss_lever_arm = LEVER_ARM;
    config.layout = StateLayout::new(&[Block::GyroScale, Block::AccelScale])?;
    let mut integ: Integrator<21> =
        Integrator::new(s.state, NavConfig::default(), Compensation::none(), &config)?;
    let mut last = None;
    for (exact, truth) in &samples[at + 1..] {
        let fix = receiver.measure(truth, &omega_nb_b(exact, truth));
        let Some(m) = imu.try_apply(exact)? else {
            continue;
        };
        let state = integ.push(&Sample::increments(m.t, m.delta_theta_b, m.delta_v_b))?;
        if let (Some(_), Some(f)) = (state, fix) {
            integ.update(&Measurement::GnssPosition {
                t: f.t,
                lat: f.lat,
                lon: f.lon,
                h: f.h,
                sigma_ned: f.sigma_position_n,
            })?;
            integ.update(&Measurement::GnssVelocity {
                t: f.t,
                v_n: f.v_n,
                sigma: f.sigma_velocity_n,
            })?;
            let e = navigation_error(&integ.corrected().nav, truth);
            last = Some(e[8] / integ.nav_sigmas()[2].z);
        }
    }
    Ok((s, truth, last))
}

/// 40 runs: the start comes on the first straight leg (12 m/s), its attitude error NEES
/// (3 dof) has a mean over the runs not above the 95 % bound of the mean of 40 (not
/// optimistic; the sideslip sigma of 0.005 rad against an exactly sideslip-free vehicle makes
/// it pessimistic in heading), and at least 95 % of the heading errors within 3 sigma.
#[test]
fn the_start_attitude_is_within_its_covariance() {
    let samples: Vec<_> = land_drive().imu(100.0).unwrap().collect();
    let (mut nees, mut within, mut heading) = (Vec::new(), 0, Vec::new());
    for r in 0..40 {
        let (s, truth, _) = run(&samples, r, false).unwrap();
        let e = navigation_error(&s.state, &truth);
        let phi = Vector3::new(e[6], e[7], e[8]);
        nees.push(phi.dot(&(s.p_attitude.try_inverse().unwrap() * phi)));
        let sigma_d = s.p_attitude[(2, 2)].sqrt();
        within += usize::from(phi.z.abs() <= 3.0 * sigma_d);
        heading.push((phi.z.to_degrees(), sigma_d.to_degrees(), s.state.t));
    }
    let mean = nees.iter().sum::<f64>() / nees.len() as f64;
    let hi = schuler::integration::chi_square_quantile(0.975, 3 * 40).unwrap() / 40.0;
    let rms = (heading.iter().map(|h| h.0 * h.0).sum::<f64>() / 40.0).sqrt();
    let sigma = heading.iter().map(|h| h.1).sum::<f64>() / 40.0;
    println!(
        "in-motion start at {:.1} s (first run): attitude NEES mean {mean:.2} (bound {hi:.2}); \
         heading error RMS {rms:.3} deg, mean sigma {sigma:.3} deg, {within}/40 within 3 sigma",
        heading[0].2
    );
    assert!(
        heading.iter().all(|h| h.2 > 20.0 && h.2 < 40.0),
        "{heading:?}"
    );
    assert!(mean <= hi, "mean NEES {mean}");
    assert!(within >= 38, "{within}/40");
}

/// The filter (21 states: the consumer IMU's scale factors matter in the turns) started in
/// motion: after the rest of the drive its heading error is within
/// 3 sigma in at least 18 of 20 runs.
#[test]
fn the_filter_started_in_motion_keeps_its_heading_within_its_sigma() {
    let samples: Vec<_> = land_drive().imu(100.0).unwrap().collect();
    let ratios: Vec<f64> = (0..20)
        .map(|r| run(&samples, r, true).unwrap().2.unwrap())
        .collect();
    let within = ratios.iter().filter(|x| x.abs() <= 3.0).count();
    println!("heading error / sigma at the end: {ratios:.2?}");
    assert!(within >= 18, "{within}/20");
}

/// A vehicle that never moves: no start, and the error says what to give instead.
#[test]
fn a_vehicle_that_never_moves_gets_a_clear_error() {
    let initial = InitialState {
        lat: 0.9,
        lon: 0.1,
        h: 50.0,
        v_n: Vector3::zeros(),
        heading: 0.5,
        pitch: 0.0,
        roll: 0.0,
    };
    let still = Trajectory::new(initial, &[Segment::Hold { duration: 60.0 }], &[]).unwrap();
    let samples: Vec<_> = still.imu(100.0).unwrap().collect();
    let e = run(&samples, 0, false).unwrap_err().to_string();
    assert!(e.contains("never moved") && e.contains("--init"), "{e}");
    assert!(
        e.contains("60 GNSS velocity fixes") || e.contains("61 GNSS"),
        "{e}"
    );
}
