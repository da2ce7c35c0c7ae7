//! Bindings of `schuler::init`'s inertial-frame and fine alignment.
//!
//! Each takes the increments of the window as two `(n, 3)` arrays and returns a dict: `c_nb`
//! (9 numbers, row-major), `phi_covariance` (9, rad^2), `roll`, `pitch`, `heading` and their
//! `*_sigma` [rad]; the fine alignment adds `gyro_bias`, `accel_bias` (body, SI) with their
//! sigmas, `innovation_ratio`, `covariance_inflation` and `updates`. The kernels run with the
//! GIL released.

use nalgebra::{Matrix3, Vector3};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use schuler::init::{self, AlignedAttitude, FineConfig};
use schuler::Result;

use crate::convert::{get_vec3, matrix_row_major, rows, unknown_keys, vector_array};
use crate::errors::to_py;

fn vectors(r: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    r.iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect()
}

fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T> + Send) -> PyResult<T> {
    py.detach(f).map_err(|e| to_py(py, &e))
}

fn attitude_dict<'py>(py: Python<'py>, a: &AlignedAttitude) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("c_nb", matrix_row_major(&a.c_nb).to_vec())?;
    d.set_item(
        "phi_covariance",
        matrix_row_major(&a.phi_covariance).to_vec(),
    )?;
    d.set_item("roll", a.roll)?;
    d.set_item("pitch", a.pitch)?;
    d.set_item("heading", a.heading)?;
    d.set_item("roll_sigma", a.roll_sigma)?;
    d.set_item("pitch_sigma", a.pitch_sigma)?;
    d.set_item("heading_sigma", a.heading_sigma)?;
    Ok(d)
}

/// Inertial-frame coarse alignment (`schuler::init::inertial_frame_alignment`) of the
/// increments `dtheta` [rad], `dv` [m/s] `(n, 3)` at interval `dt` [s].
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn inertial_frame_alignment<'py>(
    py: Python<'py>,
    dtheta: PyReadonlyArray2<'_, f64>,
    dv: PyReadonlyArray2<'_, f64>,
    dt: f64,
    lat: f64,
    h: f64,
    arw: f64,
    vrw: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let dtheta = vectors(rows::<3>(py, "dtheta", &dtheta)?);
    let dv = vectors(rows::<3>(py, "dv", &dv)?);
    let a = run(py, move || {
        init::inertial_frame_alignment(&dtheta, &dv, dt, lat, h, arw, vrw)
    })?;
    attitude_dict(py, &a)
}

/// Kalman fine alignment (`schuler::init::fine_alignment`) from the start attitude `c_nb0`
/// (9 numbers, row-major `C_b^n`) with the settings `config` (keys of `FineConfig`, SI; absent
/// keys take the core's defaults).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn fine_alignment<'py>(
    py: Python<'py>,
    dtheta: PyReadonlyArray2<'_, f64>,
    dv: PyReadonlyArray2<'_, f64>,
    dt: f64,
    lat: f64,
    h: f64,
    c_nb0: [f64; 9],
    config: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    unknown_keys(
        py,
        "config",
        config,
        &[
            "update_period",
            "arw",
            "vrw",
            "gyro_bias_sigma",
            "accel_bias_sigma",
            "attitude_sigma",
            "velocity_sigma",
        ],
    )?;
    let mut cfg = FineConfig::default();
    let scalar = |key: &str, value: &mut f64| -> PyResult<()> {
        if let Some(v) = config.get_item(key)? {
            *value = v.extract()?;
        }
        Ok(())
    };
    scalar("update_period", &mut cfg.update_period)?;
    scalar("arw", &mut cfg.arw)?;
    scalar("vrw", &mut cfg.vrw)?;
    scalar("gyro_bias_sigma", &mut cfg.gyro_bias_sigma)?;
    scalar("accel_bias_sigma", &mut cfg.accel_bias_sigma)?;
    scalar("velocity_sigma", &mut cfg.velocity_sigma)?;
    if let Some(s) = get_vec3(config, "attitude_sigma")? {
        cfg.attitude_sigma = s;
    }
    let c0 = Matrix3::from_row_slice(&c_nb0);
    let dtheta = vectors(rows::<3>(py, "dtheta", &dtheta)?);
    let dv = vectors(rows::<3>(py, "dv", &dv)?);
    let a = run(py, move || {
        init::fine_alignment(&dtheta, &dv, dt, lat, h, &c0, &cfg)
    })?;
    let d = attitude_dict(py, &a.attitude)?;
    d.set_item("gyro_bias", vector_array(&a.gyro_bias).to_vec())?;
    d.set_item("gyro_bias_sigma", vector_array(&a.gyro_bias_sigma).to_vec())?;
    d.set_item("accel_bias", vector_array(&a.accel_bias).to_vec())?;
    d.set_item(
        "accel_bias_sigma",
        vector_array(&a.accel_bias_sigma).to_vec(),
    )?;
    d.set_item("innovation_ratio", a.innovation_ratio)?;
    d.set_item("covariance_inflation", a.covariance_inflation)?;
    d.set_item("updates", a.updates)?;
    Ok(d)
}

/// Register the functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(inertial_frame_alignment, m)?)?;
    m.add_function(wrap_pyfunction!(fine_alignment, m)?)?;
    Ok(())
}
