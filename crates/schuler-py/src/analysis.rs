//! Error analysis along a trajectory (a simulator profile or a sampled truth): the linear
//! covariance with its budget, and the Monte Carlo of the nonlinear simulator and navigator
//! (`schuler::analysis`).
//!
//! Both return the nine errors `[north, east, down (m), v_N, v_E, v_D (m/s), roll, pitch,
//! heading (rad)]`: the covariance as variances per source, the Monte Carlo as every run's
//! errors. And the outage metric of an integrated run (`schuler::analysis::outages`): the
//! largest drift per GNSS outage against a truth, and the filter's prediction of it.

use nalgebra::Vector3;
use numpy::ndarray::Array3;
use numpy::{PyArray1, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use schuler::analysis::covariance::{euler_map, propagate, ErrorSpec, SOURCES};
use schuler::analysis::error_model::ErrorModel;
use schuler::analysis::montecarlo::{monte_carlo, MonteCarlo};
use schuler::analysis::outages::{outage_drift, outage_drift_predicted, OutageMetric, Outages};
use schuler::navigation::{NavConfig, Vertical};
use schuler::rotation::dcm_from_quat;
use schuler::sim::{ExactSample, TruthState};

use crate::convert::{rows, vector};
use crate::errors::to_py;
use crate::sim::{model_from_dict, trajectory_from_records, truth_fit, Record};

/// The exact samples and the initial truth of a trajectory: a dict with `initial`, `segments`,
/// `overlays` (a profile, as `profile_simulation` takes it), or with `t` (n, 1), `llh`, `v_n`,
/// `q_nb` and `through_positions` (a sampled truth, as `from_truth_simulation`).
pub(crate) fn trajectory_samples(
    py: Python<'_>,
    trajectory: &Bound<'_, PyDict>,
    rate_hz: f64,
) -> PyResult<(TruthState, Vec<(ExactSample, TruthState)>)> {
    if let Some(initial) = trajectory.get_item("initial")? {
        let initial: [f64; 9] = initial.extract()?;
        let get = |key: &str| -> PyResult<Vec<Record>> {
            match trajectory.get_item(key)? {
                Some(v) => v.extract(),
                None => Ok(Vec::new()),
            }
        };
        let t = trajectory_from_records(py, initial, &get("segments")?, &get("overlays")?)?;
        let generator = t.imu(rate_hz).map_err(|e| to_py(py, &e))?;
        return Ok((t.initial_truth(), py.detach(|| generator.collect())));
    }
    let array = |key: &str| -> PyResult<PyReadonlyArray2<'_, f64>> {
        trajectory
            .get_item(key)?
            .ok_or_else(|| {
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "trajectory: needs `initial` (a profile) or `{key}` (a sampled truth)"
                ))
            })?
            .extract()
    };
    let (t, llh, v, q) = (array("t")?, array("llh")?, array("v_n")?, array("q_nb")?);
    let through: bool = match trajectory.get_item("through_positions")? {
        Some(v) => v.extract()?,
        None => true,
    };
    let fit = truth_fit(py, &t, &llh, &v, &q, through)?;
    let start = fit.state(fit.start()).map_err(|e| to_py(py, &e))?;
    let generator = fit.increments(rate_hz).map_err(|e| to_py(py, &e))?;
    let samples = py.detach(|| generator.collect());
    Ok((start, samples))
}

pub(crate) fn spec(errors: &Bound<'_, PyDict>, initial_sigma: [f64; 9]) -> PyResult<ErrorSpec> {
    let [pn, pe, pd, vn, ve, vd, an, ae, ad] = initial_sigma;
    Ok(ErrorSpec {
        position: Vector3::new(pn, pe, pd),
        velocity: Vector3::new(vn, ve, vd),
        attitude: Vector3::new(an, ae, ad),
        imu: model_from_dict(errors)?,
    })
}

