//! Allocation (eq. 31–32, 45–76) and feasibility (eq. 5–10, 77–81): the `Allocation` and
//! `Feasibility` classes and the per-link-count routines behind `Robot.allocate` and
//! `Robot.feasibility`.

use aerolink_core::control::allocation::{
    AllocationMethod, AllocationReport, AllocationRequest, Allocator, AllocatorConfig, Command,
};
use aerolink_core::multilink::feasibility::{
    f_min, f_min_fixed_phi_with_up, tau_min, tau_min_fixed_phi,
};
use aerolink_core::multilink::RobotModel;
use aerolink_core::Error as CoreError;
use nalgebra::{Matrix3, Vector3, Vector6};
use numpy::PyArray1;
use pyo3::prelude::*;

use super::core_error;
use super::kinematics::joints_of;
use crate::arrays::{array1, choice, fixed, fixed_or, mat3_or};

/// Result of an allocation: thrusts λ and gimbal angles φ, θ (eq. 31–32 or 45–76) with the
/// allocator's diagnostics.
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Allocation {
    /// Thrusts λ \[N\], shape (N,) (`lambda` is a Python keyword).
    pub lambda_: Py<PyArray1<f64>>,
    /// Gimbal roll angles φ \[rad\], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch angles θ \[rad\], shape (N,).
    pub theta: Py<PyArray1<f64>>,
    /// ‖w − Q(θ, φ) λ‖ on the full wrench [N, N m].
    pub residual: f64,
    /// Stage-1 residual on the truncated wrench.
    pub truncated_residual: f64,
    /// KKT residual of stage 1 (eq. 45).
    pub kkt_residual: f64,
    /// Iterations of all stages.
    pub iterations: usize,
    /// `converged`, `saturated`, `large_thrust_avoidance` or `not_converged`.
    pub status: String,
    /// Singularity avoidance (eq. 82–89) was active.
    pub singularity_avoidance: bool,
    /// Applied roll offset Δφ \[rad\] (eq. 86).
    pub roll_offset: f64,
    /// τ'_min(φ) with φ fixed (eq. 81) \[m\].
    pub tau_min_fixed_phi: f64,
    /// f'_min(φ) with φ fixed (eq. 80) [N per N].
    pub f_min_fixed_phi: f64,
    /// ε_sr of Alg. 1 when it ran.
    pub sr_damping: Option<f64>,
}

/// Guaranteed minimum control force and torque (eq. 5–10) and with φ fixed (eq. 77–81).
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Feasibility {
    /// f_min at the hover allocation [N per N] (eq. 7).
    pub f_min: f64,
    /// τ_min at the hover allocation \[m\] (eq. 9).
    pub tau_min: f64,
    /// f'_min(φ) with φ fixed, along "up" (eq. 80).
    pub f_min_fixed_phi: f64,
    /// τ'_min(φ) with φ fixed (eq. 81) \[m\].
    pub tau_min_fixed_phi: f64,
    /// The φ used \[rad\], shape (N,).
    pub phi: Py<PyArray1<f64>>,
}

fn method_of(name: &str) -> PyResult<AllocationMethod> {
    Ok(
        match choice(name, "method", &["two-stage", "paper", "conventional"])? {
            "paper" => AllocationMethod::Paper,
            "conventional" => AllocationMethod::Conventional,
            _ => AllocationMethod::TwoStage,
        },
    )
}

fn allocation_object<const N: usize>(
    py: Python<'_>,
    command: &Command<N>,
    report: &AllocationReport,
) -> Allocation {
    Allocation {
        lambda_: array1(py, &command.lambda),
        phi: array1(py, &command.phi),
        theta: array1(py, &command.theta),
        residual: report.residual,
        truncated_residual: report.truncated_residual,
        kkt_residual: report.stage1.kkt_residual,
        iterations: report.iterations,
        status: report.status.as_str().to_string(),
        singularity_avoidance: report.singularity_avoidance,
        roll_offset: report.roll_offset,
        // Computed: `allocate_n` turns `report_fixed_phi_feasibility` on.
        tau_min_fixed_phi: report.tau_min_fixed_phi.unwrap_or(f64::NAN),
        f_min_fixed_phi: report.f_min_fixed_phi.unwrap_or(f64::NAN),
        sr_damping: report.sr_damping,
    }
}

