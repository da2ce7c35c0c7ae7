//! The linear covariance against the Monte Carlo of the nonlinear simulator and navigator
//! (issue 8's check): a one-hour flight with the tactical-grade specification, 500 runs;
//! every one-sigma of position, velocity and attitude agrees within 10 % at the Schuler
//! quarter-periods within the hour (21 and 42 min) and at the end. Also: the same seed gives bit-identical runs on one thread
//! and on all of them.
//!
//! The tactical grade is `schuler::sim::sensors::grade("tactical")` read as one-sigma values
//! (10 deg/h, 1 mg, 300/500 ppm, 0.2 mrad, 1 deg/h/g, ARW 0.01 deg/sqrt(h), VRW 100 ug/sqrt(Hz),
//! Gauss-Markov and random-walk terms), without quantisation (the covariance leaves it out);
//! the height is held, as the free vertical channel would diverge long before the hour is up.
//!
//! Run with `cargo test -p schuler --release --test montecarlo -- --nocapture` to see every
//! ratio.

use std::f64::consts::PI;

use nalgebra::Vector3;
use schuler::analysis::covariance::{propagate, ErrorSpec};
use schuler::analysis::error_model::ErrorModel;
use schuler::analysis::montecarlo::{monte_carlo, MonteCarlo};
use schuler::earth::{normal_gravity, WGS84};
use schuler::navigation::{NavConfig, Vertical};
use schuler::sim::sensors::grade;
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};

const RATE_HZ: f64 = 10.0;

fn one_hour_flight() -> Trajectory {
    let initial = InitialState {
        lat: 45f64.to_radians(),
        lon: 7f64.to_radians(),
        h: 1000.0,
        v_n: Vector3::zeros(),
        heading: 60f64.to_radians(),
        pitch: 0.0,
        roll: 0.0,
    };
    let turn = |degrees: f64| Segment::Turn {
        duration: degrees.abs() / 3.0 + 2.0,
        rate: 3f64.to_radians() * degrees.signum(),
    };
    let segments = [
        Segment::Hold { duration: 60.0 },
        Segment::Accelerate {
            duration: 52.0,
            acceleration: 2.0,
        },
        Segment::Hold { duration: 900.0 },
        turn(90.0),
        Segment::Hold { duration: 900.0 },
        turn(-135.0),
        Segment::Hold { duration: 700.0 },
        turn(45.0),
    ];
    let used: f64 = 60.0 + 52.0 + 900.0 + 32.0 + 900.0 + 47.0 + 700.0 + 17.0;
    let mut all = segments.to_vec();
    all.push(Segment::Hold {
        duration: 3600.0 - used,
    });
    Trajectory::new(initial, &all, &[]).expect("profile")
}

fn tactical() -> ErrorSpec {
    let mut imu = grade("tactical").expect("grade");
    imu.gyro.quantum = None;
    imu.accel.quantum = None;
    ErrorSpec {
        position: Vector3::new(5.0, 5.0, 0.0),
        velocity: Vector3::new(0.05, 0.05, 0.0),
        attitude: Vector3::new(2e-4, 2e-4, 1e-3),
        imu,
    }
}

