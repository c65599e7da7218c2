//! Pose control of the CoG (eq. 23–30, 40–44): the `PoseController` and `Wrenches` classes,
//! the gains and setpoints from keyword arguments.

use aerolink_core::control::pose::{
    ControlMode, DesiredWrench, PidLimits, PoseController as CorePoseController, PoseGains,
    PoseSetpoint, RigidState,
};
use nalgebra::{Matrix3, Vector3};
use numpy::PyArray1;
use pyo3::prelude::*;

use super::core_error;
use crate::arrays::{array1, choice, fixed, fixed_or, mat3_or, scalar, vec3_or_zero};

/// Output of the pose controller (eq. 30 and 44): wrenches [f; τ] in the CoG frame [N, N m].
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Wrenches {
    /// Full desired wrench w^des (eq. 30 = 40 + 42), shape (6,).
    pub full: Py<PyArray1<f64>>,
    /// Truncated desired wrench w_tr^des (eq. 41 + 43), shape (6,).
    pub truncated: Py<PyArray1<f64>>,
    /// Position error e_r (eq. 24), world frame \[m\], shape (3,).
    pub position_error: Py<PyArray1<f64>>,
    /// Attitude error e_R (Lee's sign, eq. 27 with opposite sign), shape (3,).
    pub attitude_error: Py<PyArray1<f64>>,
    /// A PID limit was active.
    pub saturated: bool,
}

/// Pose gains from keyword arguments (Table 2 defaults), `limits` = "dragon" or "none".
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn gains_of(
    kf_p: Option<&Bound<'_, PyAny>>,
    kf_i: Option<&Bound<'_, PyAny>>,
    kf_d: Option<&Bound<'_, PyAny>>,
    ktau_p: Option<&Bound<'_, PyAny>>,
    ktau_i: Option<&Bound<'_, PyAny>>,
    ktau_d: Option<&Bound<'_, PyAny>>,
    limits: &str,
) -> PyResult<PoseGains> {
    let d = PoseGains::default();
    let v =
        |o: Option<&Bound<'_, PyAny>>, name: &str, dv: Vector3<f64>| -> PyResult<Vector3<f64>> {
            Ok(Vector3::from(fixed_or::<3>(o, name, dv.into())?))
        };
    let (position_limits, attitude_limits) = match choice(limits, "limits", &["dragon", "none"])? {
        "none" => (PidLimits::default(), PidLimits::default()),
        _ => (d.position_limits, d.attitude_limits),
    };
    let gains = PoseGains {
        kf_p: v(kf_p, "kf_p", d.kf_p)?,
        kf_i: v(kf_i, "kf_i", d.kf_i)?,
        kf_d: v(kf_d, "kf_d", d.kf_d)?,
        ktau_p: v(ktau_p, "ktau_p", d.ktau_p)?,
        ktau_i: v(ktau_i, "ktau_i", d.ktau_i)?,
        ktau_d: v(ktau_d, "ktau_d", d.ktau_d)?,
        position_limits,
        attitude_limits,
    };
    gains.validate().map_err(|e| core_error("gains", e))?;
    Ok(gains)
}

pub(super) fn wrenches_object(py: Python<'_>, d: &DesiredWrench) -> Wrenches {
    Wrenches {
        full: array1(py, d.full.as_slice()),
        truncated: array1(py, d.truncated.as_slice()),
        position_error: array1(py, d.position_error.as_slice()),
        attitude_error: array1(py, d.attitude_error.as_slice()),
        saturated: d.saturated,
    }
}

/// Setpoint from keyword arguments (world position/velocity, desired attitude and rate).
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
pub(super) fn setpoint_of(
    position_des: Option<&Bound<'_, PyAny>>,
    velocity_des: Option<&Bound<'_, PyAny>>,
    attitude_des: Option<&Bound<'_, PyAny>>,
    angular_velocity_des: Option<&Bound<'_, PyAny>>,
    external_force_world: Option<&Bound<'_, PyAny>>,
    external_torque_cog: Option<&Bound<'_, PyAny>>,
) -> PyResult<PoseSetpoint> {
    Ok(PoseSetpoint {
        position: vec3_or_zero(position_des, "position_des")?,
        velocity: vec3_or_zero(velocity_des, "velocity_des")?,
        attitude: mat3_or(attitude_des, "attitude_des", Matrix3::identity())?,
        angular_velocity: vec3_or_zero(angular_velocity_des, "angular_velocity_des")?,
        external_force_world: vec3_or_zero(external_force_world, "external_force_world")?,
        external_torque_cog: vec3_or_zero(external_torque_cog, "external_torque_cog")?,
    })
}

