//! The KKT stationarity tests that end a minimum-norm solve (eq. 45): the least-squares one
//! through a factorisation of `A Aᵀ`, and the bound with the last step's multiplier that often
//! makes that factorisation unnecessary.

use nalgebra::{Vector3, Vector6};

use super::workspace::Workspace;
use super::Dof;
use crate::Error;

/// How far above the tolerance the first bound of [`stationary_without_factorising`] may be
/// for the refined μ to be tried. Measured on the quad's Fig. 6(c) cycles (2026-12-18): the
/// refined bound met the tolerance 217 times, 216 of them with a first bound under 3 × the
/// tolerance; of 282 misses (the iterate not stationary yet), 279 started above 3 ×.
const REFINE_WITHIN: f64 = 3.0;

/// Whether the KKT test of eq. 45 (stationarity ≤ `tolerance`) holds at the current forces
/// without factorising the current `A Aᵀ`: the stationarity `‖(F − F_ref) − Aᵀμ‖ / max(‖F‖, 1)`
/// with *any* μ bounds [`kkt_residual`]'s (the least-squares μ) from above. Tried with the last
/// step's μ (the step made `F − F_ref = A_prevᵀ μ`, so this is `‖(A_prev − A)ᵀ μ‖`, small near
/// the solution), then with μ refined once through the previous factors still in `work`
/// (`μ + (A_prev A_prevᵀ)⁻¹ A d`, d the first residual) when the first bound is within
/// [`REFINE_WITHIN`] of the tolerance. Returns the bound that met the tolerance, `None` when
/// neither did (then factorise and test as before). Which μ is tried changes only the work,
/// never the decision's outcome beyond what the least-squares test would decide.
pub(super) fn stationary_without_factorising<const N: usize>(
    work: &Workspace<N>,
    forces: &[Vector3<f64>; N],
    reference: &[Vector3<f64>; N],
    mu: &Vector6<f64>,
    tolerance: f64,
) -> Result<Option<f64>, Error> {
    let mut s = 0.0;
    let mut norm_sq = 0.0;
    for ((b, f), r) in work.blocks.iter().zip(forces.iter()).zip(reference.iter()) {
        s += ((f - r) - b.transpose() * mu).norm_squared();
        norm_sq += f.norm_squared();
    }
    let scale = crate::math::sqrt(norm_sq).max(1.0);
    let bound = crate::math::sqrt(s) / scale;
    if bound <= tolerance {
        return Ok(Some(bound));
    }
    let close = bound <= REFINE_WITHIN * tolerance;
    if !close {
        return Ok(None);
    }
    // d_i = (f_i − r_i) − A_iᵀ μ once more (cheaper than keeping them in the common case).
    let mut rhs = Vector6::zeros();
    for ((b, f), r) in work.blocks.iter().zip(forces.iter()).zip(reference.iter()) {
        rhs += b * ((f - r) - b.transpose() * mu);
    }
    let (delta, _) = work.factor.solve(&rhs)?;
    let refined = mu + delta;
    let mut s = 0.0;
    for ((b, f), r) in work.blocks.iter().zip(forces.iter()).zip(reference.iter()) {
        s += ((f - r) - b.transpose() * refined).norm_squared();
    }
    let bound = crate::math::sqrt(s) / scale;
    Ok((bound <= tolerance).then_some(bound))
}

/// KKT stationarity of `min ‖F − F_ref‖²` s.t. `c(F) = w`: ‖(F − F_ref) − Aᵀμ‖ with the
/// least-squares multiplier μ, relative to max(‖F‖, 1); `work` holds the factors.
pub(super) fn kkt_residual<const N: usize>(
    work: &Workspace<N>,
    freedom: &[Dof; N],
    forces: &[Vector3<f64>; N],
    reference: &[Vector3<f64>; N],
) -> Result<f64, Error> {
    let blocks = &work.blocks;
    let mut rhs = Vector6::zeros();
    let mut norm_sq = 0.0;
    for ((b, f), r) in blocks.iter().zip(forces.iter()).zip(reference.iter()) {
        rhs += b * (f - r);
        norm_sq += f.norm_squared();
    }
    let mut s = 0.0;
    if work.reduced {
        // Aᵀμ = Aᵀ (A Aᵀ)⁺ A (F − F_ref).
        let mut projected = [Vector3::zeros(); N];
        work.reduced_solve(freedom, &rhs, &mut projected)?;
        for ((f, r), p) in forces.iter().zip(reference.iter()).zip(projected.iter()) {
            s += ((f - r) - p).norm_squared();
        }
    } else {
        let (mu, _) = work.factor.solve(&rhs)?;
        for ((b, f), r) in blocks.iter().zip(forces.iter()).zip(reference.iter()) {
            s += ((f - r) - b.transpose() * mu).norm_squared();
        }
    }
    Ok(crate::math::sqrt(s) / crate::math::sqrt(norm_sq).max(1.0))
}
