//! Does the conventional method oscillate in a pose? (DRAGON paper, Sec. 3.1.3, eq. 33–39,
//! App. D eq. 155–157.)
//!
//! β, "the nonlinear map from torque to vectoring angle" of eq. 35, is estimated for the pose by
//! central differences of the conventional allocation: `β_{i,a} = ∂φ_i/∂τ_a` at the hover
//! wrench. The reaction of the roll inertias on body axis a is `Σ_i γ_{i,a} I_φ φ̈_i` with
//! `γ_{i,a}` the component of roll axis i along a (eq. 155), so the coupling that enters eq. 39
//! for axis a is `c_a = Σ_i γ_{i,a} β_{i,a}` (eq. 157). Eq. 39's β is per unit of the
//! controller's output, an angular acceleration (eq. 26: τ = I_Σ · K e), i.e. `c_a I_Σ,aa`, so
//! `k'_a = k_φp k_τd (c_a I_Σ,aa) I_φ / I_Σ,aa = k_φp k_τd c_a I_φ` (the coefficient of s⁴ of the
//! conventional attitude loop with the servo). The conventional method's G(s) (eq. 38) loses stability
//! when `k_φd − k'_a ≤ 0`; the proposed method feeds φ from the truncated wrench, which has no
//! D term, so k' = 0 for it (Sec. 3.2) and only its attitude loop D(s) of eq. 163 is checked.

use nalgebra::{Matrix3, Vector6};

use super::allocation::{AllocationMethod, AllocationRequest, Allocator, AllocatorConfig, Command};
use super::pose::PoseGains;
use crate::multilink::{JointAngles, RobotModel};
use crate::stability::{analyse, critical_roll_inertia, GainSet, StabilityReport};
use crate::Error;

/// Torque step used for the central differences of β [N m].
pub const BETA_TORQUE_STEP: f64 = 0.05;

/// One body axis of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisOscillation {
    /// c_a = Σ γ_{i,a} β_{i,a} [rad/(N m)] (eq. 157).
    pub coupling: f64,
    /// I_Σ,aa [kg m²].
    pub inertia: f64,
    /// The App. C–D report for the conventional method (k' from `coupling`).
    pub report: StabilityReport,
    /// I_φ at which the conventional G(s) becomes unstable for this axis [kg m²].
    pub critical_roll_inertia: f64,
}

/// The analysis of a pose: per CoG axis (x, y, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillationReport<const N: usize> {
    /// ∂φ_i/∂τ_a [rad/(N m)], rotor i, axis a.
    pub beta: [[f64; 3]; N],
    /// Per axis.
    pub axes: [AxisOscillation; 3],
    /// I_φ used [kg m²].
    pub roll_inertia: f64,
    /// Whether the conventional method's actuator loop G(s) is unstable on some axis.
    pub conventional_oscillates: bool,
    /// Whether the proposed method's loops (eq. 147, 163) are all stable.
    pub proposed_stable: bool,
}

/// Estimates β for the pose (q, attitude `{W}R_{CoG}`) and checks eq. 38/137/147/163 with the
/// servo gains `k_phi_p`, `k_phi_d`, the pose gains and the roll inertia `i_phi`.
pub fn analyse_pose<const N: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
    attitude: &Matrix3<f64>,
    gains: &PoseGains,
    k_phi_p: f64,
    k_phi_d: f64,
    i_phi: f64,
) -> Result<OscillationReport<N>, Error> {
    crate::error::check_finite("[k_phi_p, k_phi_d, I_phi]", &[k_phi_p, k_phi_d, i_phi])?;
    let kin = model.kinematics(q, &[0.0; N], &[0.0; N])?;
    let hover = model.gravity_wrench(attitude);
    let config = AllocatorConfig {
        method: AllocationMethod::Conventional,
        ..AllocatorConfig::default()
    };
    let allocate = |w: Vector6<f64>| -> Result<Command<N>, Error> {
        let mut allocator = Allocator::new(config);
        let mut command = Command::default();
        allocator.allocate(model, &kin, &AllocationRequest::wrench(w), &mut command)?;
        Ok(command)
    };
    let base = allocate(hover)?;
    let base_kin = model.kinematics(q, &base.phi, &base.theta)?;
    let mut beta = [[0.0; 3]; N];
    let mut axes_out = [None; 3];
    let position = [gains.kf_p.x, gains.kf_i.x, gains.kf_d.x];
    for a in 0..3 {
        let mut plus = hover;
        let mut minus = hover;
        if let (Some(p), Some(m)) = (plus.get_mut(3 + a), minus.get_mut(3 + a)) {
            *p += BETA_TORQUE_STEP;
            *m -= BETA_TORQUE_STEP;
        }
        let cp = allocate(plus)?;
        let cm = allocate(minus)?;
        let mut coupling = 0.0;
        for i in 0..N {
            let (Some(pp), Some(pm), Some(axis), Some(row)) = (
                cp.phi.get(i),
                cm.phi.get(i),
                base_kin.roll_axes.get(i),
                beta.get_mut(i),
            ) else {
                continue;
            };
            let b = (pp - pm) / (2.0 * BETA_TORQUE_STEP);
            if let Some(slot) = row.get_mut(a) {
                *slot = b;
            }
            coupling += axis.get(a).copied().unwrap_or(0.0) * b;
        }
        let inertia = base_kin.inertia.get((a, a)).copied().unwrap_or(0.0);
        let (kp, ki, kd) = (
            gains.ktau_p.get(a).copied().unwrap_or(0.0),
            gains.ktau_i.get(a).copied().unwrap_or(0.0),
            gains.ktau_d.get(a).copied().unwrap_or(0.0),
        );
        let set = GainSet {
            k_phi_p,
            k_phi_d,
            k_f_p: position[0],
            k_f_i: position[1],
            k_f_d: position[2],
            k_tau_p: kp,
            k_tau_i: ki,
            k_tau_d: kd,
        };
        // Eq. 39's β is per unit of the attitude controller's output, an angular acceleration
        // (eq. 26: τ = I_Σ · K e), so β_39 = c_a I_Σ,aa and k' = k_φp k_τd c_a I_φ: the I_Σ of
        // the command cancels eq. 33's 1/I_Σ (docs: Fidelity, item 6).
        let beta_per_acceleration = coupling * inertia;
        let report = analyse(
            &set,
            beta_per_acceleration,
            i_phi,
            inertia,
            coupling * i_phi,
        )?;
        let critical = critical_roll_inertia(&set, beta_per_acceleration, inertia)?;
        if let Some(slot) = axes_out.get_mut(a) {
            *slot = Some(AxisOscillation {
                coupling,
                inertia,
                report,
                critical_roll_inertia: critical,
            });
        }
    }
    let [Some(x), Some(y), Some(z)] = axes_out else {
        return Err(Error::NumericalFailure {
            what: "oscillation analysis",
        });
    };
    let axes = [x, y, z];
    Ok(OscillationReport {
        beta,
        axes,
        roll_inertia: i_phi,
        conventional_oscillates: axes.iter().any(|a| !a.report.conventional_actuator_stable),
        proposed_stable: axes
            .iter()
            .all(|a| a.report.proposed_position_stable && a.report.proposed_attitude_stable),
    })
}
