//! `navigate_file`: the `navigate` job of [`schuler_pipeline`] for Python (the `schuler
//! navigate` command): dicts in, the summary dict out, the GIL released while the blocks run,
//! the progress callback and Ctrl-C checked after every block.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use schuler_pipeline::{
    kind_name, navigate_file as run, Aiding, AltitudeSeries, EsgSeries, FlagSummary, NavigateJob,
    Parameters, PipelineError, Progress, RunSummary, DEFAULT_BLOCK_ROWS,
};

use crate::errors::{io_error, to_py};
use crate::files::{rate_model, read_options, route};
use crate::navigation::{
    axis_pair, compensation_from_dict, config_from_dict, state_from_array, state_to_array,
};

/// Navigate the IMU file `imu_path` and write the navigation CSV `out_path`.
///
/// `initial`: 11 numbers (`t, lat, lon, h, v_ned, q_nb`), or None to take the file header's
/// (PSINS). `read`: `format` (`"auto"`, `"csv"`, `"psins"`, `"text"`), `axes` (a convention
/// name such as `"RFU"`), `magnitude_check` (bool), `rate_model`. `altitude`: `(t, h)` arrays
/// for a damped vertical channel on an external altitude; `esg`: `(t, (n, 6) readouts)` for
/// the ESG navigator (not both). `progress(rows, bytes, total_bytes)` is called after every
/// block. Returns a summary dict.
#[pyfunction]
#[pyo3(signature = (imu_path, out_path, initial, config, calibration=None, read=None, altitude=None, progress=None, block_rows=DEFAULT_BLOCK_ROWS, parameters=true, route=None, capture_radius=0.0, esg=None))]
#[allow(clippy::too_many_arguments)]
pub fn navigate_file<'py>(
    py: Python<'py>,
    imu_path: PathBuf,
    out_path: PathBuf,
    initial: Option<[f64; 11]>,
    config: &Bound<'py, PyDict>,
    calibration: Option<&Bound<'py, PyDict>>,
    read: Option<&Bound<'py, PyDict>>,
    altitude: Option<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    progress: Option<Bound<'py, PyAny>>,
    block_rows: usize,
    parameters: bool,
    route: Option<Vec<(f64, f64, Option<String>)>>,
    capture_radius: f64,
    esg: Option<(PyReadonlyArray1<'py, f64>, PyReadonlyArray2<'py, f64>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let aiding =
        match (altitude, esg) {
            (None, None) => Aiding::None,
            (Some((t, h)), None) => Aiding::Altitude(
                AltitudeSeries::new(t.as_slice()?.to_vec(), h.as_slice()?.to_vec())
                    .map_err(|e| python_error(py, e))?,
            ),
            (None, Some((t, axes))) => {
                let readouts = crate::convert::rows::<6>(py, "esg", &axes)?;
                let readouts = readouts.iter().map(axis_pair).collect();
                Aiding::Esg(
                    EsgSeries::new(t.as_slice()?.to_vec(), readouts)
                        .map_err(|e| python_error(py, e))?,
                )
            }
            (Some(_), Some(_)) => return Err(PyValueError::new_err(
                "altitude: the ESG navigator takes no external altitude; give altitude or esg, \
                 not both",
            )),
        };
    let parameters = match (parameters, route) {
        (false, _) => Parameters::Off,
        (true, None) => Parameters::WithoutRoute,
        (true, Some(points)) => Parameters::Route {
            route: self::route(points).map_err(|e| to_py(py, &e))?,
            capture_radius,
        },
    };
    let job = NavigateJob {
        imu: imu_path,
        output: out_path,
        read: read_options(read)?,
        rate_model: rate_model(read)?,
        initial: initial.map(state_from_array),
        config: config_from_dict(py, config)?,
        compensation: compensation_from_dict(py, calibration)?,
        aiding,
        parameters,
        block_rows,
    };
    let summary = run_job(py, progress, |report| run(&job, report))?;
    summary_dict(py, &summary)
}

