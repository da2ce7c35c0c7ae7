//! `navigate_file`: an IMU file in, the navigation CSV out, in blocks, without the samples ever
//! becoming Python objects (the `schuler navigate` command).
//!
//! Per block of rows: read and validate ([`schuler_io::ImuReader`]), turn rates into increments
//! (trapezoidal rule, see [`RateIntegrator`]), navigate ([`schuler::navigation::Navigator`]),
//! write the rows of the completed updates ([`schuler_io::NavWriter`], whole lines only), then
//! report progress to Python and check for Ctrl-C. Memory is one block, whatever the file's
//! length. The GIL is released while a block is processed.

use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use schuler::navigation::{
    Guidance, NavState, Navigator, ParameterUnit, Route, Waypoint, PARAMETER_COLUMNS,
    PARAMETER_COUNT, PARAMETER_UNITS,
};
use schuler_io::{
    AxisConvention, ImuBlock, ImuFormat, ImuKind, ImuReader, MagnitudeCheck, NavRow, NavWriter,
    ReadOptions,
};

use crate::errors::{io_error, to_py};
use crate::navigation::{compensation_from_dict, config_from_dict, state_from_array};

/// Rows per block.
const DEFAULT_BLOCK_ROWS: usize = 65_536;

/// Increments from rates. Sampled rates (the rate at each time stamp, `mean = false`):
/// `Δθ_k = ½ (ω_{k-1} + ω_k)(t_k - t_{k-1})`, likewise `Δv`, the exact integrals of rates linear
/// in time over each interval; the first interval after the initial time `t0` starts at `t0`,
/// and without a sample at or before `t0` it takes `ω_1 (t_1 - t_0)`. Mean rates (the average
/// over the interval ending at the stamp, `mean = true`, as `schuler simulate --rates` writes):
/// `Δθ_k = ω_k (t_k - t_{k-1})`, exact.
#[derive(Default)]
struct RateIntegrator {
    previous: Option<(Vector3<f64>, Vector3<f64>)>,
    t_previous: f64,
    mean: bool,
}

impl RateIntegrator {
    fn skip(&mut self, t: f64, omega: Vector3<f64>, f: Vector3<f64>) {
        self.previous = Some((omega, f));
        self.t_previous = t;
    }

    fn increments(
        &mut self,
        t0: f64,
        t: f64,
        omega: Vector3<f64>,
        f: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let dt = t - self.t_previous.max(t0);
        if self.mean {
            self.skip(t, omega, f);
            return (omega * dt, f * dt);
        }
        let (omega_prev, f_prev) = self.previous.unwrap_or((omega, f));
        self.skip(t, omega, f);
        ((omega_prev + omega) * (0.5 * dt), (f_prev + f) * (0.5 * dt))
    }
}

fn nav_row(s: &NavState) -> NavRow {
    let (heading, pitch, roll) = s.heading_pitch_roll();
    NavRow {
        t: s.t,
        lat: s.lat,
        lon: s.lon,
        h: s.h,
        v_n: [s.v_n.x, s.v_n.y, s.v_n.z],
        roll,
        pitch,
        heading,
    }
}

/// Linear interpolation of an altitude series (clamped at its ends), with a count of the
/// samples that fell outside its span.
struct AltitudeSeries {
    t: Vec<f64>,
    h: Vec<f64>,
    cursor: usize,
    outside: usize,
}

impl AltitudeSeries {
    fn at(&mut self, t: f64) -> f64 {
        let n = self.t.len();
        if t <= self.t[0] || t >= self.t[n - 1] {
            if t < self.t[0] || t > self.t[n - 1] {
                self.outside += 1;
            }
            return if t <= self.t[0] {
                self.h[0]
            } else {
                self.h[n - 1]
            };
        }
        while self.cursor + 1 < n && self.t[self.cursor + 1] < t {
            self.cursor += 1;
        }
        while self.cursor > 0 && self.t[self.cursor] > t {
            self.cursor -= 1;
        }
        let (t0, t1) = (self.t[self.cursor], self.t[self.cursor + 1]);
        let w = (t - t0) / (t1 - t0);
        self.h[self.cursor] + w * (self.h[self.cursor + 1] - self.h[self.cursor])
    }
}

