//! The working memory of one minimum-norm solve: the per-rotor blocks A_i, the 6×6 normal
//! matrix `A Aᵀ` of DRAGON (50) and its factors, and for fewer than six free coordinates the
//! reduced normal equations.

use nalgebra::{Matrix6, Matrix6x3, Vector3, Vector6};

use super::Dof;
use crate::math::{SmallLdl, SymmetricFactor};
use crate::Error;

/// The Gram matrix `A Aᵀ = Σ_i A_i A_iᵀ` of per-rotor blocks (the 6×6 normal matrix of the
/// minimum-norm problem, DRAGON (50)), written into `gram`.
/// Only the upper triangle is formed and mirrored: each entry is the same sum, in the same
/// order, as in `Σ_i A_i A_iᵀ`.
fn gram_into<const N: usize>(blocks: &[Matrix6x3<f64>; N], gram: &mut Matrix6<f64>) {
    // Column-major storage: `g[c][r]` is entry (r, c).
    let g = &mut gram.data.0;
    *g = [[0.0; 6]; 6];
    for b in blocks.iter() {
        let [g0, g1, g2, g3, g4, g5] = &mut *g;
        let columns = &b.data.0;
        gram_column::<0>(columns, g0);
        gram_column::<1>(columns, g1);
        gram_column::<2>(columns, g2);
        gram_column::<3>(columns, g3);
        gram_column::<4>(columns, g4);
        gram_column::<5>(columns, g5);
    }
    // Entry (r, c) below the diagonal is entry (c, r): g[c][r] = g[r][c], in place.
    for c in 0..6 {
        for r in c + 1..6 {
            let upper = g.get(r).and_then(|column| column.get(c)).copied();
            if let (Some(v), Some(slot)) =
                (upper, g.get_mut(c).and_then(|column| column.get_mut(r)))
            {
                *slot = v;
            }
        }
    }
}

/// Entries (r, C), r ≤ C, of one block's `A_i A_iᵀ` added into column C of the Gram matrix:
/// row r of the block times row C (`x₀y₀ + x₁y₁ + x₂y₂`). `C` is a constant, so the loop unrolls.
#[inline(always)]
fn gram_column<const C: usize>(block_columns: &[[f64; 6]; 3], out: &mut [f64; 6]) {
    let [c0, c1, c2] = block_columns;
    let (Some(y0), Some(y1), Some(y2)) = (c0.get(C), c1.get(C), c2.get(C)) else {
        return;
    };
    for (((slot, x0), x1), x2) in out
        .iter_mut()
        .zip(c0.iter())
        .zip(c1.iter())
        .zip(c2.iter())
        .take(C + 1)
    {
        *slot += x0 * y0 + x1 * y1 + x2 * y2;
    }
}

/// Working memory of one solve, allocated once on the stack and reused by every iteration:
/// the blocks A_i, the Gram matrix's factors (so that no iteration copies them), and for
/// a solve with fewer than six free coordinates the reduced normal matrix.
pub(super) struct Workspace<const N: usize> {
    pub(super) blocks: [Matrix6x3<f64>; N],
    pub(super) factor: SymmetricFactor,
    /// Free coordinates of the solve: 3 per free rotor, 2 per rotor with φ fixed.
    pub(super) coordinates: usize,
    /// Only for fewer than six free coordinates (so that the usual solve does not initialise
    /// it): the reduced normal equations.
    pub(super) reduced_system: Option<ReducedSystem>,
    /// Whether the last [`Self::factorise`] factorised the reduced system.
    pub(super) reduced: bool,
}

/// The columns `A_i E_i` of the map from the free coordinates to the wrench (E_i: the rotor's
/// free directions in its link frame) and the `L D Lᵀ` of their normal matrix.
pub(super) struct ReducedSystem {
    pub(super) columns: [Vector6<f64>; 6],
    factor: SmallLdl,
}

/// The free directions of a rotor in its link frame: x, y, z when free; the roll plane's x
/// and z, `(1, 0, 0)` and `(0, −sin φ, cos φ)`, when φ is fixed (eq. 66–67); none when off.
fn free_directions(dof: &Dof) -> ([Vector3<f64>; 3], usize) {
    match *dof {
        Dof::Free => ([Vector3::x(), Vector3::y(), Vector3::z()], 3),
        Dof::FixedRoll { sin, cos, .. } => (
            [Vector3::x(), Vector3::new(0.0, -sin, cos), Vector3::zeros()],
            2,
        ),
        Dof::Off => ([Vector3::zeros(); 3], 0),
    }
}

/// The number of free coordinates of a rotor (the count of [`free_directions`]).
fn coordinate_count(dof: &Dof) -> usize {
    match dof {
        Dof::Free => 3,
        Dof::FixedRoll { .. } => 2,
        Dof::Off => 0,
    }
}

