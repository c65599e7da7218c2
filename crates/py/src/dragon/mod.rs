//! `aerolink.dragon`: the DRAGON-type multilink robot (DRAGON paper, Zhao, Okada, Inaba, IJRR
//! 2022): model and kinematics (Sec. 2.1, App. B), wrench matrix Q (eq. 3–4), allocation
//! (eq. 31–32, 45–76), feasibility (eq. 5–10, 77–81), pose control (eq. 23–30, 40–44) and the
//! full control step.

mod allocation;
mod contact;
mod flight;
mod kinematics;
mod pose;
mod robot;
mod servo_region;

pub use allocation::{Allocation, Feasibility};
pub use contact::ContactForce;
pub use flight::{FlightController, Step};
pub use kinematics::Kinematics;
pub use pose::{PoseController, Wrenches};
pub use robot::Robot;

use aerolink_core::Error as CoreError;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{array1, mat3_array, scalar};

/// Maps a core error to `ValueError` (bad input) or `RuntimeError` (numerical failure), with
/// the core's message prefixed by `context`.
pub fn core_error(context: &str, e: CoreError) -> PyErr {
    let message = format!("{context}: {e}");
    match e {
        CoreError::NonFinite { .. }
        | CoreError::InvalidParameter { .. }
        | CoreError::WrongLength { .. }
        | CoreError::OutOfLimits { .. } => PyValueError::new_err(message),
        _ => PyRuntimeError::new_err(message),
    }
}

/// `{W}R_{CoG}` of Fig. 6(c): Rx(π/2) Rz(π/4), shape (3, 3).
#[pyfunction]
fn fig6c_attitude(py: Python<'_>) -> Py<PyArray2<f64>> {
    mat3_array(py, &aerolink_core::multilink::quad::fig6c_attitude())
}

/// The rotation Rz(yaw) Ry(pitch) Rx(roll) (Z-Y-X Euler angles \[rad\]), shape (3, 3).
#[pyfunction]
fn rpy_rotation(py: Python<'_>, roll: f64, pitch: f64, yaw: f64) -> PyResult<Py<PyArray2<f64>>> {
    let r = aerolink_core::math::rpy_rotation(
        scalar(roll, "roll")?,
        scalar(pitch, "pitch")?,
        scalar(yaw, "yaw")?,
    );
    Ok(mat3_array(py, &r))
}

/// The quad's normal form q = [0, π/2, 0, π/2, 0, π/2] \[rad\].
#[pyfunction]
fn normal_form(py: Python<'_>) -> Py<PyArray1<f64>> {
    let h = core::f64::consts::FRAC_PI_2;
    array1(py, &[0.0, h, 0.0, h, 0.0, h])
}

/// Adds the dragon classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Kinematics>()?;
    m.add_class::<Allocation>()?;
    m.add_class::<Feasibility>()?;
    m.add_class::<Wrenches>()?;
    m.add_class::<ContactForce>()?;
    m.add_class::<Step>()?;
    m.add_class::<PoseController>()?;
    m.add_class::<FlightController>()?;
    m.add_function(wrap_pyfunction!(fig6c_attitude, m)?)?;
    m.add_function(wrap_pyfunction!(rpy_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(normal_form, m)?)?;
    Ok(())
}