/// Navigate the IMU file `imu_path` and write the navigation CSV `out_path`.
///
/// `initial`: 11 numbers (`t, lat, lon, h, v_ned, q_nb`), or None to take the file header's
/// (PSINS). `read`: `format` (`"auto"`, `"csv"`, `"psins"`, `"text"`), `axes` (a convention
/// name such as `"RFU"`), `magnitude_check` (bool). `altitude`: `(t, h)` arrays for a damped
/// vertical channel on an external altitude. `progress(rows, bytes, total_bytes)` is called
/// after every block. Returns a summary dict.
#[pyfunction]
#[pyo3(signature = (imu_path, out_path, initial, config, calibration=None, read=None, altitude=None, progress=None, block_rows=DEFAULT_BLOCK_ROWS, parameters=true, route=None, capture_radius=0.0))]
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
) -> PyResult<Bound<'py, PyDict>> {
    let config = config_from_dict(py, config)?;
    let compensation = compensation_from_dict(py, calibration)?;
    let mut options = read_options(read)?;
    // The calibration's stored scale factors turn a counts CSV's counts into increments (seed
    // eq 20); they override the file's comment (PSINS files keep their own header's).
    let stored = compensation.calibration();
    options.gyro_quantum = stored.gyro_quantum.map(Into::into).or(options.gyro_quantum);
    options.accel_quantum = stored
        .accel_quantum
        .map(Into::into)
        .or(options.accel_quantum);
    let mut reader = ImuReader::open(&imu_path, &options).map_err(|e| io_error(py, &e))?;
    let initial = match (initial, reader.initial()) {
        (Some(s), _) => state_from_array(s),
        (None, Some(row)) => state_of_row(row),
        (None, None) => {
            return Err(PyValueError::new_err(format!(
                "{}: the file has no initial state; give one (--init)",
                imu_path.display()
            )))
        }
    };
    let mut navigator = Navigator::new(initial, config, compensation).map_err(|e| to_py(py, &e))?;
    let mut altitude = match altitude {
        Some((t, h)) => {
            let (t, h) = (t.as_slice()?.to_vec(), h.as_slice()?.to_vec());
            if t.is_empty() || t.len() != h.len() {
                return Err(PyValueError::new_err(
                    "altitude: need equal, non-empty t and h columns",
                ));
            }
            Some(AltitudeSeries {
                t,
                h,
                cursor: 0,
                outside: 0,
            })
        }
        None => None,
    };
    let kind = reader.kind();
    let mut guidance = match (parameters, route) {
        (false, _) => None,
        (true, None) => Some(Guidance::without_route(&initial).map_err(|e| to_py(py, &e))?),
        (true, Some(points)) => {
            Some(guidance(&initial, points, capture_radius).map_err(|e| to_py(py, &e))?)
        }
    };
    let columns = parameter_columns();
    let extra: Vec<&str> = if guidance.is_some() {
        columns.iter().map(String::as_str).collect()
    } else {
        Vec::new()
    };
    let mut writer = NavWriter::create(&out_path, &extra).map_err(|e| io_error(py, &e))?;
    let mut row = [0.0; PARAMETER_COUNT];
    let mut block = ImuBlock::default();
    let mut rates = RateIntegrator {
        t_previous: f64::NEG_INFINITY,
        mean: rate_model(read)?,
        ..RateIntegrator::default()
    };
    let mut skipped = 0usize;
    let mut used = 0usize;
    let mut warnings: Vec<String> = Vec::new();
    let t0 = initial.t;
    let block_rows = block_rows.max(1);
    loop {
        let step = py.detach(|| -> Result<usize, StepError> {
            let n = reader
                .read_block(&mut block, block_rows)
                .map_err(StepError::Io)?;
            for k in 0..n {
                let t = block.t[k];
                let (gyro, accel) = (Vector3::from(block.gyro[k]), Vector3::from(block.accel[k]));
                if t <= t0 {
                    skipped += 1;
                    if kind == ImuKind::Rates {
                        rates.skip(t, gyro, accel);
                    }
                    continue;
                }
                let (dtheta, dv) = match kind {
                    ImuKind::Rates => rates.increments(t0, t, gyro, accel),
                    _ => (gyro, accel),
                };
                let result = match altitude.as_mut() {
                    Some(series) => {
                        let h = series.at(t);
                        navigator.step_at_with_altitude(t, &dtheta, &dv, h)
                    }
                    None => navigator.step_at(t, &dtheta, &dv),
                };
                used += 1;
                match result {
                    Ok(Some(state)) => {
                        let values: &[f64] = match guidance.as_mut() {
                            Some(g) => {
                                let p = g
                                    .parameters(&state, navigator.last_update_means())
                                    .map_err(|e| StepError::Nav(e, block.rows[k]))?;
                                row = csv_units(p.row());
                                &row
                            }
                            None => &[],
                        };
                        writer
                            .write_row(&nav_row(&state), values)
                            .map_err(StepError::Io)?;
                    }
                    Ok(None) => {}
                    Err(e) => return Err(StepError::Nav(e, block.rows[k])),
                }
            }
            Ok(n)
        });
        let n = match step {
            Ok(n) => n,
            Err(e) => {
                // Everything written so far is whole lines: leave a valid CSV behind.
                let _ = writer.flush();
                return Err(match e {
                    StepError::Io(e) => io_error(py, &e),
                    StepError::Nav(e, row) => nav_error(py, &e, &imu_path, row),
                });
            }
        };
        warnings.extend(reader.take_warnings().into_iter().map(|w| w.to_string()));
        if let Some(callback) = &progress {
            callback.call1((reader.rows_read(), reader.bytes_read(), reader.file_len()))?;
        }
        if let Err(e) = py.check_signals() {
            // Ctrl-C: the rows so far stay in the file as whole lines.
            let _ = writer.flush();
            return Err(e);
        }
        if n == 0 {
            break;
        }
    }
    if used == 0 {
        let _ = writer.flush();
        return Err(PyValueError::new_err(format!(
            "{}: no sample after the initial time {t0} s ({skipped} samples at or before it)",
            imu_path.display()
        )));
    }
    if let Some(series) = &altitude {
        if series.outside > 0 {
            warnings.push(format!(
                "{} samples lie outside the altitude series' time span; its end values were used",
                series.outside
            ));
        }
    }
    let rows = writer.rows();
    writer.finish().map_err(|e| io_error(py, &e))?;
    let summary = PyDict::new(py);
    summary.set_item("rows_read", reader.rows_read())?;
    summary.set_item("samples_used", used)?;
    summary.set_item("samples_skipped", skipped)?;
    summary.set_item("updates", rows)?;
    summary.set_item("format", reader.format().name())?;
    summary.set_item("axes", reader.axes().name())?;
    summary.set_item("kind", kind_name(kind))?;
    summary.set_item("warnings", PyList::new(py, warnings)?)?;
    summary.set_item(
        "final_state",
        crate::navigation::state_to_array(&navigator.state()).to_vec(),
    )?;
    Ok(summary)
}

