//! Monte Carlo of the nonlinear simulator and navigator: every error of an [`ErrorSpec`] drawn
//! at random for each run, the navigation errors recorded along the trajectory, and their
//! sample statistics — the check of the linear covariance ([`super::covariance`]) and the
//! answer where the linear model stops being one.
//!
//! **A run** `r` draws, from stream `2^61 + r` of [`Rng::stream`] on the seed, one standard
//! normal deviate per constant term and multiplies it by the specification's one-sigma: the
//! initial position (NED metres), velocity and attitude errors `φ`, every gyro and
//! accelerometer bias, scale factor and off-diagonal misalignment, every g-sensitivity element
//! (in that order). The noise terms keep the specification's densities and are realised by the
//! simulator's own streams `8 r .. 8 r + 7` ([`ImuSimulator::for_run`]). The simulator applies
//! the drawn model to the trajectory's exact samples (computed once and shared by all runs),
//! the navigator starts from the drawn initial error, and at every epoch the error
//! `[δN, δE, δD, δv_N, δv_E, δv_D, φ_N, φ_E, φ_D]` (metres, m/s, rad; `φ` of the contract) is
//! kept.
//!
//! **Determinism**: runs are independent and each result is stored in its own slot; statistics
//! are summed in run order. The same seed gives bit-identical results on 1 thread or on all,
//! and a run computed elsewhere (a cluster node running [`run_one`]) is the same run.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Matrix3, Vector3};

use super::covariance::{ErrorSpec, NavCovariance, HELD_HEIGHT_TOLERANCE};
use super::error_model::MISALIGNMENT_ELEMENTS;
use crate::earth::WGS84;
use crate::error::{Error, Result};
use crate::navigation::{Compensation, NavConfig, NavState, Navigator, Sample};
use crate::rotation::{dcm_from_quat, quat_from_dcm, skew, vee};
use crate::sim::sensors::{ImuSimulator, Rng};
use crate::sim::{ExactSample, TruthState};

/// The stream offset of the parameter draws (module docs).
pub const PARAMETER_STREAM: u64 = 1 << 61;

/// The errors of one run at every epoch, `[δN, δE, δD, δv_N, δv_E, δv_D, φ_N, φ_E, φ_D]`.
pub type RunErrors = Vec<[f64; 9]>;

/// What a Monte Carlo does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonteCarlo {
    /// Number of runs.
    pub runs: usize,
    /// Index of the first run: runs `first_run .. first_run + runs` are made (a cluster node
    /// makes its share of a larger Monte Carlo; run `r` is the same wherever it is made).
    pub first_run: u64,
    /// Seed of every random draw.
    pub seed: u64,
    /// Worker threads; 0 takes every core the machine offers.
    pub threads: usize,
    /// Samples between recorded epochs (a multiple of the navigator's samples per update).
    pub samples_per_epoch: usize,
}

/// The errors of every run at every epoch (runs `first_run ..` in order).
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    /// Epoch times \[s\].
    pub t: Vec<f64>,
    /// One [`RunErrors`] per run, in run order.
    pub runs: Vec<RunErrors>,
}

impl MonteCarloResult {
    /// The sample mean and covariance (divisor `n − 1`) at epoch `k`, summed in run order.
    pub fn statistics(&self, k: usize) -> ([f64; 9], NavCovariance) {
        let n = self.runs.len() as f64;
        let mut mean = [0.0; 9];
        for run in &self.runs {
            for (m, x) in mean.iter_mut().zip(run[k]) {
                *m += x / n;
            }
        }
        let mut cov = NavCovariance::zeros();
        for run in &self.runs {
            let d = nalgebra::SVector::<f64, 9>::from_fn(|i, _| run[k][i] - mean[i]);
            cov += d * d.transpose();
        }
        (mean, cov / (n - 1.0).max(1.0))
    }
}

