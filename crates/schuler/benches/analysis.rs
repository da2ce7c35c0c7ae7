//! Throughput of the error analysis: Monte Carlo run-samples per second on one thread and on
//! every core (the same runs, bit-identical; the ratio is the scaling with the cores), and the
//! cost of one covariance step of the 48-state model. The trajectory is ten minutes of level
//! flight with a turn at 10 Hz, the tactical grade without quantisation (every noise term on).
//! Then the longer version of `tests/montecarlo.rs`: 2000 runs of the tactical hour against the
//! linear covariance (the test makes 500), the worst ratio printed.
//! Run with `make bench` (or `cargo bench -p schuler --bench analysis`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use nalgebra::Vector3;
use schuler::analysis::covariance::{propagate, ErrorSpec};
use schuler::analysis::error_model::ErrorModel;
use schuler::analysis::montecarlo::{monte_carlo, MonteCarlo};
use schuler::navigation::{NavConfig, Vertical};
use schuler::sim::sensors::grade;
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};

fn main() {
    let initial = InitialState {
        lat: 45f64.to_radians(),
        lon: 7f64.to_radians(),
        h: 1000.0,
        v_n: Vector3::zeros(),
        heading: 0.0,
        pitch: 0.0,
        roll: 0.0,
    };
    let segments = [
        Segment::Accelerate {
            duration: 52.0,
            acceleration: 2.0,
        },
        Segment::Turn {
            duration: 32.0,
            rate: 3f64.to_radians(),
        },
        Segment::Hold { duration: 516.0 },
    ];
    let trajectory = Trajectory::new(initial, &segments, &[]).expect("profile");
    let start = trajectory.initial_truth();
    let samples: Vec<_> = trajectory.imu(10.0).expect("rate").collect();
    let mut imu = grade("tactical").expect("grade");
    imu.gyro.quantum = None;
    imu.accel.quantum = None;
    let spec = ErrorSpec {
        position: Vector3::repeat(5.0),
        velocity: Vector3::repeat(0.05),
        attitude: Vector3::repeat(1e-4),
        imu,
    };
    let config = NavConfig {
        vertical: Vertical::Hold { h: start.h },
        ..NavConfig::default()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let runs = 40 * cores;
    let mut rates = Vec::new();
    for threads in [1, cores] {
        let mc = MonteCarlo {
            runs,
            first_run: 0,
            seed: 1,
            threads,
            samples_per_epoch: 100,
        };
        let clock = Instant::now();
        let result = monte_carlo(&samples, &start, config, &spec, &mc, &|_, _| {}).expect("mc");
        let seconds = clock.elapsed().as_secs_f64();
        let rate = (runs * samples.len()) as f64 / seconds;
        rates.push(rate);
        println!(
            "montecarlo threads={threads} runs={runs} samples={} seconds={seconds:.3} \
             run_samples_per_s={rate:.3e} epochs={}",
            samples.len(),
            result.t.len()
        );
    }
    println!(
        "montecarlo scaling {:.2}x on {cores} cores (ideal {cores}x)",
        rates[1] / rates[0]
    );
    let model = ErrorModel {
        height_held: true,
        ..ErrorModel::default()
    };
    let clock = Instant::now();
    let epochs = propagate(model, spec, &start, samples.iter().copied(), 10).expect("covariance");
    let seconds = clock.elapsed().as_secs_f64();
    println!(
        "covariance steps={} seconds={seconds:.3} us_per_step={:.1}",
        epochs.len(),
        1e6 * seconds / epochs.len() as f64
    );
    let worst = common::tactical_hour_agreement(2000, 7, 10.0);
    println!(
        "montecarlo long check: 2000 runs of the tactical hour, worst |sigma_MC/sigma_linear - 1| \
         = {worst:.3} ({})",
        if worst < 0.10 {
            "within 10 %"
        } else {
            "NOT within 10 %"
        }
    );
}
