//! The paper's literal iterations (eq. 60–61 for stage 1, eq. 62–63 for stage 2): Newton steps
//! of minimum norm in (λ, φ, θ) — or (λ, θ) with φ fixed — that stop at the first point where
//! ‖ε‖ is below the tolerance, which is *feasible* but not the minimum of eq. 45.
//!
//! Sign: with J_w = ∂ε/∂x (eq. 55–59, J_w/λ = −Q) the step that drives ε to zero is
//! `δx = −J_w^# ε`; eq. 60 as printed has `+J_w^# ε`, which would double ε to first order.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::solver::{SolveInfo, SolveSettings};
use crate::math::solve_symmetric;
use crate::multilink::kinematics::Kinematics;
use crate::multilink::params::RobotParams;
use crate::multilink::wrench::{achieved_wrench, stack, wrench_jacobian};
use crate::Error;

/// Runs the literal Newton iteration from the angles in `kin` and thrusts `lambda`.
/// `vary_roll = false` keeps φ fixed (eq. 62–64).
#[allow(clippy::too_many_arguments)]
pub fn literal_newton<const N: usize>(
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
    lambda: &mut [f64; N],
    vary_roll: bool,
    settings: &SolveSettings,
) -> Result<SolveInfo, Error> {
    let mut info = SolveInfo {
        iterations: 0,
        residual: f64::INFINITY,
        kkt_residual: f64::NAN,
        converged: false,
        rank_deficient: false,
    };
    loop {
        let shift = kin.cog_rotation_in_root.transpose() * (kin.cog_in_root - cog_reference);
        let w = target + stack(&Vector3::zeros(), &shift.cross(external_force));
        let epsilon = w - achieved_wrench(kin, lambda);
        info.residual = crate::math::norm(&epsilon);
        if info.residual <= settings.residual_tolerance {
            info.converged = true;
            break;
        }
        if info.iterations >= settings.max_iterations {
            break;
        }
        let jac = wrench_jacobian(kin, lambda, external_force);
        let mut gram = Matrix6::zeros();
        for i in 0..N {
            if let (Some(a), Some(b), Some(c)) =
                (jac.d_lambda.get(i), jac.d_phi.get(i), jac.d_theta.get(i))
            {
                gram += a * a.transpose() + c * c.transpose();
                if vary_roll {
                    gram += b * b.transpose();
                }
            }
        }
        let (mu, full_rank) = solve_symmetric(&gram, &epsilon)?;
        info.rank_deficient |= !full_rank;
        let mut phi = kin.phi;
        let mut theta = kin.theta;
        for i in 0..N {
            if let (Some(a), Some(b), Some(c), Some(l), Some(p), Some(t)) = (
                jac.d_lambda.get(i),
                jac.d_phi.get(i),
                jac.d_theta.get(i),
                lambda.get_mut(i),
                phi.get_mut(i),
                theta.get_mut(i),
            ) {
                // δx = −J_wᵀ (J_w J_wᵀ)⁻¹ ε.
                *l -= a.dot(&mu);
                *t -= c.dot(&mu);
                if vary_roll {
                    *p -= b.dot(&mu);
                }
            }
        }
        kin.update_gimbal_geometry(params, &phi, &theta)?;
        info.iterations += 1;
    }
    Ok(info)
}

/// Vectored forces `{L_i}f_i` of the thrusts and angles in `kin` (eq. 1 in link frames).
pub fn forces_of<const N: usize>(kin: &Kinematics<N>, lambda: &[f64; N]) -> [Vector3<f64>; N] {
    let mut out = [Vector3::zeros(); N];
    for (i, slot) in out.iter_mut().enumerate() {
        if let (Some(l), Some(p), Some(t)) = (lambda.get(i), kin.phi.get(i), kin.theta.get(i)) {
            *slot = crate::multilink::wrench::thrust_to_vectored_force(*l, *p, *t);
        }
    }
    out
}