/// Run a file job with the GIL released: `job` gets the callback to call after every block,
/// which calls `progress(rows, bytes, total_bytes)` (if any) and checks for Ctrl-C; either's
/// exception stops the run and is raised (the rows so far stay in the output as whole
/// lines). The job's own errors as [`python_error`].
pub(crate) fn run_job<T: Send>(
    py: Python<'_>,
    progress: Option<Bound<'_, PyAny>>,
    job: impl FnOnce(&mut dyn FnMut(&Progress) -> ControlFlow<()>) -> Result<T, PipelineError> + Send,
) -> PyResult<T> {
    let progress = progress.map(Bound::unbind);
    // What stopped the run from Python: the callback's exception, or KeyboardInterrupt.
    let mut raised: Option<PyErr> = None;
    let outcome = py.detach(|| {
        job(&mut |p: &Progress| {
            Python::attach(|py| {
                let called = match &progress {
                    Some(callback) => callback
                        .call1(py, (p.rows_read, p.bytes_read, p.file_len))
                        .map(drop),
                    None => Ok(()),
                };
                // Ctrl-C: the rows so far stay in the file as whole lines.
                match called.and_then(|()| py.check_signals()) {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(e) => {
                        raised = Some(e);
                        ControlFlow::Break(())
                    }
                }
            })
        })
    });
    match outcome {
        Ok(value) => Ok(value),
        Err(PipelineError::Stopped) => Err(raised
            .take()
            .unwrap_or_else(|| PyRuntimeError::new_err("the run stopped without its error"))),
        Err(e) => Err(python_error(py, e)),
    }
}

/// The exception of a failed run: the reader's and writer's as `FileFormatError`, the core's
/// as its `SchulerError` subclass (a sample's with the file's `path` and `row`), unusable
/// options as `ValueError`.
pub(crate) fn python_error(py: Python<'_>, e: PipelineError) -> PyErr {
    match e {
        PipelineError::Io(e) => io_error(py, &e),
        PipelineError::Nav { path, line, error } => nav_error(py, &error, &path, line),
        PipelineError::Setup(e) => to_py(py, &e),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The core's exception for `e`, its message led by the file and line, with `path` and `row`.
fn nav_error(py: Python<'_>, e: &schuler::Error, path: &Path, row: usize) -> PyErr {
    let err = to_py(py, e);
    let message = format!("{}: line {row}: {e}", path.display());
    let new = match err.get_type(py).call1((message,)) {
        Ok(v) => PyErr::from_value(v),
        Err(_) => err,
    };
    let value = new.value(py);
    let _ = value.setattr("arg", e.arg());
    let _ = value.setattr("index", None::<usize>);
    let _ = value.setattr("row", row);
    let _ = value.setattr("path", path.display().to_string());
    new
}

/// `{"rows_read", "samples_used", "samples_skipped", "updates", "format", "axes", "kind",
/// "warnings", "flags", "final_state"}`.
fn summary_dict<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rows_read", s.rows_read)?;
    d.set_item("samples_used", s.samples_used)?;
    d.set_item("samples_skipped", s.samples_skipped)?;
    d.set_item("updates", s.updates)?;
    d.set_item("format", s.format.name())?;
    d.set_item("axes", s.axes.name())?;
    d.set_item("kind", kind_name(s.kind))?;
    d.set_item("warnings", PyList::new(py, s.warning_messages())?)?;
    d.set_item("flags", flags_dict(py, &s.flags)?)?;
    d.set_item("final_state", state_to_array(&s.final_state).to_vec())?;
    Ok(d)
}

/// `{"samples": flagged samples, "rows": flagged rows, "checks": {name: {"samples",
/// "first_line", "bit"}}}`.
fn flags_dict<'py>(py: Python<'py>, flags: &FlagSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("samples", flags.samples)?;
    d.set_item("rows", flags.rows)?;
    let checks = PyDict::new(py);
    for count in &flags.checks {
        let c = PyDict::new(py);
        c.set_item("samples", count.samples)?;
        c.set_item("first_line", count.first_line)?;
        c.set_item("bit", count.flag.0)?;
        checks.set_item(count.check.name(), c)?;
    }
    d.set_item("checks", checks)?;
    Ok(d)
}

/// Register the function on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(navigate_file, m)?)
}
