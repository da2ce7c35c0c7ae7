//! The integrated system's Monte Carlo (`schuler::integration::montecarlo`) for Python: a
//! share of runs along a trajectory (`integrated_montecarlo_run`, what a Dask task makes) and
//! the consistency statistics of the runs put together (`integrated_consistency`).

use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use schuler::integration::montecarlo::{
    integrated_monte_carlo, IntegratedMonteCarlo, IntegratedResult, IntegratedRun,
};
use schuler::integration::IntegratorConfig;
use schuler::navigation::NavConfig;
use schuler::Error;

use crate::analysis::{spec, trajectory_samples};
use crate::errors::to_py;
use crate::sim::aiding::gnss_from_dict;

use super::{options, Options};

/// Runs `first_run .. first_run + runs` of `seed` of the integrated system along
/// `trajectory` (a profile or a sampled truth dict, as `montecarlo_run`) at `rate_hz`, the
/// errors drawn from `errors` (a sensor-model dict) and `initial_sigma` (north, east, down
/// \[m\], velocity \[m/s\], `φ` \[rad\]), the GNSS receiver of the `gnss` dict (as
/// `profile_simulation`'s; its `outages` remove fixes), the filter of `config` (the keys of
/// `integrate`'s config: `states`, `zupt`, `nhc`, ...; `outages` there is not used: the
/// receiver's are), `lever_arm` known to the filter, a row every `row_seconds`, on `threads`
/// threads (0: all); `progress(done, runs)` after each run.
///
/// Returns `t` (n,), per run and row `errors` and `sigma` (runs, n, 9: north, east, down
/// \[m\], velocity \[m/s\], `φ` \[rad\]) and `nees` (runs, n, 4: position, velocity,
/// attitude, all nine), `innovations` (a list of (m, 3) whitened GNSS-position innovations
/// per run), `accepted`, `rejected` (runs,) and, when the receiver has outages, `outages`
/// (runs, k, 4: per outage the largest horizontal and vertical error and their prediction
/// from the one-sigmas \[m\]).
#[pyfunction]
#[pyo3(signature = (trajectory, rate_hz, errors, initial_sigma, gnss, runs, seed, first_run=0, threads=0, config=None, lever_arm=None, row_seconds=1.0, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn integrated_montecarlo_run<'py>(
    py: Python<'py>,
    trajectory: &Bound<'py, PyDict>,
    rate_hz: f64,
    errors: &Bound<'py, PyDict>,
    initial_sigma: [f64; 9],
    gnss: &Bound<'py, PyDict>,
    runs: usize,
    seed: u64,
    first_run: u64,
    threads: usize,
    config: Option<&Bound<'py, PyDict>>,
    lever_arm: Option<[f64; 3]>,
    row_seconds: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut filter = IntegratorConfig::new(spec(errors, initial_sigma)?);
    let Options { aids, .. } = options(py, config, &mut filter)?;
    let gnss = gnss_from_dict(gnss)?;
    if let Some(l) = lever_arm {
        filter.sensors.gnss_lever_arm = l.into();
    }
    let (start, samples) = trajectory_samples(py, trajectory, rate_hz)?;
    let mc = IntegratedMonteCarlo {
        runs,
        first_run,
        seed,
        threads,
        gnss,
        filter,
        aids,
        row_interval: row_seconds,
        nav: NavConfig::default(),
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
        .detach(|| integrated_monte_carlo(&samples, &start, &mc, &report))
        .map_err(|e| to_py(py, &e))?;
    let (n, r) = (result.t.len(), result.runs.len());
    let mut errors_out = Array3::<f64>::zeros((r, n, 9));
    let mut sigma_out = Array3::<f64>::zeros((r, n, 9));
    let mut nees_out = Array3::<f64>::zeros((r, n, 4));
    let innovations = PyList::empty(py);
    for (i, run) in result.runs.iter().enumerate() {
        for k in 0..n {
            for j in 0..9 {
                errors_out[(i, k, j)] = run.errors[k][j];
                sigma_out[(i, k, j)] = run.sigma[k][j];
            }
            for j in 0..4 {
                nees_out[(i, k, j)] = run.nees[k][j];
            }
        }
        let z = Array2::from_shape_vec(
            (run.innovations.len(), 3),
            run.innovations.as_flattened().to_vec(),
        )
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        innovations.append(PyArray2::from_owned_array(py, z))?;
    }
    let d = PyDict::new(py);
    if let Some(outages) = &gnss.outages {
        let mut rows = Vec::new();
        for run in &result.runs {
            let (measured, predicted) = run
                .outage_drift(&result.t, outages)
                .map_err(|e| to_py(py, &e))?;
            for (m, p) in measured.outages.iter().zip(&predicted.outages) {
                rows.extend([m.horizontal, m.vertical, p.horizontal, p.vertical]);
            }
        }
        let k = rows.len() / (4 * r.max(1));
        let a = Array3::from_shape_vec((r, k, 4), rows)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        d.set_item("outages", PyArray3::from_owned_array(py, a))?;
    }
    d.set_item("t", PyArray1::from_vec(py, result.t.clone()))?;
    d.set_item("errors", PyArray3::from_owned_array(py, errors_out))?;
    d.set_item("sigma", PyArray3::from_owned_array(py, sigma_out))?;
    d.set_item("nees", PyArray3::from_owned_array(py, nees_out))?;
    d.set_item("innovations", innovations)?;
    let counts = |f: fn(&IntegratedRun) -> u64| -> Vec<u64> { result.runs.iter().map(f).collect() };
    d.set_item("accepted", PyArray1::from_vec(py, counts(|r| r.accepted)))?;
    d.set_item("rejected", PyArray1::from_vec(py, counts(|r| r.rejected)))?;
    Ok(d)
}