#[test]
fn covariance_and_monte_carlo_agree_on_a_tactical_hour() {
    let trajectory = one_hour_flight();
    assert!((trajectory.duration() - 3600.0).abs() < 1e-6);
    let start = trajectory.initial_truth();
    let samples: Vec<_> = trajectory.imu(RATE_HZ).expect("rate").collect();
    let spec = tactical();
    let config = NavConfig {
        vertical: Vertical::Hold { h: start.h },
        ..NavConfig::default()
    };
    let per_epoch = (30.0 * RATE_HZ) as usize;
    let mc = MonteCarlo {
        runs: 500,
        first_run: 0,
        seed: 2026,
        threads: 0,
        samples_per_epoch: per_epoch,
    };
    let clock = std::time::Instant::now();
    let result = monte_carlo(&samples, &start, config, &spec, &mc, &|_, _| {}).expect("mc");
    let seconds = clock.elapsed().as_secs_f64();
    println!(
        "Monte Carlo: {} runs x {} samples in {seconds:.1} s = {:.2e} run-samples/s",
        mc.runs,
        samples.len(),
        (mc.runs * samples.len()) as f64 / seconds
    );
    let model = ErrorModel {
        height_held: true,
        ..ErrorModel::default()
    };
    let epochs = propagate(model, spec, &start, samples.iter().copied(), per_epoch / 30)
        .expect("covariance");

    let (r_m, _) = WGS84.radii(start.lat);
    let omega_s = (normal_gravity(start.lat, start.h) / r_m).sqrt();
    let quarter = PI / 2.0 / omega_s;
    let mut checks: Vec<f64> = (1..4)
        .map(|k| k as f64 * quarter)
        .filter(|t| *t < 3590.0)
        .collect();
    checks.push(3600.0);
    let names = ["N", "E", "D", "vN", "vE", "vD", "phiN", "phiE", "phiD"];
    let mut worst = 0.0f64;
    for t in checks {
        let k = result
            .t
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
            .map(|(k, _)| k)
            .expect("epoch");
        let t_k = result.t[k];
        let e = epochs
            .iter()
            .find(|e| (e.t - t_k).abs() < 1e-6)
            .expect("covariance epoch");
        let (_, sample) = result.statistics(k);
        let linear = e.total();
        let mut line = format!("t = {t_k:6.0} s:");
        for i in [0, 1, 3, 4, 6, 7, 8] {
            let ratio = (sample[(i, i)] / linear[(i, i)]).sqrt();
            line += &format!(" {} {ratio:.3}", names[i]);
            worst = worst.max((ratio - 1.0).abs());
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "{} at {t_k} s: ratio {ratio}",
                names[i]
            );
        }
        println!(
            "{line}  (linear sigma N {:.0} m, E {:.0} m, heading {:.3} deg)",
            linear[(0, 0)].sqrt(),
            linear[(1, 1)].sqrt(),
            linear[(8, 8)].sqrt().to_degrees()
        );
    }
    println!("worst |sigma_MC/sigma_linear - 1| = {worst:.3}");
}

#[test]
fn monte_carlo_is_the_same_on_one_thread_and_on_all() {
    let trajectory = one_hour_flight();
    let start = trajectory.initial_truth();
    let samples: Vec<_> = trajectory
        .imu(RATE_HZ)
        .expect("rate")
        .take((300.0 * RATE_HZ) as usize)
        .collect();
    let config = NavConfig::default();
    let base = MonteCarlo {
        runs: 12,
        first_run: 0,
        seed: 99,
        threads: 1,
        samples_per_epoch: 100,
    };
    let spec = tactical();
    let one = monte_carlo(&samples, &start, config, &spec, &base, &|_, _| {}).expect("mc");
    let all = MonteCarlo { threads: 0, ..base };
    let many = monte_carlo(&samples, &start, config, &spec, &all, &|_, _| {}).expect("mc");
    let odd = MonteCarlo { threads: 5, ..base };
    let five = monte_carlo(&samples, &start, config, &spec, &odd, &|_, _| {}).expect("mc");
    assert_eq!(one, many);
    assert_eq!(one, five);
    // Runs 4..12 made apart (as a cluster node would) are the same runs.
    let tail = MonteCarlo {
        runs: 8,
        first_run: 4,
        ..base
    };
    let part = monte_carlo(&samples, &start, config, &spec, &tail, &|_, _| {}).expect("mc");
    assert_eq!(part.runs[..], one.runs[4..]);
    // Different seeds differ; bad requests are errors naming the argument.
    let other = MonteCarlo { seed: 100, ..base };
    assert_ne!(
        one,
        monte_carlo(&samples, &start, config, &spec, &other, &|_, _| {}).expect("mc")
    );
    let none = MonteCarlo { runs: 0, ..base };
    let e = monte_carlo(&samples, &start, config, &spec, &none, &|_, _| {}).unwrap_err();
    assert_eq!(e.arg(), "runs");
    let between = MonteCarlo {
        samples_per_epoch: 3,
        ..base
    };
    let e = monte_carlo(&samples, &start, config, &spec, &between, &|_, _| {}).unwrap_err();
    assert_eq!(e.arg(), "samples_per_epoch");
}