/// The errors drawn for run `run` (module docs): `spec` with every one-sigma replaced by this
/// run's value, the initial errors (NED metres, m/s, `φ` rad) and the IMU model.
pub fn draw(spec: &ErrorSpec, seed: u64, run: u64) -> ErrorSpec {
    let mut rng = Rng::stream(seed, PARAMETER_STREAM.wrapping_add(run));
    let mut vector = |v: &Vector3<f64>| v.map(|s| s * rng.normal());
    let (position, velocity, attitude) = (
        vector(&spec.position),
        vector(&spec.velocity),
        vector(&spec.attitude),
    );
    let mut imu = spec.imu;
    imu.seed = seed;
    for triad in [&mut imu.gyro, &mut imu.accel] {
        triad.bias = vector(&triad.bias);
        triad.scale_factor = vector(&triad.scale_factor);
    }
    let mut draw_off = |m: &Matrix3<f64>| {
        let mut out = Matrix3::zeros();
        for &(i, j) in &MISALIGNMENT_ELEMENTS {
            out[(i, j)] = m[(i, j)] * rng.normal();
        }
        out
    };
    imu.gyro.misalignment = draw_off(&imu.gyro.misalignment);
    imu.accel.misalignment = draw_off(&imu.accel.misalignment);
    imu.g_sensitivity = imu.g_sensitivity.map(|s| s * rng.normal());
    ErrorSpec {
        position,
        velocity,
        attitude,
        imu,
    }
}

/// The navigator's initial state of a run: `start` with the initial errors `drawn` of
/// [`draw`] (position NED metres, velocity, `φ`; computed − true).
pub fn drawn_start(start: &TruthState, drawn: &ErrorSpec) -> NavState {
    let (r_m, r_n) = WGS84.radii(start.lat);
    let mut state: NavState = *start;
    state.lat += drawn.position.x / (r_m + start.h);
    state.lon += drawn.position.y / ((r_n + start.h) * start.lat.cos());
    state.h -= drawn.position.z;
    state.v_n += drawn.velocity;
    let c = (Matrix3::identity() - skew(&drawn.attitude)) * dcm_from_quat(&start.q_nb);
    state.q_nb = quat_from_dcm(&c);
    state
}

