//! The ground arm's motion: the rvm-arm-motion root trajectory (minimum jerk) and its inverse kinematics.

use super::*;

/// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1].
pub(super) fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

/// End of the last arm move of rvm-arm-motion \[s\].
pub const ARM_MOTION_LAST_END: f64 = 15.2;

/// End-effector height offset of the arm-motion scenario at time t \[m\].
pub(super) fn arm_motion_offset(t: f64) -> f64 {
    // (start, duration, displacement)
    const MOVES: [(f64, f64, f64); 4] = [
        (2.0, 1.2, 0.15),
        (6.0, 1.2, -0.3),
        (10.0, 1.2, 0.3),
        (14.0, 1.2, -0.15),
    ];
    MOVES
        .iter()
        .map(|(s, d, a)| a * min_jerk((t - s) / d))
        .sum()
}

/// The arm's reference (q, q̇, q̈) at time t by inverse kinematics of the end-effector
/// trajectory (central differences for the rates).
pub(super) fn arm_reference(
    arm: &PlanarArmParams,
    base: &Vector2<f64>,
    ee0: &Vector2<f64>,
    scenario: RvmScenario,
    t: f64,
    q0: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let ik = |t: f64| {
        let dz = if scenario == RvmScenario::ArmMotion {
            arm_motion_offset(t)
        } else {
            0.0
        };
        arm.inverse(base, &(ee0 + Vector2::new(0.0, dz)), 0.0)
            .unwrap_or_else(|| q0.to_vec())
    };
    let h = 1e-3;
    let (qm, q, qp) = (ik(t - h), ik(t), ik(t + h));
    let qd = qp
        .iter()
        .zip(qm.iter())
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect();
    let qdd = qp
        .iter()
        .zip(q.iter().zip(qm.iter()))
        .map(|(a, (b, c))| (a - 2.0 * b + c) / (h * h))
        .collect();
    (q, qd, qdd)
}
