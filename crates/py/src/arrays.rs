//! Conversion of Python inputs to checked Rust values, and of results to numpy arrays.
//!
//! Every input goes through [`real_array`]: a float64 ndarray is read as is (any strides), other
//! array-likes go through `numpy.asarray` and must have a real dtype (integer or float; bool,
//! complex, object and strings are refused with `TypeError`). Then the shape is checked
//! (`ValueError` naming the argument, the expected and the given shape) and every element must
//! be finite (`ValueError` naming the argument and the index). Values are copied into owned
//! storage, so no strided numpy view ever reaches nalgebra (STYLE.md: nalgebra 0.35 issue #1616).

use nalgebra::{Matrix3, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// An input read into row-major (C-order) data and its shape.
#[derive(Debug, Clone, PartialEq)]
pub struct RealArray {
    /// Elements in C order.
    pub data: Vec<f64>,
    /// Shape.
    pub shape: Vec<usize>,
}

/// numpy's way of printing a shape: `(6,)`, `(3, 3)`, `()`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads `obj` as a real float64 array (see the module doc). `name` names it in errors.
pub fn real_array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<RealArray> {
    let py = obj.py();
    let array: Bound<'_, PyArrayDyn<f64>> = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let numpy = py.import("numpy")?;
            let a = numpy.call_method1("asarray", (obj,)).map_err(|e| {
                PyTypeError::new_err(format!("{name}: cannot be read as an array: {e}"))
            })?;
            let dtype = a.getattr("dtype")?;
            let kind: String = dtype.getattr("kind")?.extract()?;
            if !matches!(kind.as_str(), "i" | "u" | "f") {
                return Err(PyTypeError::new_err(format!(
                    "{name}: expected a real (float64) array, got dtype {}",
                    dtype.str()?
                )));
            }
            a.call_method1("astype", ("float64",))?
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|_| {
                    PyTypeError::new_err(format!("{name}: could not be converted to float64"))
                })?
        }
    };
    let readonly = array
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: cannot be read: {e}")))?;
    let view = readonly.as_array();
    let out = RealArray {
        shape: view.shape().to_vec(),
        data: view.iter().copied().collect(),
    };
    if let Some(index) = out.data.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: element {index} (C order) is not finite ({})",
            out.data.get(index).copied().unwrap_or(f64::NAN)
        )));
    }
    Ok(out)
}

/// A 1-D input of exactly `len` elements.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let a = real_array(obj, name)?;
    if a.shape != [len] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({len},), got {}",
            shape_text(&a.shape)
        )));
    }
    Ok(a.data)
}

/// A 1-D input of exactly `N` elements as a fixed array.
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let v = vector(obj, name, N)?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// An optional 1-D input of `N` elements, `default` when `None`.
pub fn fixed_or<const N: usize>(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: [f64; N],
) -> PyResult<[f64; N]> {
    match obj {
        Some(o) if !o.is_none() => fixed::<N>(o, name),
        _ => Ok(default),
    }
}

/// A 3-vector, zero when `None`.
pub fn vec3_or_zero(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from(fixed_or::<3>(obj, name, [0.0; 3])?))
}

/// A 2-D input of shape `rows × cols`, row-major.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str, rows: usize, cols: usize) -> PyResult<Vec<f64>> {
    let a = real_array(obj, name)?;
    if a.shape != [rows, cols] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({rows}, {cols}), got {}",
            shape_text(&a.shape)
        )));
    }
    Ok(a.data)
}

/// A 3×3 matrix, `default` when `None`.
pub fn mat3_or(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: Matrix3<f64>,
) -> PyResult<Matrix3<f64>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Matrix3::from_row_slice(&matrix(o, name, 3, 3)?)),
        _ => Ok(default),
    }
}

/// A finite float scalar.
pub fn scalar(value: f64, name: &str) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: must be finite, got {value}"
        )))
    }
}

/// A 1-D numpy array.
pub fn array1(py: Python<'_>, v: &[f64]) -> Py<PyArray1<f64>> {
    PyArray1::from_slice(py, v).unbind()
}

/// A 2-D numpy array from rows (all of length `cols`).
pub fn array2_rows<R: AsRef<[f64]>>(py: Python<'_>, rows: &[R], cols: usize) -> Py<PyArray2<f64>> {
    let mut data = Vec::with_capacity(rows.len() * cols);
    for r in rows {
        let r = r.as_ref();
        for j in 0..cols {
            data.push(r.get(j).copied().unwrap_or(f64::NAN));
        }
    }
    array2_data(py, rows.len(), cols, data)
}

/// A 2-D numpy array from row-major data of `rows × cols` elements.
pub fn array2_data(py: Python<'_>, rows: usize, cols: usize, data: Vec<f64>) -> Py<PyArray2<f64>> {
    match Array2::from_shape_vec((rows, cols), data) {
        Ok(a) => a.into_pyarray(py).unbind(),
        // Unreachable by construction (callers pass rows × cols elements); an empty array
        // rather than a panic.
        Err(_) => Array2::<f64>::zeros((0, cols)).into_pyarray(py).unbind(),
    }
}

/// A 3×3 nalgebra matrix as a numpy array.
pub fn mat3_array(py: Python<'_>, m: &Matrix3<f64>) -> Py<PyArray2<f64>> {
    let rows: Vec<[f64; 3]> = (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect();
    array2_rows(py, &rows, 3)
}

/// Vectors as the rows of an `n × 3` numpy array.
pub fn vec3_rows(py: Python<'_>, vs: &[Vector3<f64>]) -> Py<PyArray2<f64>> {
    let rows: Vec<[f64; 3]> = vs.iter().map(|v| [v.x, v.y, v.z]).collect();
    array2_rows(py, &rows, 3)
}

/// One of `allowed` (case-sensitive), or a `ValueError` listing them.
pub fn choice<'a>(value: &'a str, name: &str, allowed: &[&str]) -> PyResult<&'a str> {
    if allowed.contains(&value) {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: expected one of {}, got {value:?}",
            allowed
                .iter()
                .map(|a| format!("{a:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}