/// The pose controller of the CoG (core `PoseController`): conventional PID/SO(3) control
/// (eq. 23–30) or splitted control (eq. 40–44), with its integrators.
#[pyclass(module = "aerolink.dragon")]
pub struct PoseController {
    inner: CorePoseController,
}

#[pymethods]
impl PoseController {
    /// `mode`: `"splitted"` (eq. 40–44, default) or `"conventional"` (eq. 23–30). Gains are
    /// the diagonals of K_f,p, K_f,i, K_f,d, K_τ,p, K_τ,i, K_τ,d (default Table 2); `limits`:
    /// `"dragon"` (the source controller's PID limits) or `"none"`.
    #[new]
    #[pyo3(signature = (mode="splitted", *, kf_p=None, kf_i=None, kf_d=None, ktau_p=None, ktau_i=None, ktau_d=None, limits="dragon"))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn new(
        mode: &str,
        kf_p: Option<&Bound<'_, PyAny>>,
        kf_i: Option<&Bound<'_, PyAny>>,
        kf_d: Option<&Bound<'_, PyAny>>,
        ktau_p: Option<&Bound<'_, PyAny>>,
        ktau_i: Option<&Bound<'_, PyAny>>,
        ktau_d: Option<&Bound<'_, PyAny>>,
        limits: &str,
    ) -> PyResult<Self> {
        let mode = match choice(mode, "mode", &["splitted", "conventional"])? {
            "conventional" => ControlMode::Conventional,
            _ => ControlMode::Splitted,
        };
        let gains = gains_of(kf_p, kf_i, kf_d, ktau_p, ktau_i, ktau_d, limits)?;
        Ok(Self {
            inner: CorePoseController::new(gains, mode).map_err(|e| core_error("gains", e))?,
        })
    }

    /// One step of eq. 23–30 / 40–44. `mass` m_Σ \[kg\], `inertia` I_Σ (3, 3) [kg m²],
    /// `gravity` g [m/s²]; the measured CoG state: `position`, `velocity` (world, m, m/s),
    /// `attitude` {W}R_{CoG} (3, 3), `angular_velocity` (CoG frame, rad/s); the setpoint
    /// (`*_des`, default origin, level, at rest) and external wrench feed-forward (eq. 25, 29);
    /// `dt` \[s\] > 0. Returns the full and truncated wrenches.
    #[pyo3(signature = (mass, inertia, position, velocity, attitude, angular_velocity, dt, *, gravity=9.80665, position_des=None, velocity_des=None, attitude_des=None, angular_velocity_des=None, external_force_world=None, external_torque_cog=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn update(
        &mut self,
        py: Python<'_>,
        mass: f64,
        inertia: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        attitude: &Bound<'_, PyAny>,
        angular_velocity: &Bound<'_, PyAny>,
        dt: f64,
        gravity: f64,
        position_des: Option<&Bound<'_, PyAny>>,
        velocity_des: Option<&Bound<'_, PyAny>>,
        attitude_des: Option<&Bound<'_, PyAny>>,
        angular_velocity_des: Option<&Bound<'_, PyAny>>,
        external_force_world: Option<&Bound<'_, PyAny>>,
        external_torque_cog: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Wrenches> {
        let inertia = Matrix3::from_row_slice(&crate::arrays::matrix(inertia, "inertia", 3, 3)?);
        let state = RigidState {
            position: Vector3::from(fixed::<3>(position, "position")?),
            velocity: Vector3::from(fixed::<3>(velocity, "velocity")?),
            attitude: Matrix3::from_row_slice(&crate::arrays::matrix(attitude, "attitude", 3, 3)?),
            angular_velocity: Vector3::from(fixed::<3>(angular_velocity, "angular_velocity")?),
        };
        let setpoint = setpoint_of(
            position_des,
            velocity_des,
            attitude_des,
            angular_velocity_des,
            external_force_world,
            external_torque_cog,
        )?;
        let d = self
            .inner
            .update(
                scalar(mass, "mass")?,
                &inertia,
                scalar(gravity, "gravity")?,
                &state,
                &setpoint,
                scalar(dt, "dt")?,
            )
            .map_err(|e| core_error("PoseController.update", e))?;
        Ok(wrenches_object(py, &d))
    }

    /// Clears the integrators.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// ∫ e_r dt (world frame) [m s], shape (3,).
    #[getter]
    fn position_integral(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        array1(py, self.inner.position_integral().as_slice())
    }

    /// ∫ (−e_R) dt (paper's sign, CoG frame) \[s\], shape (3,).
    #[getter]
    fn attitude_integral(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        array1(py, self.inner.attitude_integral().as_slice())
    }
}
