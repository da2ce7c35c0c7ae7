//! Throughput of the `integrate` file job beside `navigate` on the same IMU file: one hour of
//! 200 Hz increments (720,000 samples) with a GNSS CSV of 1 Hz fixes (3,600), IMU samples per
//! second of the whole job (reading, filter, writing) for `navigate_file` (defaults, the
//! `schuler navigate` command's columns), `integrate_file` forward (15 and 21 states) and
//! forward plus the smoother (21 states, its files beside the output). The target of issue 16:
//! the whole `integrate` at least half as fast as `navigate`.
//!
//! The input is closed-form (as `crates/schuler/benches/integration.rs`): at rest at 30 deg N,
//! 114 deg E, 20 m, level, spinning about the vertical at 30 deg/s; the fixes at the true
//! position with 1 m of seeded noise and 1 m sigmas. The jobs run interleaved, best of
//! `ROUNDS`. `cargo bench -p schuler-pipeline --bench integrate [-- SECONDS]` (the recording's
//! length, 3600 by default).
//!
//! Measured on the shared 2-core machine (2026-12-22, two runs under different loads; the
//! ratios hold better than the times): `navigate` with its default columns (parameters and
//! flags at every update) 0.50-1.75 s (0.41-1.44 M samples/s), with the ten columns only
//! 1.28 s in the loaded run; `integrate` forward 0.29-0.92 s for 15 or 21 states (1.7-1.9
//! times navigate's samples per second: it writes a row per second, not per update, and
//! runs no self-test), forward + smoother (21 states) 0.41-1.20 s (1.2-1.5 times navigate;
//! the smoother's pass 19-27 % of it). The target, at least 0.5 times navigate, is
//! met with room.

use std::fmt::Write as _;
use std::io::{BufWriter, Write as _};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::{Quaternion, Vector3};
use schuler::analysis::covariance::ErrorSpec;
use schuler::earth::{normal_gravity, WGS84};
use schuler::integration::{Block, IntegratorConfig, StateLayout};
use schuler::navigation::{NavConfig, NavState};
use schuler::sim::sensors::{grade, Rng};
use schuler_io::{write_table_csv, GNSS_COLUMNS, INCREMENT_COLUMNS};
use schuler_pipeline::{
    integrate_file, navigate_file, IntegrateJob, NavigateJob, Parameters, Progress,
};

const RATE_HZ: usize = 200;
const ROUNDS: usize = 3;
const LAT: f64 = std::f64::consts::FRAC_PI_6; // 30 deg
const LON: f64 = 1.989_675_347_273_334; // 114 deg
const H: f64 = 20.0;

fn go_on(_: &Progress) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// The increments CSV of `seconds` at `RATE_HZ` (module docs).
fn write_imu(path: &Path, seconds: usize) {
    let (s, c) = LAT.sin_cos();
    let omega = WGS84.omega_ie;
    let rate = 30f64.to_radians();
    let g = normal_gravity(LAT, H);
    let dt = 1.0 / RATE_HZ as f64;
    let mut out = BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(out, "{}", INCREMENT_COLUMNS.join(",")).unwrap();
    let mut line = String::new();
    for k in 0..seconds * RATE_HZ {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (p0, p1) = (rate * t0, rate * t1);
        let d = [
            omega * c * (p1.sin() - p0.sin()) / rate,
            omega * c * (p1.cos() - p0.cos()) / rate,
            (rate - omega * s) * dt,
        ];
        line.clear();
        let _ = writeln!(line, "{t1},{},{},{},0.0,0.0,{}", d[0], d[1], d[2], -g * dt);
        out.write_all(line.as_bytes()).unwrap();
    }
    out.flush().unwrap();
}

/// The GNSS CSV of 1 Hz fixes (module docs).
fn write_gnss(path: &Path, seconds: usize) {
    let mut rng = Rng::new(1);
    let (r_m, r_n) = WGS84.radii(LAT);
    let mut rows = Vec::with_capacity(seconds * 7);
    for k in 1..=seconds {
        rows.extend_from_slice(&[
            k as f64,
            (LAT + rng.normal() / (r_m + H)).to_degrees(),
            (LON + rng.normal() / ((r_n + H) * LAT.cos())).to_degrees(),
            H + rng.normal(),
            1.0,
            1.0,
            1.0,
        ]);
    }
    write_table_csv(path, &[], &GNSS_COLUMNS, &rows, &[false; 7]).unwrap();
}

