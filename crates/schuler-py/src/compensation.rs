//! Instrument error compensation of whole arrays (the navigators' input step, for analyses
//! such as an alignment that read the samples themselves).

use nalgebra::Vector3;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::map_rows;
use crate::navigation::compensation_from_dict;

/// Compensate samples `[dt, gyro_xyz, accel_xyz]` (n, 7) with a calibration dict (as the
/// navigators take it): returns `[gyro_xyz, accel_xyz]` (n, 6) in body axes. Increments take
/// their interval `dt` \[s\]; rates take `dt = 1` (the model is linear in the interval).
/// Stored quanta are not applied (the samples are increments or rates already).
#[pyfunction]
#[pyo3(signature = (samples, calibration=None))]
pub fn compensate<'py>(
    py: Python<'py>,
    samples: PyReadonlyArray2<'_, f64>,
    calibration: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let compensation = compensation_from_dict(py, calibration)?;
    map_rows::<7, 6>(py, "samples", samples, |r| {
        schuler::error::check_all_finite("samples", r.iter())?;
        if r[0] <= 0.0 {
            return Err(schuler::Error::invalid(
                "samples",
                format!("dt must be positive, got {}", r[0]),
            ));
        }
        let (g, a) = compensation.apply(
            &Vector3::new(r[1], r[2], r[3]),
            &Vector3::new(r[4], r[5], r[6]),
            r[0],
        );
        Ok([g.x, g.y, g.z, a.x, a.y, a.z])
    })
}

/// Register the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(compensate, m)?)?;
    Ok(())
}
