//! The per-rotor blocks `A_i` of the minimum-norm solve: the exact ones `∂c/∂f_i` at the
//! current forces (J_w of DRAGON (56)–(59) through the spherical map of (51)–(53)) and those of
//! the fixed-geometry map (DRAGON (49), or (69) for a fixed roll), with the roll-plane
//! projector of (65)–(69).

use nalgebra::{Matrix6x3, Vector3};

use super::{Dof, RotorFreedom, Thrusts};
use crate::multilink::kinematics::Kinematics;
use crate::multilink::wrench::{
    moment_force, qlambda_jacobian_columns, thrust_gradients_from, vectored_force_block,
};

/// Blocks `A_i = ∂c/∂f_i` at the current forces (6×3, link frame columns), written into
/// `blocks` (no copy of the block array; the columns of J_w, eq. 56–59, are formed per rotor).
/// `false` where the spherical map is singular.
pub(super) fn exact_blocks_into<const N: usize>(
    kin: &Kinematics<N>,
    forces: &[Vector3<f64>; N],
    thrusts: &Thrusts<N>,
    freedom: &[Dof; N],
    external_force: &Vector3<f64>,
    blocks: &mut [Matrix6x3<f64>; N],
) -> bool {
    let moment_force = moment_force(kin, &thrusts.lambda, external_force);
    for (i, slot) in blocks.iter_mut().enumerate() {
        let (Some(f), Some(&l), Some(&rho), Some(dof)) = (
            forces.get(i),
            thrusts.lambda.get(i),
            thrusts.rho.get(i),
            freedom.get(i),
        ) else {
            return false;
        };
        // The columns of −J_w: A_i = −J_w ∂(λ, φ, θ)/∂f_i without negating each entry.
        let Some((nl, np, nt)) = qlambda_jacobian_columns(kin, i, l, &moment_force) else {
            return false;
        };
        match *dof {
            Dof::Free => {
                // λ and ρ of this force as `apply` computed them (the same square roots).
                let Some((gl, gp, gt)) = thrust_gradients_from(f, l, rho) else {
                    return false;
                };
                // Column by column the sums of `nl glᵀ + np gpᵀ + nt gtᵀ`, in its order; gp's
                // first entry is 0/ρ² = +0, so column 0 has no φ term (up to the sign of a zero).
                *slot = Matrix6x3::from_columns(&[
                    nl * gl.x + nt * gt.x,
                    nl * gl.y + np * gp.y + nt * gt.y,
                    nl * gl.z + np * gp.z + nt * gt.z,
                ]);
            }
            Dof::FixedRoll { sin, cos, .. } => {
                // Roll-frame x and z of f (Rx(φ)ᵀ f), as in `force_to_angles_trig`.
                let (fr_x, fr_z) = (f.x, -sin * f.y + cos * f.z);
                let n2 = fr_x * fr_x + fr_z * fr_z;
                // ‖f‖ as `apply` computed it.
                let n = l;
                if !(n2 > 1e-18 && n > 1e-9) {
                    return false;
                }
                // Rx(φ) (fr_z, 0, −fr_x) / n2 without the products with zeros.
                let gt = Vector3::new(fr_z, sin * fr_x, -(cos * fr_x)) / n2;
                let gl = f / n;
                *slot =
                    times_roll_projector(&(nl * gl.transpose() + nt * gt.transpose()), sin, cos);
            }
            Dof::Off => *slot = Matrix6x3::zeros(),
        }
    }
    true
}

/// `x (I − a aᵀ)`, a = (0, cos φ, sin φ): a block times the projection onto a rotor's roll
/// plane (eq. 65–69), without the products with the projector's zeros (its row and column 0
/// are those of I): column 0 is x's own, columns 1 and 2 the same sums as in the full product
/// (up to the sign of a zero).
pub(super) fn times_roll_projector(x: &Matrix6x3<f64>, sin: f64, cos: f64) -> Matrix6x3<f64> {
    // Entries (1, 1), (2, 1), (1, 2), (2, 2) of I − a aᵀ as that matrix has them.
    let (p11, p21) = (1.0 - cos * cos, 0.0 - sin * cos);
    let (p12, p22) = (0.0 - cos * sin, 1.0 - sin * sin);
    let (c0, c1, c2) = (x.column(0), x.column(1), x.column(2));
    Matrix6x3::from_columns(&[c0.into_owned(), c1 * p11 + c2 * p21, c1 * p12 + c2 * p22])
}

/// Blocks of the fixed-geometry map (eq. 49, or eq. 69 written in the link frame).
pub(crate) fn geometric_blocks<const N: usize>(
    kin: &Kinematics<N>,
    freedom: &[RotorFreedom; N],
) -> Option<[Matrix6x3<f64>; N]> {
    let mut blocks = [Matrix6x3::zeros(); N];
    geometric_blocks_into(kin, &Dof::all(freedom), &mut blocks).then_some(blocks)
}

/// [`geometric_blocks`] written into `blocks`; `false` when a rotor index is out of range.
pub(super) fn geometric_blocks_into<const N: usize>(
    kin: &Kinematics<N>,
    freedom: &[Dof; N],
    blocks: &mut [Matrix6x3<f64>; N],
) -> bool {
    for (i, slot) in blocks.iter_mut().enumerate() {
        let Some(b) = geometric_block(kin, freedom, i) else {
            return false;
        };
        *slot = b;
    }
    true
}

/// Rotor `i`'s block of [`geometric_blocks`]; `None` when `i` is out of range.
#[inline(always)] // Inlined into the solve's start: fewer Cortex-M7 instructions (docs/src/firmware.md).
pub(super) fn geometric_block<const N: usize>(
    kin: &Kinematics<N>,
    freedom: &[Dof; N],
    i: usize,
) -> Option<Matrix6x3<f64>> {
    let (b, dof) = (vectored_force_block(kin, i)?, freedom.get(i)?);
    Some(match *dof {
        Dof::Free => b,
        Dof::FixedRoll { sin, cos, .. } => times_roll_projector(&b, sin, cos),
        Dof::Off => Matrix6x3::zeros(),
    })
}
