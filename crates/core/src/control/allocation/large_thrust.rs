//! Large-thrust avoidance (DRAGON paper, Sec. 3.6.1, eq. 75–76, Alg. 1).
//!
//! When the refined thrusts jump from the rough ones by more than Δλ, the D-term part of the
//! wrench `w − w_tr` is allocated with an SR-inverse around the rough solution:
//! `F̃ = Q̃'ᵀ (Q̃' Q̃'ᵀ + ε_sr E₆)⁻¹ (w − w_tr) + F̃_tr`. ε_sr is searched both ways from its initial
//! value (halved while the wrench error exceeds Δw and the jump stays within Δλ; doubled while
//! the jump exceeds Δλ), with a bounded number of steps. Alg. 1 as printed tests
//! `‖w − w_tr‖ > Δw`, which does not change inside the loop; we read it as the error of the
//! wrench actually produced, ‖w − Q(θ, φ)λ‖, scaled to accelerations by m_Σ and I_Σ.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::solver::{force_to_angles, geometric_blocks, RotorFreedom};
use super::{max_gap, AllocatorConfig};
use crate::math::solve_symmetric;
use crate::multilink::kinematics::Kinematics;
use crate::multilink::params::RobotParams;
use crate::multilink::wrench::achieved_wrench;
use crate::Error;

/// Result of Alg. 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargeThrustOutcome {
    /// ε_sr chosen.
    pub sr_damping: f64,
    /// ‖λ − λ_tr‖∞ of the result \[N\].
    pub thrust_gap: f64,
    /// Wrench error of the result in accelerations [m/s², rad/s²].
    pub wrench_error: f64,
}

struct Candidate<const N: usize> {
    forces: [Vector3<f64>; N],
    kin: Kinematics<N>,
    gap: f64,
    error: f64,
}

/// Runs Alg. 1 from the stage-1 geometry `kin` and forces; writes the result into `forces` and
/// the matching angles into `kin`.
pub fn limit_thrust_jump<const N: usize>(
    config: &AllocatorConfig,
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    full: &Vector6<f64>,
    truncated: &Vector6<f64>,
    stage1_forces: &[Vector3<f64>; N],
    forces: &mut [Vector3<f64>; N],
) -> Result<LargeThrustOutcome, Error> {
    let mut freedom = [RotorFreedom::Free; N];
    for (f, p) in freedom.iter_mut().zip(kin.phi.iter()) {
        *f = RotorFreedom::FixedRoll(*p);
    }
    let blocks = geometric_blocks(kin, &freedom).ok_or(Error::NumericalFailure {
        what: "large-thrust avoidance blocks",
    })?;
    let mut gram = Matrix6::zeros();
    for b in blocks.iter() {
        gram += b * b.transpose();
    }
    let d_term = full - truncated;
    let stage1_lambda = super::thrusts_of(stage1_forces);
    // The allocation updates only the geometry of its working kinematics: I_Σ (eq. 127) of
    // the stage-1 pose is computed here.
    let mut at_stage1 = *kin;
    let (phi0, theta0) = (kin.phi, kin.theta);
    at_stage1.update_gimbals(params, &phi0, &theta0)?;
    let inertia_inverse = at_stage1.inertia.try_inverse().ok_or(Error::Singular {
        what: "composite inertia I_Σ",
    })?;
    let mass = kin.total_mass;
    let base = *kin;
    let evaluate = |eps: f64| -> Result<Candidate<N>, Error> {
        let (y, _) = solve_symmetric(&(gram + Matrix6::identity() * eps), &d_term)?;
        let mut out = *stage1_forces;
        for (f, b) in out.iter_mut().zip(blocks.iter()) {
            *f += b.transpose() * y;
        }
        let mut lambda = [0.0; N];
        let mut phi = base.phi;
        let mut theta = base.theta;
        for i in 0..N {
            if let (Some(f), Some(fr), Some(l), Some(p), Some(t)) = (
                out.get(i),
                freedom.get(i),
                lambda.get_mut(i),
                phi.get_mut(i),
                theta.get_mut(i),
            ) {
                let (a, b, c) = force_to_angles(f, *fr);
                *l = a;
                *p = b;
                *t = c;
            }
        }
        let mut k = base;
        k.update_gimbal_geometry(params, &phi, &theta)?;
        let e = full - achieved_wrench(&k, &lambda);
        let ef = e.fixed_rows::<3>(0) / mass;
        let et = inertia_inverse * e.fixed_rows::<3>(3);
        Ok(Candidate {
            forces: out,
            kin: k,
            gap: max_gap(&lambda, &stage1_lambda),
            error: crate::math::sqrt(ef.norm_squared() + et.norm_squared()),
        })
    };
    let delta_lambda = config.thrust_gap_threshold;
    let delta_w = config.wrench_error_threshold;
    let mut eps = config.sr_initial.max(1e-12);
    let mut best = evaluate(eps)?;
    if best.gap > delta_lambda {
        for _ in 0..config.sr_max_steps {
            eps *= 2.0;
            best = evaluate(eps)?;
            if best.gap <= delta_lambda {
                break;
            }
        }
    } else {
        for _ in 0..config.sr_max_steps {
            if best.error <= delta_w {
                break;
            }
            let trial = evaluate(eps * 0.5)?;
            if trial.gap > delta_lambda {
                break;
            }
            eps *= 0.5;
            best = trial;
        }
    }
    *forces = best.forces;
    *kin = best.kin;
    Ok(LargeThrustOutcome {
        sr_damping: eps,
        thrust_gap: best.gap,
        wrench_error: best.error,
    })
}