impl<const N: usize> Workspace<N> {
    pub(super) fn new(freedom: &[Dof; N]) -> Self {
        Self::with_blocks(freedom, [Matrix6x3::zeros(); N])
    }

    /// [`Self::new`] holding `blocks` (built in place by the caller: no zeroed array first).
    #[inline(always)] // No copy of the blocks: fewer Cortex-M7 instructions (docs/src/firmware.md).
    pub(super) fn with_blocks(freedom: &[Dof; N], blocks: [Matrix6x3<f64>; N]) -> Self {
        let coordinates = freedom.iter().map(coordinate_count).sum();
        let mut work = Self {
            blocks,
            factor: SymmetricFactor::empty(),
            coordinates,
            reduced_system: None,
            reduced: false,
        };
        if coordinates < 6 {
            work.reduced_system = Some(ReducedSystem {
                columns: [Vector6::zeros(); 6],
                factor: SmallLdl::empty(),
            });
        }
        work
    }

    /// Factorises the normal equations of `self.blocks`. With six or more free coordinates:
    /// the Gram matrix `A Aᵀ` (6×6). With fewer (e.g. two rotors with φ fixed: the 6-D
    /// wrench cannot be met, stage 2 is a least-squares problem), `A Aᵀ` is singular by
    /// construction; then the `m × m` normal matrix `(A E)ᵀ (A E)` of the m free coordinates
    /// is factorised instead, which gives the same minimum-norm least-squares step
    /// `Aᵀ (A Aᵀ)⁺ = E (A E)⁺` without an eigendecomposition. If that matrix is singular too,
    /// the 6×6 path (eigenvalue pseudo-inverse) is taken.
    #[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
    pub(super) fn factorise(&mut self, freedom: &[Dof; N]) -> Result<(), Error> {
        self.reduced = self.reduced_system.is_some() && self.factorise_reduced(freedom);
        if self.reduced {
            return Ok(());
        }
        // Formed here, not kept: only its factors are used afterwards (and `gram_into` sets
        // every entry, so a workspace field would be zeroed for nothing in every solve).
        let mut gram = Matrix6::zeros();
        gram_into(&self.blocks, &mut gram);
        self.factor.factorise(&gram)
    }

    /// The reduced normal equations of [`Self::factorise`]; `false` when there are none or
    /// they do not factorise. Kept out of line: the usual solve (six or more coordinates)
    /// never runs it.
    #[inline(never)]
    fn factorise_reduced(&mut self, freedom: &[Dof; N]) -> bool {
        let Some(system) = self.reduced_system.as_mut() else {
            return false;
        };
        let mut k = 0;
        for (b, dof) in self.blocks.iter().zip(freedom.iter()) {
            let (directions, count) = free_directions(dof);
            for e in directions.iter().take(count) {
                if let Some(c) = system.columns.get_mut(k) {
                    *c = b * e;
                }
                k += 1;
            }
        }
        let mut normal = [[0.0; 6]; 6];
        for (row, ci) in normal.iter_mut().zip(system.columns.iter()).take(k) {
            for (v, cj) in row.iter_mut().zip(system.columns.iter()).take(k) {
                *v = ci.dot(cj);
            }
        }
        system.factor.factorise(&normal, k, 1e-10)
    }

    /// `out = Aᵀ (A Aᵀ)⁺ y` (the minimum-norm least-squares solution of `A x = y`) through the
    /// reduced factors; valid only when `self.reduced`.
    pub(super) fn reduced_solve(
        &self,
        freedom: &[Dof; N],
        y: &Vector6<f64>,
        out: &mut [Vector3<f64>; N],
    ) -> Result<(), Error> {
        let Some(system) = self.reduced_system.as_ref().filter(|_| self.reduced) else {
            return Err(Error::NumericalFailure {
                what: "reduced least-squares solve without factors",
            });
        };
        let mut t = [0.0; 6];
        for (ti, c) in t
            .iter_mut()
            .zip(system.columns.iter())
            .take(self.coordinates)
        {
            *ti = c.dot(y);
        }
        system.factor.solve_in_place(&mut t);
        let mut k = 0;
        for (o, dof) in out.iter_mut().zip(freedom.iter()) {
            let (directions, count) = free_directions(dof);
            *o = Vector3::zeros();
            for e in directions.iter().take(count) {
                *o += e * t.get(k).copied().unwrap_or(0.0);
                k += 1;
            }
        }
        if out.iter().all(|v| v.iter().all(|x| x.is_finite())) {
            Ok(())
        } else {
            Err(Error::NumericalFailure {
                what: "reduced least-squares solve",
            })
        }
    }
}