/// The names of the parameter columns in the navigation CSV: angles in degrees (`_deg`) and
/// angular rates in degrees per second (`_dps`), as the contract's angle columns.
pub fn parameter_columns() -> Vec<String> {
    PARAMETER_COLUMNS
        .iter()
        .zip(PARAMETER_UNITS)
        .map(|(name, unit)| match unit {
            ParameterUnit::Radian => format!("{name}_deg"),
            ParameterUnit::RadianPerSecond => format!("{name}_dps"),
            _ => (*name).to_string(),
        })
        .collect()
}

/// A parameter row in the CSV's units ([`parameter_columns`]).
pub fn csv_units(mut row: [f64; PARAMETER_COUNT]) -> [f64; PARAMETER_COUNT] {
    for (value, unit) in row.iter_mut().zip(PARAMETER_UNITS) {
        if unit.is_angular() {
            *value = value.to_degrees();
        }
    }
    row
}

/// A [`Guidance`] along `points` (`lat`, `lon` \[rad\], optional name) from `start`.
pub fn guidance(
    start: &NavState,
    points: Vec<(f64, f64, Option<String>)>,
    capture_radius: f64,
) -> schuler::Result<Guidance> {
    let waypoints = points
        .into_iter()
        .map(|(lat, lon, name)| match name {
            Some(n) => Waypoint::new(lat, lon).with_name(n),
            None => Waypoint::new(lat, lon),
        })
        .collect();
    Guidance::new(start, Route::new(waypoints)?, capture_radius)
}