fn wrench6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector6<f64>> {
    Ok(Vector6::from_column_slice(&fixed::<6>(obj, name)?))
}

/// One allocation from the gimbal angles `phi0`, `theta0` (the CLI's `dragon allocate`).
#[allow(clippy::too_many_arguments)] // reason: mirrors the Python keyword arguments one to one
pub(super) fn allocate_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    wrench: &Bound<'_, PyAny>,
    method: &str,
    truncated: Option<&Bound<'_, PyAny>>,
    singularity_avoidance: bool,
    large_thrust_avoidance: bool,
    phi0: Option<&Bound<'_, PyAny>>,
    theta0: Option<&Bound<'_, PyAny>>,
) -> PyResult<Allocation> {
    let q = joints_of(model, q, true)?;
    let full = wrench6(wrench, "wrench")?;
    let truncated = match truncated {
        Some(t) if !t.is_none() => wrench6(t, "truncated")?,
        _ => full,
    };
    let phi0 = fixed_or::<N>(phi0, "phi0", [0.0; N])?;
    let theta0 = fixed_or::<N>(theta0, "theta0", [0.0; N])?;
    let config = AllocatorConfig {
        method: method_of(method)?,
        singularity_avoidance,
        large_thrust_avoidance,
        // A single allocation: the singularity-avoidance offset is applied at once.
        roll_offset_rate: f64::INFINITY,
        // The result carries τ'_min and f'_min of the command.
        report_fixed_phi_feasibility: true,
        ..AllocatorConfig::default()
    };
    let mut request = AllocationRequest::wrench(full);
    request.truncated = truncated;
    let (command, report) = py
        .detach(|| -> Result<_, CoreError> {
            let kin = model.kinematics(&q, &phi0, &theta0)?;
            let mut allocator = Allocator::new(config);
            let mut command = Command::default();
            let report = allocator.allocate(model, &kin, &request, &mut command)?;
            Ok((command, report))
        })
        .map_err(|e| core_error("allocate", e))?;
    Ok(allocation_object(py, &command, &report))
}

pub(super) fn feasibility_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    phi: Option<&Bound<'_, PyAny>>,
    attitude: Option<&Bound<'_, PyAny>>,
) -> PyResult<Feasibility> {
    let q = joints_of(model, q, true)?;
    let attitude = mat3_or(attitude, "attitude", Matrix3::identity())?;
    let phi_given = match phi {
        Some(p) if !p.is_none() => Some(fixed::<N>(p, "phi")?),
        _ => None,
    };
    let request = AllocationRequest::wrench(model.gravity_wrench(&attitude));
    let kin0 = model
        .kinematics(&q, &[0.0; N], &[0.0; N])
        .map_err(|e| core_error("feasibility: kinematics", e))?;
    let mut allocator = Allocator::new(AllocatorConfig {
        roll_offset_rate: f64::INFINITY,
        ..AllocatorConfig::default()
    });
    let mut command = Command::default();
    allocator
        .allocate(model, &kin0, &request, &mut command)
        .map_err(|e| core_error("feasibility: hover allocation", e))?;
    let hover_kin = model
        .kinematics(&q, &command.phi, &command.theta)
        .map_err(|e| core_error("feasibility: kinematics at the hover allocation", e))?;
    let phi = phi_given.unwrap_or(command.phi);
    let kin = model
        .kinematics(&q, &phi, &command.theta)
        .map_err(|e| core_error("phi", e))?;
    let up = attitude.transpose() * Vector3::z();
    Ok(Feasibility {
        f_min: f_min(&hover_kin),
        tau_min: tau_min(&hover_kin),
        f_min_fixed_phi: f_min_fixed_phi_with_up(&kin, &up)
            .map_err(|e| core_error("feasibility", e))?,
        tau_min_fixed_phi: tau_min_fixed_phi(&kin),
        phi: array1(py, &phi),
    })
}
