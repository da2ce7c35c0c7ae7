//! numpy <-> core conversions.
//!
//! Every batch function of `_core` takes 2-D float64 arrays shaped `(n, k)` (the Python layer
//! broadcasts and flattens the user's arrays into that form) and returns `(n, k_out)` arrays.
//! A 3x3 matrix travels as 9 numbers in row-major order, a quaternion as 4 numbers scalar first.

use nalgebra::{Matrix3, Quaternion, Vector3};
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::to_py;

/// The rows of a C-contiguous `(n, K)` array as a slice of `[f64; K]`.
pub fn rows<'a, const K: usize>(
    py: Python<'_>,
    arg: &'static str,
    array: &'a PyReadonlyArray2<'_, f64>,
) -> PyResult<&'a [[f64; K]]> {
    let shape = array.shape();
    let found = format!("{shape:?}");
    let shape_error = || {
        to_py(
            py,
            &schuler::Error::Shape {
                arg,
                expected: format!("(n, {K}) C-contiguous float64"),
                found: found.clone(),
            },
        )
    };
    if shape[1] != K {
        return Err(shape_error());
    }
    let flat = array.as_slice().map_err(|_| shape_error())?;
    let (chunks, rest) = flat.as_chunks::<K>();
    debug_assert!(rest.is_empty());
    Ok(chunks)
}

/// Apply `f` to every row of `input` and collect the results into an `(n, O)` array; the first
/// failing row raises its error with the row index.
pub fn map_rows<'py, const I: usize, const O: usize>(
    py: Python<'py>,
    arg: &'static str,
    input: PyReadonlyArray2<'_, f64>,
    f: impl Fn(&[f64; I]) -> schuler::Result<[f64; O]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = rows::<I>(py, arg, &input)?;
    let mut out = Vec::with_capacity(rows.len() * O);
    for (index, row) in rows.iter().enumerate() {
        let value = f(row).map_err(|e| to_py(py, &e.at(index)))?;
        out.extend_from_slice(&value);
    }
    to_array::<O>(py, rows.len(), out)
}

/// Apply `f` to pairs of rows of two arrays of equal length.
pub fn map_row_pairs<'py, const I: usize, const J: usize, const O: usize>(
    py: Python<'py>,
    args: (&'static str, &'static str),
    first: PyReadonlyArray2<'_, f64>,
    second: PyReadonlyArray2<'_, f64>,
    f: impl Fn(&[f64; I], &[f64; J]) -> schuler::Result<[f64; O]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = rows::<I>(py, args.0, &first)?;
    let b = rows::<J>(py, args.1, &second)?;
    if a.len() != b.len() {
        let e = schuler::Error::Shape {
            arg: args.1,
            expected: format!("({}, {J}) to match {}", a.len(), args.0),
            found: format!("({}, {J})", b.len()),
        };
        return Err(to_py(py, &e));
    }
    let mut out = Vec::with_capacity(a.len() * O);
    for (index, (x, y)) in a.iter().zip(b).enumerate() {
        let value = f(x, y).map_err(|e| to_py(py, &e.at(index)))?;
        out.extend_from_slice(&value);
    }
    to_array::<O>(py, a.len(), out)
}

fn to_array<'py, const O: usize>(
    py: Python<'py>,
    n: usize,
    out: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = Array2::from_shape_vec((n, O), out)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, array))
}

/// A row-major 3x3 matrix from 9 numbers.
pub fn matrix(row: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(row)
}

/// 9 numbers in row-major order from a 3x3 matrix.
pub fn matrix_row_major(m: &Matrix3<f64>) -> [f64; 9] {
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
    ]
}

/// A quaternion from 4 numbers, scalar first.
pub fn quaternion(row: &[f64; 4]) -> Quaternion<f64> {
    Quaternion::new(row[0], row[1], row[2], row[3])
}

/// 4 numbers, scalar first, from a quaternion.
pub fn quaternion_scalar_first(q: &Quaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// A vector from 3 numbers.
pub fn vector(row: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(row[0], row[1], row[2])
}

/// 3 numbers from a vector.
pub fn vector_array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// [`schuler::Error::Invalid`] naming `arg` for the first key of `d` not in `allowed` (a
/// configuration dict built by the Python layer from user input).
pub fn unknown_keys(
    py: Python<'_>,
    arg: &'static str,
    d: &Bound<'_, PyDict>,
    allowed: &[&str],
) -> PyResult<()> {
    for key in d.keys() {
        let key: String = key.extract()?;
        if !allowed.contains(&key.as_str()) {
            let e = schuler::Error::invalid(
                arg,
                format!("unknown field {key:?}; allowed: {}", allowed.join(", ")),
            );
            return Err(to_py(py, &e));
        }
    }
    Ok(())
}

/// The 3-vector under `key` of a dict, if present.
pub fn get_vec3(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<Vector3<f64>>> {
    match d.get_item(key)? {
        Some(v) => {
            let a: [f64; 3] = v.extract()?;
            Ok(Some(Vector3::from(a)))
        }
        None => Ok(None),
    }
}

/// The 3x3 matrix (a sequence of 3 rows) under `key` of a dict, if present.
pub fn get_mat3(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<Matrix3<f64>>> {
    match d.get_item(key)? {
        Some(v) => {
            let a: [[f64; 3]; 3] = v.extract()?;
            Ok(Some(Matrix3::from_fn(|i, j| a[i][j])))
        }
        None => Ok(None),
    }
}

/// Define a `#[pyfunction]` that maps every row of one `(n, I)` array to a row of an `(n, O)`
/// array with a fallible closure body; errors are raised with the row index.
///
/// `row_function!(/// doc
///     name, "arg", [I] -> [O], |pattern| { body returning schuler::Result<[f64; O]> });`
macro_rules! row_function {
    (
        $(#[$meta:meta])* $name:ident, $arg:literal, [$i:literal] -> [$o:literal], |$row:pat_param| $body:block
    ) => {
        $(#[$meta])*
        #[pyfunction]
        pub fn $name<'py>(
            py: Python<'py>,
            rows: PyReadonlyArray2<'_, f64>,
        ) -> PyResult<Bound<'py, PyArray2<f64>>> {
            $crate::convert::map_rows::<$i, $o>(
                py,
                $arg,
                rows,
                |$row: &[f64; $i]| -> schuler::Result<[f64; $o]> { $body },
            )
        }
    };
}
pub(crate) use row_function;