/// The navigation error of `nav` against `truth`, `[δN, δE, δD, δv, φ]` (module docs).
pub fn navigation_error(nav: &NavState, truth: &TruthState) -> [f64; 9] {
    let (r_m, r_n) = WGS84.radii(truth.lat);
    let d_lon = (nav.lon - truth.lon + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
        - std::f64::consts::PI;
    let d = dcm_from_quat(&nav.q_nb) * dcm_from_quat(&truth.q_nb).transpose();
    let phi = -vee(&((d - d.transpose()) / 2.0));
    let dv = nav.v_n - truth.v_n;
    [
        (nav.lat - truth.lat) * (r_m + truth.h),
        d_lon * truth.lat.cos() * (r_n + truth.h),
        -(nav.h - truth.h),
        dv.x,
        dv.y,
        dv.z,
        phi.x,
        phi.y,
        phi.z,
    ]
}

/// One run (module docs) over `samples` from `start`, the errors every `samples_per_epoch`
/// samples.
///
/// # Errors
/// Those of the simulator's model and of the navigator (a drawn state it refuses), and
/// [`Error::Invalid`] naming `samples_per_epoch` when an epoch does not fall on an update.
pub fn run_one(
    samples: &[(ExactSample, TruthState)],
    start: &TruthState,
    config: NavConfig,
    spec: &ErrorSpec,
    seed: u64,
    run: u64,
    samples_per_epoch: usize,
) -> Result<RunErrors> {
    let drawn = draw(spec, seed, run);
    let mut sensors = ImuSimulator::for_run(drawn.imu, run)?;
    let mut nav = Navigator::new(drawn_start(start, &drawn), config, Compensation::none())?;
    let mut out = Vec::with_capacity(samples.len() / samples_per_epoch.max(1));
    for (i, (sample, truth)) in samples.iter().enumerate() {
        if let Some(m) = sensors.try_apply(sample)? {
            nav.push(&Sample::increments(m.t, m.delta_theta_b, m.delta_v_b))?;
        }
        if (i + 1) % samples_per_epoch == 0 {
            let s = nav.state();
            if (s.t - truth.t).abs() > 1e-6 {
                return Err(Error::invalid(
                    "samples_per_epoch",
                    format!(
                        "epoch at {} s falls between the navigator's updates (last at {} s); \
                         use a multiple of its samples per update",
                        truth.t, s.t
                    ),
                ));
            }
            out.push(navigation_error(&s, truth));
        }
    }
    Ok(out)
}

/// The Monte Carlo (module docs) on `mc.threads` threads; `progress(done, runs)` is called
/// after each run from the worker that made it.
///
/// # Errors
/// [`Error::Invalid`] naming `runs` (0) or `samples_per_epoch` (0, or more than the samples),
/// `vertical` when a held height is not the trajectory's, and the first error of any run (by
/// run order).
pub fn monte_carlo(
    samples: &[(ExactSample, TruthState)],
    start: &TruthState,
    config: NavConfig,
    spec: &ErrorSpec,
    mc: &MonteCarlo,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MonteCarloResult> {
    if mc.runs == 0 {
        return Err(Error::invalid("runs", "must be at least 1"));
    }
    if mc.samples_per_epoch == 0 || mc.samples_per_epoch > samples.len() {
        return Err(Error::invalid(
            "samples_per_epoch",
            format!(
                "must be in 1..={}, got {}",
                samples.len(),
                mc.samples_per_epoch
            ),
        ));
    }
    spec.imu.validate()?;
    if let crate::navigation::Vertical::Hold { h } = config.vertical {
        if let Some((_, truth)) = samples
            .iter()
            .find(|(_, truth)| (truth.h - h).abs() > HELD_HEIGHT_TOLERANCE)
        {
            return Err(Error::invalid(
                "vertical",
                format!(
                    "the trajectory leaves the held height {h} m by {:.1} m at {} s; hold the \
                     height only on a level trajectory",
                    truth.h - h,
                    truth.t
                ),
            ));
        }
    }
    let runs = parallel_runs(mc.runs, mc.threads, progress, |r| {
        run_one(
            samples,
            start,
            config,
            spec,
            mc.seed,
            mc.first_run + r as u64,
            mc.samples_per_epoch,
        )
    })?;
    let t = samples
        .iter()
        .enumerate()
        .filter(|(i, _)| (i + 1) % mc.samples_per_epoch == 0)
        .map(|(_, (_, truth))| truth.t)
        .collect();
    Ok(MonteCarloResult { t, runs })
}

/// `f(r)` for every run `r` in `0..runs` on `threads` worker threads (0: every core), each
/// result in its own slot so that the order (and the numbers) do not depend on the threads;
/// `progress(done, runs)` after each run, from the worker that made it.
///
/// # Errors
/// The first error of any run, by run order; [`Error::Invalid`] naming `threads` when a worker
/// stopped early.
pub(crate) fn parallel_runs<T: Send>(
    runs: usize,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    f: impl Fn(usize) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
    .min(runs.max(1));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let mut slots: Vec<Option<Result<T>>> = (0..runs).map(|_| None).collect();
    let results: Vec<Vec<(usize, Result<T>)>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let r = next.fetch_add(1, Ordering::Relaxed);
                        if r >= runs {
                            break;
                        }
                        mine.push((r, f(r)));
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1, runs);
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_default())
            .collect()
    });
    for (r, result) in results.into_iter().flatten() {
        slots[r] = Some(result);
    }
    let mut out = Vec::with_capacity(runs);
    for slot in slots {
        match slot {
            Some(result) => out.push(result?),
            None => return Err(Error::invalid("threads", "a worker thread stopped early")),
        }
    }
    Ok(out)
}
