//! The JSON outputs of `aerolink dragon …` (`--json`): one plain struct per command, serialized
//! with serde.

use aerolink::analysis::contact::SolveReport;
use aerolink::core::control::allocation::{AllocationReport, Command};
use serde::Serialize;

/// `dragon allocate --json`, and the allocation part of `dragon hover --json`: the command
/// λ, φ, θ (DRAGON (45)–(60)) and the allocator's report.
#[derive(Serialize)]
pub(super) struct AllocationOutput {
    pub(super) lambda: Vec<f64>,
    pub(super) phi: Vec<f64>,
    pub(super) theta: Vec<f64>,
    pub(super) residual: f64,
    pub(super) truncated_residual: f64,
    pub(super) kkt_residual: f64,
    pub(super) iterations: usize,
    pub(super) status: &'static str,
    pub(super) singularity_avoidance: bool,
    pub(super) roll_offset: f64,
    pub(super) sr_damping: Option<f64>,
    pub(super) tau_min_fixed_phi: Option<f64>,
}

impl AllocationOutput {
    pub(super) fn new<const N: usize>(command: &Command<N>, report: &AllocationReport) -> Self {
        Self {
            lambda: command.lambda.to_vec(),
            phi: command.phi.to_vec(),
            theta: command.theta.to_vec(),
            residual: report.residual,
            truncated_residual: report.truncated_residual,
            kkt_residual: report.stage1.kkt_residual,
            iterations: report.iterations,
            status: report.status.as_str(),
            singularity_avoidance: report.singularity_avoidance,
            roll_offset: report.roll_offset,
            sr_damping: report.sr_damping,
            tau_min_fixed_phi: report.tau_min_fixed_phi,
        }
    }
}

/// `dragon hover --json`: the hover allocation with the feasibility margins at the command
/// (DRAGON (77)–(81)) and the mass properties.
#[derive(Serialize)]
pub(super) struct HoverOutput {
    #[serde(flatten)]
    pub(super) allocation: AllocationOutput,
    pub(super) f_min: f64,
    pub(super) tau_min: f64,
    pub(super) f_min_fixed_phi: f64,
    pub(super) total_mass: f64,
    pub(super) cog_in_root: [f64; 3],
}

/// `dragon feasibility --json` (DRAGON (77)–(81), (86)).
#[derive(Serialize)]
pub(super) struct FeasibilityOutput {
    pub(super) f_min: f64,
    pub(super) tau_min: f64,
    pub(super) f_min_fixed_phi: f64,
    pub(super) tau_min_fixed_phi: f64,
    pub(super) phi: Vec<f64>,
}

/// One cell of `dragon oscillation --map --json`.
#[derive(Serialize)]
pub(super) struct OscillationCell {
    pub(super) omega_n: f64,
    pub(super) zeta: f64,
    pub(super) servo_kp: f64,
    pub(super) servo_kd: f64,
    pub(super) roll_inertia: f64,
    pub(super) min_margin: f64,
    pub(super) conventional_oscillates: bool,
    pub(super) proposed_stable: bool,
}

/// `dragon oscillation --map --json`.
#[derive(Serialize)]
pub(super) struct OscillationMap {
    pub(super) map: Vec<OscillationCell>,
}

/// One body axis of `dragon oscillation --json` (DRAGON (38)–(39), (157)).
#[derive(Serialize)]
pub(super) struct OscillationAxisOutput {
    pub(super) axis: &'static str,
    pub(super) coupling_c: f64,
    pub(super) inertia: f64,
    pub(super) k_prime: f64,
    pub(super) margin: f64,
    pub(super) conventional_actuator_stable: bool,
    pub(super) proposed_attitude_stable: bool,
    /// I_φ at which the conventional loop turns unstable (eq. 157); `"inf"` when it is stable
    /// at every I_φ.
    #[serde(serialize_with = "super::output::number_or_text")]
    pub(super) critical_roll_inertia: f64,
}

/// `dragon oscillation --json` (DRAGON Sec. 3.1.3, App. C–D).
#[derive(Serialize)]
pub(super) struct OscillationOutput {
    pub(super) beta: Vec<[f64; 3]>,
    pub(super) roll_inertia: f64,
    pub(super) servo_kp: f64,
    pub(super) servo_kd: f64,
    pub(super) axes: Vec<OscillationAxisOutput>,
    pub(super) conventional_oscillates: bool,
    pub(super) proposed_stable: bool,
}

/// `dragon max-contact-force --json` (DRAGON (90)–(97)).
#[derive(Serialize)]
pub(super) struct MaxContactOutput<'a> {
    pub(super) f_c: f64,
    pub(super) f_c_joint_only: f64,
    pub(super) tau_q: &'a [f64],
    pub(super) tau_q_joint_only: &'a [f64],
    pub(super) f_in: Vec<[f64; 3]>,
    pub(super) status: &'a str,
    pub(super) primal_residual: f64,
    pub(super) dual_residual: f64,
    pub(super) gap: f64,
    pub(super) solver: &'a SolveReport,
    pub(super) solver_joint_only: &'a SolveReport,
    pub(super) contact_points: Vec<[f64; 3]>,
    pub(super) contact_normal: [f64; 3],
    pub(super) contact_tip_offset: f64,
    pub(super) width: f64,
    pub(super) contact_joint_torque_per_newton: &'a [f64],
}