fn initial() -> NavState {
    NavState {
        t: 0.0,
        lat: LAT,
        lon: LON,
        h: H,
        v_n: Vector3::zeros(),
        q_nb: Quaternion::identity(),
    }
}

fn integrate_job(dir: &Path, imu: &Path, gnss: &Path, states: usize, smooth: bool) -> IntegrateJob {
    let spec = ErrorSpec {
        position: Vector3::repeat(1.0),
        velocity: Vector3::repeat(0.1),
        attitude: Vector3::new(1e-3, 1e-3, 1e-2),
        imu: grade("tactical").unwrap(),
    };
    let mut config = IntegratorConfig::new(spec);
    if states == 21 {
        config.layout = StateLayout::new(&[Block::GyroScale, Block::AccelScale]).unwrap();
    }
    let mut job = IntegrateJob::new(imu, gnss, dir.join("integrated.csv"), config);
    job.initial = Some(initial());
    job.innovations_output = Some(dir.join("innovations.csv"));
    if smooth {
        job.smoothed_output = Some(dir.join("smoothed.csv"));
    }
    job
}

fn main() {
    let seconds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3600);
    let dir: PathBuf =
        std::env::temp_dir().join(format!("schuler-bench-integrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (imu, gnss) = (dir.join("imu.csv"), dir.join("gnss.csv"));
    write_imu(&imu, seconds);
    write_gnss(&gnss, seconds);
    let samples = (seconds * RATE_HZ) as f64;
    let mut navigate = NavigateJob::new(&imu, dir.join("nav.csv"), NavConfig::default());
    navigate.initial = Some(initial());
    let mut bare = navigate.clone();
    bare.parameters = Parameters::Off;
    let jobs = [
        (
            "integrate 15 states, forward",
            integrate_job(&dir, &imu, &gnss, 15, false),
        ),
        (
            "integrate 21 states, forward",
            integrate_job(&dir, &imu, &gnss, 21, false),
        ),
        (
            "integrate 21 states, forward + smoother",
            integrate_job(&dir, &imu, &gnss, 21, true),
        ),
    ];
    let mut best = [f64::INFINITY; 5];
    let mut smooth_share = f64::NAN;
    for _ in 0..ROUNDS {
        let start = Instant::now();
        navigate_file(&navigate, go_on).unwrap();
        best[0] = best[0].min(start.elapsed().as_secs_f64());
        let start = Instant::now();
        navigate_file(&bare, go_on).unwrap();
        best[1] = best[1].min(start.elapsed().as_secs_f64());
        for (k, (_, job)) in jobs.iter().enumerate() {
            let start = Instant::now();
            let summary = integrate_file(job, go_on).unwrap();
            let seconds = start.elapsed().as_secs_f64();
            assert_eq!(
                summary.gnss_used as usize,
                3600.min(summary.samples as usize / RATE_HZ)
            );
            if seconds < best[k + 2] {
                best[k + 2] = seconds;
                if let Some(s) = summary.smooth_seconds {
                    smooth_share = s / seconds;
                }
            }
        }
    }
    println!("{seconds} s of {RATE_HZ} Hz IMU ({samples} samples), 1 Hz GNSS; best of {ROUNDS}, interleaved");
    println!("| job | seconds | samples/s | vs navigate |");
    println!("|---|---|---|---|");
    let names = [
        "navigate (defaults: parameters, flags)",
        "navigate (the ten columns)",
    ];
    let names = names.into_iter().chain(jobs.iter().map(|(n, _)| *n));
    for (name, t) in names.zip(best) {
        println!(
            "| {name} | {t:.3} | {:.3e} | {:.2} |",
            samples / t,
            best[0] / t
        );
    }
    println!(
        "the smoother's pass: {:.0} % of the forward + smoother job",
        100.0 * smooth_share
    );
    let _ = std::fs::remove_dir_all(&dir);
}