/// The consistency statistics (`IntegratedResult::consistency`) of runs put together: rows
/// `t` (n,), `nees` (runs, n, 4), `innovations` (a list of (m, 3) arrays, one per run), over
/// the rows from `t_first` on. Returns `mean_nees` (4,), `interval` (4, 2), `share_inside`
/// (4,), `autocorrelation` and `white_bound` (lags 1 to 5), `rows`.
#[pyfunction]
#[pyo3(signature = (t, nees, innovations, t_first=0.0))]
pub fn integrated_consistency<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    nees: PyReadonlyArray3<'py, f64>,
    innovations: Vec<Bound<'py, PyArray2<f64>>>,
    t_first: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let t = t.as_slice()?.to_vec();
    let nees = nees.as_array();
    let (r, n, w) = nees.dim();
    if n != t.len() || w != 4 || innovations.len() != r {
        let e = Error::Shape {
            arg: "nees",
            expected: format!("(runs, {}, 4) with one innovations array per run", t.len()),
            found: format!(
                "({r}, {n}, {w}) and {} innovations arrays",
                innovations.len()
            ),
        };
        return Err(to_py(py, &e));
    }
    let mut runs = Vec::with_capacity(r);
    for (i, z) in innovations.iter().enumerate() {
        let z = z.readonly();
        let z = z.as_array();
        if z.ncols() != 3 {
            let e = Error::Shape {
                arg: "innovations",
                expected: "(m, 3) per run".into(),
                found: format!("{:?} for run {i}", z.dim()),
            };
            return Err(to_py(py, &e));
        }
        runs.push(IntegratedRun {
            nees: (0..n)
                .map(|k| std::array::from_fn(|j| nees[(i, k, j)]))
                .collect(),
            innovations: z
                .rows()
                .into_iter()
                .map(|row| [row[0], row[1], row[2]])
                .collect(),
            ..IntegratedRun::default()
        });
    }
    let c = IntegratedResult { t, runs }
        .consistency(t_first)
        .map_err(|e| to_py(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("mean_nees", c.mean_nees.to_vec())?;
    d.set_item(
        "interval",
        c.interval
            .iter()
            .map(|&(a, b)| vec![a, b])
            .collect::<Vec<_>>(),
    )?;
    d.set_item("share_inside", c.share_inside.to_vec())?;
    d.set_item("autocorrelation", c.autocorrelation.to_vec())?;
    d.set_item("white_bound", c.white_bound.to_vec())?;
    d.set_item("rows", c.rows)?;
    Ok(d)
}

/// Register the functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(integrated_montecarlo_run, m)?)?;
    m.add_function(wrap_pyfunction!(integrated_consistency, m)?)?;
    Ok(())
}