pub(crate) fn samples_per(
    py: Python<'_>,
    arg: &'static str,
    seconds: f64,
    rate_hz: f64,
) -> PyResult<usize> {
    let n = (seconds * rate_hz).round();
    if !(n >= 1.0 && (n - seconds * rate_hz).abs() < 1e-6 && n < 1e9) {
        let e = schuler::Error::invalid(
            arg,
            format!("{seconds} s must be a whole number of samples at {rate_hz} Hz"),
        );
        return Err(to_py(py, &e));
    }
    Ok(n as usize)
}

/// The covariance along a trajectory (a dict, see `trajectory_samples`: a profile or a sampled
/// truth) with the instrument errors `errors` (a sensor-model dict, every constant term's
/// magnitude its one-sigma) and the one-sigma initial errors `initial_sigma` (north, east,
/// down [m], NED velocity [m/s], phi N, E, D [rad]), in steps of `step_seconds`: `t` (n,),
/// `variance` (n, 16, 9) per source, `sources` (names).
#[pyfunction]
#[pyo3(signature = (trajectory, rate_hz, errors, initial_sigma, step_seconds=1.0, height_held=true))]
pub fn covariance_run<'py>(
    py: Python<'py>,
    trajectory: &Bound<'py, PyDict>,
    rate_hz: f64,
    errors: &Bound<'py, PyDict>,
    initial_sigma: [f64; 9],
    step_seconds: f64,
    height_held: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = spec(errors, initial_sigma)?;
    let per_step = samples_per(py, "step_seconds", step_seconds, rate_hz)?;
    let (start, samples) = trajectory_samples(py, trajectory, rate_hz)?;
    let model = ErrorModel {
        height_held,
        ..ErrorModel::default()
    };
    let epochs = py
        .detach(|| propagate(model, spec, &start, samples, per_step))
        .map_err(|e| to_py(py, &e))?;
    let n = epochs.len();
    let mut variance = Array3::<f64>::zeros((n, SOURCES.len(), 9));
    let mut t = Vec::with_capacity(n);
    for (k, e) in epochs.iter().enumerate() {
        t.push(e.t);
        for (s, p) in e.by_source.iter().enumerate() {
            for i in 0..6 {
                variance[(k, s, i)] = p[(i, i)];
            }
            let euler = e.euler_variances(p);
            for i in 0..3 {
                variance[(k, s, 6 + i)] = euler[i];
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, t))?;
    d.set_item("variance", PyArray3::from_owned_array(py, variance))?;
    d.set_item("sources", SOURCES.map(|s| s.name()).to_vec())?;
    Ok(d)
}

/// Monte Carlo along a trajectory (arguments as `covariance_run`): runs `first_run ..
/// first_run + runs` of `seed` on `threads` threads (0: all), the errors every
/// `epoch_seconds`; `progress(done, runs)` is called after each run. Returns `t` (n,) and
/// `errors` (runs, n, 9).
#[pyfunction]
#[pyo3(signature = (trajectory, rate_hz, errors, initial_sigma, runs, seed, first_run=0, threads=0, epoch_seconds=10.0, height_held=true, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo_run<'py>(
    py: Python<'py>,
    trajectory: &Bound<'py, PyDict>,
    rate_hz: f64,
    errors: &Bound<'py, PyDict>,
    initial_sigma: [f64; 9],
    runs: usize,
    seed: u64,
    first_run: u64,
    threads: usize,
    epoch_seconds: f64,
    height_held: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = spec(errors, initial_sigma)?;
    let per_epoch = samples_per(py, "epoch_seconds", epoch_seconds, rate_hz)?;
    let (start, samples) = trajectory_samples(py, trajectory, rate_hz)?;
    let config = NavConfig {
        vertical: if height_held {
            Vertical::Hold { h: start.h }
        } else {
            Vertical::Free
        },
        ..NavConfig::default()
    };
    let mc = MonteCarlo {
        runs,
        first_run,
        seed,
        threads,
        samples_per_epoch: per_epoch,
    };
    let report = |done: usize, total: usize| {
        if let Some(callback) = &progress {
            Python::attach(|py| {
                // A failing progress callback must not stop the runs.
                let _ = callback.call1(py, (done, total));
            });
        }
    };
    let result = py
        .detach(|| monte_carlo(&samples, &start, config, &spec, &mc, &report))
        .map_err(|e| to_py(py, &e))?;
    // The truth attitude at each epoch turns phi into roll, pitch and heading errors.
    let maps: Vec<_> = samples
        .iter()
        .enumerate()
        .filter(|(i, _)| (i + 1) % per_epoch == 0)
        .map(|(_, (_, truth))| euler_map(&dcm_from_quat(&truth.q_nb)))
        .collect();
    let n = result.t.len();
    let mut errors_out = Array3::<f64>::zeros((result.runs.len(), n, 9));
    for (r, run) in result.runs.iter().enumerate() {
        for (k, e) in run.iter().enumerate() {
            for i in 0..6 {
                errors_out[(r, k, i)] = e[i];
            }
            let euler = maps[k] * Vector3::new(e[6], e[7], e[8]);
            for i in 0..3 {
                errors_out[(r, k, 6 + i)] = euler[i];
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, result.t))?;
    d.set_item("errors", PyArray3::from_owned_array(py, errors_out))?;
    Ok(d)
}

