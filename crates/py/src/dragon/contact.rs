//! Maximum contact force of a two-ended grasp (Sec. 4.2.2, eq. 98–102): the `ContactForce`
//! class and the routine behind `Robot.max_contact_force`.

use aerolink_analysis::contact::{max_contact_force, ContactLimits};
use aerolink_core::multilink::{JointAngles, RobotModel};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use super::core_error;
use super::kinematics::joints_of;
use crate::arrays::{array1, vec3_rows};

/// Maximum contact force of a two-ended grasp (Sec. 4.2.2, eq. 98–102): with the vectored
/// thrust as internal wrench and with the joint torques alone (SOCP, Clarabel).
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct ContactForce {
    /// Maximum contact force f_c with thrust and joint torque \[N\] (eq. 100).
    pub f_c: f64,
    /// Maximum contact force with the joint torques alone (F_in = 0) \[N\].
    pub f_c_joint_only: f64,
    /// Joint torques τ_q at the optimum [N m], shape (2(N−1),).
    pub tau_q: Py<PyArray1<f64>>,
    /// Joint torques at the joint-only optimum [N m], shape (2(N−1),).
    pub tau_q_joint_only: Py<PyArray1<f64>>,
    /// Internal forces f_in,i per rotor, CoG frame \[N\], shape (N, 3) (eq. 70–71).
    pub f_in: Py<PyArray2<f64>>,
    /// Rotor positions p_Fi used, CoG frame \[m\], shape (N, 3).
    pub rotor_positions: Py<PyArray2<f64>>,
    /// g = J_cᵀ n_c: joint torque per newton of contact force \[m\] (eq. 98–99), shape (2(N−1),).
    pub contact_joint_torque: Py<PyArray1<f64>>,
    /// The two contact points, CoG frame \[m\], shape (2, 3).
    pub contact_points: Py<PyArray2<f64>>,
    /// n_c, unit vector from contact 2 to contact 1, shape (3,).
    pub contact_normal: Py<PyArray1<f64>>,
    /// Object width \[m\].
    pub width: f64,
    /// Clarabel's status of the thrust problem.
    pub status: String,
    /// Relative duality gap of the thrust problem.
    pub gap: f64,
}

/// The quad's grasp pose of the paper (Sec. 5.4.1), the default of `max_contact_force`.
const PAPER_GRASP_JOINTS: [f64; 6] = [0.0, 1.53, 0.0, core::f64::consts::FRAC_PI_2, 0.0, 1.36];

pub(super) fn max_contact_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: Option<&Bound<'_, PyAny>>,
    width: f64,
    limits: &ContactLimits,
) -> PyResult<ContactForce> {
    let q = match q {
        Some(o) if !o.is_none() => joints_of(model, o, true)?,
        _ if N == 4 => {
            JointAngles::<N>::from_slice(&PAPER_GRASP_JOINTS).map_err(|e| core_error("q", e))?
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "q: required for a robot with {N} links (the default is the quad's grasp)"
            )))
        }
    };
    if !(width.is_finite() && width > 0.0) {
        return Err(PyValueError::new_err(format!(
            "width: must be a positive number [m], got {width}"
        )));
    }
    let r = py
        .detach(|| max_contact_force(model, &q, width, limits))
        .map_err(|e| {
            if e.bad_input() {
                PyValueError::new_err(format!("max_contact_force: {e}"))
            } else {
                PyRuntimeError::new_err(format!("max_contact_force: {e}"))
            }
        })?;
    Ok(ContactForce {
        f_c: r.f_c,
        f_c_joint_only: r.f_c_joint_only,
        tau_q: array1(py, &r.tau_q),
        tau_q_joint_only: array1(py, &r.tau_q_joint_only),
        f_in: vec3_rows(py, &r.f_in),
        rotor_positions: vec3_rows(py, &r.statics.rotor_positions),
        contact_joint_torque: array1(py, r.statics.contact_torque.as_slice()),
        contact_points: vec3_rows(py, &r.statics.contacts.points),
        contact_normal: array1(py, r.statics.contacts.normal.as_slice()),
        width: r.statics.contacts.width,
        status: r.report.status.clone(),
        gap: r.report.gap,
    })
}
