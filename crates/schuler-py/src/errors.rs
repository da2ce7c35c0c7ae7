//! The core's error enum mapped onto Python exceptions.
//!
//! Every exception derives from `SchulerError`, itself a `ValueError`, and carries the
//! attributes `arg` (the argument at fault) and `index` (the offending row, or `None`).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    _core,
    SchulerError,
    PyValueError,
    "Bad input to schuler; `arg` names the argument and `index` the offending row."
);
create_exception!(
    _core,
    NonFiniteError,
    SchulerError,
    "A value is NaN or infinite."
);
create_exception!(
    _core,
    OutOfRangeError,
    SchulerError,
    "A value is outside its allowed range."
);
create_exception!(
    _core,
    NotRotationError,
    SchulerError,
    "A matrix is not a proper rotation."
);
create_exception!(
    _core,
    NotUnitQuaternionError,
    SchulerError,
    "A quaternion does not have unit norm."
);
create_exception!(
    _core,
    ShapeError,
    SchulerError,
    "An array has the wrong shape."
);

create_exception!(
    _core,
    FileFormatError,
    SchulerError,
    "A file cannot be read as what it claims to be; `path`, `row` (1-based line) and `hint` say where and what to do."
);

/// Convert a file error of `schuler_io` into [`FileFormatError`] with `path`, `row` (the
/// 1-based file line, or None), `hint`, and `arg`/`index` None.
pub fn io_error(py: Python<'_>, e: &schuler_io::Error) -> PyErr {
    let err = FileFormatError::new_err(e.to_string());
    let value = err.value(py);
    let _ = value.setattr("path", e.path().map(|p| p.display().to_string()));
    let _ = value.setattr("row", e.row());
    let _ = value.setattr("hint", e.hint());
    let _ = value.setattr("arg", py.None());
    let _ = value.setattr("index", py.None());
    err
}

/// Convert a core error into the matching Python exception, with `arg` and `index` set.
pub fn to_py(py: Python<'_>, error: &schuler::Error) -> PyErr {
    use schuler::Error;
    let message = error.to_string();
    let err = match error {
        Error::NonFinite { .. } => NonFiniteError::new_err(message),
        Error::OutOfRange { .. } => OutOfRangeError::new_err(message),
        Error::NotRotation { .. } => NotRotationError::new_err(message),
        Error::NotUnitQuaternion { .. } => NotUnitQuaternionError::new_err(message),
        Error::Shape { .. } => ShapeError::new_err(message),
        Error::Invalid { .. } => SchulerError::new_err(message),
    };
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail in practice; if it did, the
    // exception is still raised with its message.
    let _ = value.setattr("arg", error.arg());
    let _ = value.setattr("index", error.index());
    err
}

/// Register the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SchulerError", py.get_type::<SchulerError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("OutOfRangeError", py.get_type::<OutOfRangeError>())?;
    m.add("NotRotationError", py.get_type::<NotRotationError>())?;
    m.add(
        "NotUnitQuaternionError",
        py.get_type::<NotUnitQuaternionError>(),
    )?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("FileFormatError", py.get_type::<FileFormatError>())?;
    Ok(())
}