enum StepError {
    Io(schuler_io::Error),
    Nav(schuler::Error, usize),
}

fn nav_error(py: Python<'_>, e: &schuler::Error, path: &std::path::Path, row: usize) -> PyErr {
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

fn kind_name(kind: ImuKind) -> &'static str {
    match kind {
        ImuKind::Increments => "increments",
        ImuKind::Rates => "rates",
        ImuKind::Counts { .. } => "counts",
    }
}

fn state_of_row(row: &NavRow) -> NavState {
    let q = schuler::rotation::quat_from_dcm(
        &schuler::rotation::attitude_matrix(row.heading, row.pitch, row.roll).transpose(),
    );
    NavState {
        t: row.t,
        lat: row.lat,
        lon: row.lon,
        h: row.h,
        v_n: Vector3::from(row.v_n),
        q_nb: q,
    }
}

/// Whether rates are means over each interval (`read["rate_model"] == "mean"`) rather than
/// samples at the time stamps (`"sampled"`, the default).
fn rate_model(read: Option<&Bound<'_, PyDict>>) -> PyResult<bool> {
    let Some(v) = read
        .map(|d| d.get_item("rate_model"))
        .transpose()?
        .flatten()
    else {
        return Ok(false);
    };
    match v.extract::<String>()?.as_str() {
        "sampled" => Ok(false),
        "mean" => Ok(true),
        other => Err(PyValueError::new_err(format!(
            "rate_model: unknown {other:?}; use \"sampled\" (rate at each time stamp) or \"mean\" \
             (average over the interval ending there)"
        ))),
    }
}

fn read_options(read: Option<&Bound<'_, PyDict>>) -> PyResult<ReadOptions> {
    let mut options = ReadOptions::default();
    let Some(d) = read else {
        return Ok(options);
    };
    if let Some(v) = d.get_item("format")? {
        let name: String = v.extract()?;
        options.format = match name.as_str() {
            "auto" => ImuFormat::Auto,
            "csv" => ImuFormat::Csv,
            "psins" => ImuFormat::Psins,
            "text" => ImuFormat::Text,
            other => {
                return Err(PyValueError::new_err(format!(
                    "format: unknown {other:?}; use auto, csv, psins or text"
                )))
            }
        };
    }
    if let Some(v) = d.get_item("axes")? {
        if !v.is_none() {
            let name: String = v.extract()?;
            options.axes = Some(
                name.parse::<AxisConvention>()
                    .map_err(|e| PyValueError::new_err(format!("axes: {e}")))?,
            );
        }
    }
    if let Some(v) = d.get_item("magnitude_check")? {
        let on: bool = v.extract()?;
        options.magnitude_check = if on {
            MagnitudeCheck::On
        } else {
            MagnitudeCheck::Off
        };
    }
    Ok(options)
}

/// What an IMU file is, from its first lines: `format`, `axes`, `kind`, and the header's
/// initial state (11 numbers) or None.
#[pyfunction]
#[pyo3(signature = (imu_path, read=None))]
pub fn imu_file_info<'py>(
    py: Python<'py>,
    imu_path: PathBuf,
    read: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let options = read_options(read)?;
    let reader = ImuReader::open(&imu_path, &options).map_err(|e| io_error(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("format", reader.format().name())?;
    d.set_item("axes", reader.axes().name())?;
    d.set_item("kind", kind_name(reader.kind()))?;
    d.set_item(
        "initial",
        reader
            .initial()
            .map(|row| crate::navigation::state_to_array(&state_of_row(row)).to_vec()),
    )?;
    Ok(d)
}

/// Register the functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(navigate_file, m)?)?;
    m.add_function(wrap_pyfunction!(imu_file_info, m)?)?;
    Ok(())
}