/// The KF-GINS outage metric (`schuler::analysis::outages::outage_drift`) of the errors
/// `error_ned` (solution minus truth, NED [m], `(n, 3)`) at the times `t` `(n,)` [s] in the
/// windows `outages` (`START:LENGTH:EVERY`, seconds); with `sigma_ned` (the filter's NED
/// one-sigmas [m], `(n, 3)`) also its prediction (`outage_drift_predicted`). Returns `start`,
/// `end`, `samples`, `horizontal`, `vertical` (one per outage with a sample in it),
/// `rms_horizontal`, `rms_vertical`, and with `sigma_ned` `predicted_horizontal`,
/// `predicted_vertical`, `predicted_rms_horizontal`, `predicted_rms_vertical`.
#[pyfunction(name = "outage_drift")]
#[pyo3(signature = (outages, t, error_ned, sigma_ned=None))]
pub fn outage_drift_py<'py>(
    py: Python<'py>,
    outages: &str,
    t: PyReadonlyArray1<'py, f64>,
    error_ned: PyReadonlyArray2<'py, f64>,
    sigma_ned: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let windows: Outages = outages.parse().map_err(|e| to_py(py, &e))?;
    let t = t.as_slice()?;
    let vectors = |arg: &'static str, a: &PyReadonlyArray2<'py, f64>| -> PyResult<Vec<_>> {
        Ok(rows::<3>(py, arg, a)?.iter().map(vector).collect())
    };
    let errors = vectors("error_ned", &error_ned)?;
    let measured = outage_drift(&windows, t, &errors).map_err(|e| to_py(py, &e))?;
    let d = PyDict::new(py);
    let column = |f: fn(&schuler::analysis::outages::OutageDrift) -> f64, m: &OutageMetric| {
        PyArray1::from_vec(py, m.outages.iter().map(f).collect())
    };
    d.set_item("start", column(|o| o.start, &measured))?;
    d.set_item("end", column(|o| o.end, &measured))?;
    d.set_item("samples", column(|o| o.samples as f64, &measured))?;
    d.set_item("horizontal", column(|o| o.horizontal, &measured))?;
    d.set_item("vertical", column(|o| o.vertical, &measured))?;
    d.set_item("rms_horizontal", measured.rms_horizontal)?;
    d.set_item("rms_vertical", measured.rms_vertical)?;
    if let Some(sigma) = sigma_ned {
        let sigmas = vectors("sigma_ned", &sigma)?;
        let predicted = outage_drift_predicted(&windows, t, &sigmas).map_err(|e| to_py(py, &e))?;
        d.set_item("predicted_horizontal", column(|o| o.horizontal, &predicted))?;
        d.set_item("predicted_vertical", column(|o| o.vertical, &predicted))?;
        d.set_item("predicted_rms_horizontal", predicted.rms_horizontal)?;
        d.set_item("predicted_rms_vertical", predicted.rms_vertical)?;
    }
    Ok(d)
}

/// Register the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(outage_drift_py, m)?)?;
    m.add_function(wrap_pyfunction!(covariance_run, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo_run, m)?)?;
    Ok(())
}
