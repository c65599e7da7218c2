//! Modal state space of the flexible bar (RVM paper, eq. 9–10), controllability (eq. 11,
//! Theorem 1) and the approximate controllability gramian of Theorem 2.
//!
//! Two state coordinates are used and every output says which:
//! * the *state* `x = [δ̇_1 … δ̇_m, δ_1 … δ_m]` of eq. (10), with A = [[−D, −K̄], [I, 0]];
//! * the *energy-scaled* state `z = [δ̇; Ω δ]` (Ω = diag ω_i), in which Theorem 2 is written,
//!   with A = [[−D, −Ω], [Ω, 0]]. Both share B = [b_δm; 0].
//!
//! The damping D = diag(2 ζ_i ω_i) is the modal damping added in Sec. IV-C.

use nalgebra::{SMatrix, SVector};

use super::modes::ModalBeam;
use super::params::Damping;
use crate::math::libm_sincos;
use crate::Error;

/// Relative size below which Σ_j φ_i(l_j)² counts as zero (module at a node), relative to the
/// φ² scale 1 / (ρA l_f + Σ m) of a mass-normalised mode.
pub const NODE_TOLERANCE: f64 = 1e-16;
/// |cos θ_t| below which a thrust direction counts as along the bar.
pub const TILT_TOLERANCE: f64 = 1e-12;
/// Relative frequency gap below which two modes count as equal.
pub const FREQUENCY_TOLERANCE: f64 = 1e-9;
/// Relative residual below which a Krylov direction counts as dependent in the rank test.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// The three sufficient conditions of Theorem 1, reported one by one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theorem1Conditions {
    /// Placing condition: Σ_j φ_i(l_j)² ≠ 0 for every mode i.
    pub placing: bool,
    /// Tilting condition: cos θ_{t,j}^L ≠ 0 for every module j.
    pub tilting: bool,
    /// Mode independency condition: ω_i ≠ ω_j for i ≠ j.
    pub mode_independency: bool,
}

impl Theorem1Conditions {
    /// All three hold (then the system is controllable).
    pub fn all(&self) -> bool {
        self.placing && self.tilting && self.mode_independency
    }
}

/// Theorem 2's approximate (block-diagonal) controllability gramian, eq. (15): only its
/// diagonal is non-zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem2Gramian<const S: usize> {
    /// Diagonal in the state x = [δ̇; δ]: β_ii / (4 ζ_i ω_i) then β_ii / (4 ζ_i ω_i³).
    pub state: SVector<f64, S>,
    /// Diagonal in the energy-scaled state z = [δ̇; Ω δ]: β_ii / (4 ζ_i ω_i), twice (eq. 15).
    pub energy: SVector<f64, S>,
}

impl<const S: usize> Theorem2Gramian<S> {
    /// det W_c in the state x.
    pub fn det_state(&self) -> f64 {
        self.state.iter().product()
    }
    /// tr W_c in the state x.
    pub fn trace_state(&self) -> f64 {
        self.state.iter().sum()
    }
    /// det W_c in the energy-scaled state z.
    pub fn det_energy(&self) -> f64 {
        self.energy.iter().product()
    }
    /// tr W_c in the energy-scaled state z.
    pub fn trace_energy(&self) -> f64 {
        self.energy.iter().sum()
    }
}

/// Linearised modal dynamics (10) with M modes, K modules and S = 2M states.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalStateSpace<const M: usize, const K: usize, const S: usize> {
    omega: SVector<f64, M>,
    zeta: SVector<f64, M>,
    b_modal: SMatrix<f64, M, K>,
    phi_modules: SMatrix<f64, M, K>,
    cos_thrust: SVector<f64, K>,
    phi_scale: f64,
}

impl<const M: usize, const K: usize, const S: usize> ModalStateSpace<M, K, S> {
    /// Builds eq. (10) from the modal beam: b_δm = M_δ⁻¹ [Φ(l_j)ᵀ cos θ_{t,j}^L] (M_δ = I by the
    /// mass normalisation), K̄ = diag(ω_i²), damping 2 ζ_i ω_i from `damping`.
    pub fn new(beam: &ModalBeam<M, K>, damping: Damping) -> Result<Self, Error> {
        const { assert!(S == 2 * M, "S must be 2 M") };
        damping.validate()?;
        let omega = beam.omega();
        let zeta = omega.map(|w| damping.ratio_at(w));
        let phi_modules = beam.phi_at_modules()?;
        let mut cos_thrust = SVector::<f64, K>::zeros();
        for (c, module) in cos_thrust.iter_mut().zip(beam.modules().iter()) {
            *c = libm_sincos(module.thrust_angle).1;
        }
        let b_modal = phi_modules * SMatrix::<f64, K, K>::from_diagonal(&cos_thrust);
        let total_mass = beam.bar().mass_per_length() * beam.bar().length
            + beam.modules().iter().map(|m| m.mass).sum::<f64>();
        Ok(Self {
            omega,
            zeta,
            b_modal,
            phi_modules,
            cos_thrust,
            phi_scale: 1.0 / total_mass,
        })
    }

    /// Natural frequencies ω_i [rad/s].
    pub fn omega(&self) -> &SVector<f64, M> {
        &self.omega
    }

    /// Damping ratios ζ_i.
    pub fn zeta(&self) -> &SVector<f64, M> {
        &self.zeta
    }

    /// b_δm (= b̄_δm since M_δ = I), M × K: column j is Φ(l_j)ᵀ cos θ_{t,j}^L.
    pub fn b_modal(&self) -> &SMatrix<f64, M, K> {
        &self.b_modal
    }

    /// β = b_δm b_δmᵀ (Theorem 2: β_ij = Σ_k b̄_{i,k} b̄_{j,k}).
    pub fn beta(&self) -> SMatrix<f64, M, M> {
        self.b_modal * self.b_modal.transpose()
    }

    /// A of eq. (10) with damping, in the state x = [δ̇; δ].
    pub fn a_state(&self) -> SMatrix<f64, S, S> {
        let mut a = SMatrix::<f64, S, S>::zeros();
        for (i, (w, z)) in self.omega.iter().zip(self.zeta.iter()).enumerate() {
            if let Some(v) = a.get_mut((i, i)) {
                *v = -2.0 * z * w;
            }
            if let Some(v) = a.get_mut((i, i + M)) {
                *v = -w * w;
            }
            if let Some(v) = a.get_mut((i + M, i)) {
                *v = 1.0;
            }
        }
        a
    }

    /// A in the energy-scaled state z = [δ̇; Ω δ]: [[−D, −Ω], [Ω, 0]].
    pub fn a_energy(&self) -> SMatrix<f64, S, S> {
        let mut a = SMatrix::<f64, S, S>::zeros();
        for (i, (w, z)) in self.omega.iter().zip(self.zeta.iter()).enumerate() {
            if let Some(v) = a.get_mut((i, i)) {
                *v = -2.0 * z * w;
            }
            if let Some(v) = a.get_mut((i, i + M)) {
                *v = -w;
            }
            if let Some(v) = a.get_mut((i + M, i)) {
                *v = *w;
            }
        }
        a
    }

    /// B = [b_δm; 0] of eq. (10) (the same in both coordinates).
    pub fn b(&self) -> SMatrix<f64, S, K> {
        let mut b = SMatrix::<f64, S, K>::zeros();
        for i in 0..M {
            for j in 0..K {
                if let (Some(dst), Some(src)) = (b.get_mut((i, j)), self.b_modal.get((i, j))) {
                    *dst = *src;
                }
            }
        }
        b
    }

    /// Diagonal of T with z = T x: [1 … 1, ω_1 … ω_M].
    pub fn energy_scaling(&self) -> SVector<f64, S> {
        let mut t = SVector::<f64, S>::repeat(1.0);
        for (i, w) in self.omega.iter().enumerate() {
            if let Some(v) = t.get_mut(i + M) {
                *v = *w;
            }
        }
        t
    }

    /// Numerical rank of the controllability matrix 𝒞 = [B AB … A^{2m−1} B] (eq. 11).
    ///
    /// Computed on a well-scaled form: the energy-scaled A divided by ω_max (all eigenvalues in
    /// the unit disc) with unit-norm B columns, by an orthogonal block-Krylov (staircase)
    /// iteration with twice-repeated Gram–Schmidt; a direction counts when its residual exceeds
    /// [`RANK_TOLERANCE`] of its norm. The raw Krylov matrix is never formed (it spans ~16
    /// decades at m = 4).
    pub fn controllability_rank(&self) -> usize {
        let w_max = self.omega.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        if !(w_max.is_finite() && w_max > 0.0) {
            return 0;
        }
        let a = self.a_energy() / w_max;
        let b = self.b();
        let mut basis = SMatrix::<f64, S, S>::zeros();
        let mut rank = 0usize;
        // A B column counts only if it is not negligible against a mass-normalised mode's scale
        // (cos θ = cos(π/2) ≈ 6e-17 is zero); Krylov images of unit vectors compare to 1.
        let column_scale = crate::math::sqrt(self.phi_scale);
        let accept = |v: SVector<f64, S>,
                      reference: f64,
                      basis: &mut SMatrix<f64, S, S>,
                      rank: &mut usize| {
            let norm = v.norm();
            if !(norm.is_finite() && norm > RANK_TOLERANCE * reference) || *rank >= S {
                return;
            }
            let mut r = v / norm;
            for _ in 0..2 {
                for k in 0..*rank {
                    let q = basis.column(k).into_owned();
                    r -= q * q.dot(&r);
                }
            }
            let rn = r.norm();
            if rn > RANK_TOLERANCE {
                basis.set_column(*rank, &(r / rn));
                *rank += 1;
            }
        };
        for j in 0..K {
            accept(
                b.column(j).into_owned(),
                column_scale,
                &mut basis,
                &mut rank,
            );
        }
        let mut frontier = (0usize, rank);
        while frontier.0 < frontier.1 && rank < S {
            let before = rank;
            for k in frontier.0..frontier.1 {
                let v = a * basis.column(k);
                accept(v, 1.0, &mut basis, &mut rank);
            }
            frontier = (before, rank);
        }
        rank
    }

    /// Controllable in the numerical sense: rank 𝒞 = 2m.
    pub fn is_controllable(&self) -> bool {
        self.controllability_rank() == S
    }

    /// The three sufficient conditions of Theorem 1, each with its tolerance
    /// ([`NODE_TOLERANCE`], [`TILT_TOLERANCE`], [`FREQUENCY_TOLERANCE`]).
    pub fn theorem1(&self) -> Theorem1Conditions {
        let placing = self
            .phi_modules
            .row_iter()
            .all(|row| row.norm_squared() > NODE_TOLERANCE * self.phi_scale);
        let tilting = self.cos_thrust.iter().all(|c| c.abs() > TILT_TOLERANCE);
        let w_max = self.omega.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        let mut mode_independency = true;
        for (i, wi) in self.omega.iter().enumerate() {
            for wj in self.omega.iter().skip(i + 1) {
                if (wi - wj).abs() <= FREQUENCY_TOLERANCE * w_max {
                    mode_independency = false;
                }
            }
        }
        Theorem1Conditions {
            placing,
            tilting,
            mode_independency,
        }
    }

    /// Theorem 2's approximate gramian, eq. (15): W_ii = β_ii / (4 ζ_i ω_i) in the
    /// energy-scaled state (and β_ii / (4 ζ_i ω_i³) for the δ entries of the state x).
    /// Needs ζ_i > 0 for every mode.
    pub fn theorem2_gramian(&self) -> Result<Theorem2Gramian<S>, Error> {
        let beta = self.beta();
        let mut state = SVector::<f64, S>::zeros();
        let mut energy = SVector::<f64, S>::zeros();
        for (i, (w, z)) in self.omega.iter().zip(self.zeta.iter()).enumerate() {
            if !(*z > 0.0 && z.is_finite()) {
                return Err(Error::InvalidParameter {
                    what: "damping ratio of a mode (the gramian needs damping > 0)",
                    index: i,
                    value: *z,
                });
            }
            let bii = beta.get((i, i)).copied().unwrap_or(0.0);
            let wii = bii / (4.0 * z * w);
            for (vec, second) in [(&mut energy, wii), (&mut state, wii / (w * w))] {
                if let Some(v) = vec.get_mut(i) {
                    *v = wii;
                }
                if let Some(v) = vec.get_mut(i + M) {
                    *v = second;
                }
            }
        }
        Ok(Theorem2Gramian { state, energy })
    }
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    //! Theorem 1 on the cases the paper names: a module at a node of mode 2 (placing fails, the
    //! rank drops), a second module restoring it, a thrust along the bar (tilting fails); and
    //! Theorem 2's diagonal against the closed-form 2×2 Lyapunov solution of one mode.
    use super::*;
    use crate::beam::{BarParams, RvmModule};

    fn node2() -> f64 {
        crate::beam::modes::tests::bare_mode2_node(BarParams::rvm_paper().length)
    }

    #[test]
    fn module_at_node_of_mode_two_is_uncontrollable_and_a_second_module_restores_it() {
        let bar = BarParams::rvm_paper();
        let alone = ModalBeam::<4, 1>::new(bar, [RvmModule::new(node2(), 0.3, 0.0)]).unwrap();
        let ss = ModalStateSpace::<4, 1, 8>::new(&alone, Damping::Ratio(0.01)).unwrap();
        let conditions = ss.theorem1();
        assert!(!conditions.placing);
        assert!(conditions.tilting && conditions.mode_independency);
        assert_eq!(ss.controllability_rank(), 6, "mode 2 (2 states) lost");
        assert!(!ss.is_controllable());
        // Undamped too (eq. 11 is written without damping).
        let undamped = ModalStateSpace::<4, 1, 8>::new(&alone, Damping::Ratio(0.0)).unwrap();
        assert_eq!(undamped.controllability_rank(), 6);

        let pair = ModalBeam::<4, 2>::new(
            bar,
            [
                RvmModule::new(node2(), 0.3, 0.0),
                RvmModule::new(1.3, 0.3, 0.0),
            ],
        )
        .unwrap();
        let ss = ModalStateSpace::<4, 2, 8>::new(&pair, Damping::Ratio(0.01)).unwrap();
        assert!(ss.theorem1().all());
        assert_eq!(ss.controllability_rank(), 8);
        // A single module off the nodes already controls all four modes (Lemma 1).
        let one = ModalBeam::<4, 1>::new(bar, [RvmModule::new(1.95, 0.3, 1e-3)]).unwrap();
        let ss = ModalStateSpace::<4, 1, 8>::new(&one, Damping::Ratio(0.0)).unwrap();
        assert_eq!(ss.controllability_rank(), 8);
    }

    #[test]
    fn thrust_along_the_bar_breaks_tilting() {
        let bar = BarParams::rvm_paper();
        let mut module = RvmModule::new(1.9, 0.3, 1e-3);
        module.thrust_angle = core::f64::consts::FRAC_PI_2;
        let beam = ModalBeam::<3, 1>::new(bar, [module]).unwrap();
        let ss = ModalStateSpace::<3, 1, 6>::new(&beam, Damping::Ratio(0.01)).unwrap();
        let c = ss.theorem1();
        assert!(c.placing && !c.tilting && c.mode_independency);
        assert_eq!(ss.controllability_rank(), 0);
        // Tilted but not along the bar: still controllable, b scales by cos θ.
        module.thrust_angle = 1.0;
        let beam = ModalBeam::<3, 1>::new(bar, [module]).unwrap();
        let ss = ModalStateSpace::<3, 1, 6>::new(&beam, Damping::Ratio(0.01)).unwrap();
        assert!(ss.theorem1().all() && ss.is_controllable());
        let phi = beam.phi_at_modules().unwrap();
        assert!((ss.b_modal()[(0, 0)] - phi[(0, 0)] * 1.0_f64.cos()).abs() < 1e-15);
    }

    #[test]
    fn theorem2_diagonal_solves_each_modes_own_lyapunov_equation() {
        let bar = BarParams::rvm_paper();
        let beam = ModalBeam::<3, 2>::new(
            bar,
            [
                RvmModule::new(1.15, 0.3, 1e-3),
                RvmModule::new(1.95, 0.3, 1e-3),
            ],
        )
        .unwrap();
        let ss = ModalStateSpace::<3, 2, 6>::new(
            &beam,
            Damping::Rayleigh {
                alpha: 0.05,
                beta: 1e-4,
            },
        )
        .unwrap();
        let w2 = ss.theorem2_gramian().unwrap();
        let a = ss.a_state();
        let b = ss.b();
        let q = b * b.transpose();
        for i in 0..3 {
            // Mode i alone, state [δ̇_i; δ_i]: A_i W + W A_iᵀ + b_i b_iᵀ = 0 has the closed form
            // W = diag(β/(4ζω), β/(4ζω³)) (zero off-diagonal) — check its residual.
            let ai = nalgebra::Matrix2::new(a[(i, i)], a[(i, i + 3)], a[(i + 3, i)], 0.0);
            let wi = nalgebra::Matrix2::new(w2.state[i], 0.0, 0.0, w2.state[i + 3]);
            let qi = nalgebra::Matrix2::new(q[(i, i)], 0.0, 0.0, 0.0);
            let residual = ai * wi + wi * ai.transpose() + qi;
            assert!(residual.norm() < 1e-12 * qi.norm(), "mode {i}: {residual}");
            // Energy-scaled: equal entries (eq. 15).
            assert!((w2.energy[i] - w2.energy[i + 3]).abs() < 1e-15 * w2.energy[i]);
            // Rayleigh ratio ζ = α/(2ω) + βω/2.
            let w = ss.omega()[i];
            assert!((ss.zeta()[i] - (0.05 / (2.0 * w) + 1e-4 * w / 2.0)).abs() < 1e-15);
        }
        assert!((w2.det_energy() - w2.energy.iter().product::<f64>()).abs() <= 0.0);
        // No damping, no gramian: a clear error naming the mode.
        let undamped = ModalStateSpace::<3, 2, 6>::new(&beam, Damping::Ratio(0.0)).unwrap();
        assert!(matches!(
            undamped.theorem2_gramian(),
            Err(Error::InvalidParameter { index: 0, .. })
        ));
        assert!(ModalStateSpace::<3, 2, 6>::new(&beam, Damping::Ratio(f64::NAN)).is_err());
    }

    #[test]
    fn scaled_rank_is_full_where_the_raw_krylov_rank_fails() {
        // Eq. (11)'s raw Krylov matrix [B AB … A¹¹B] at m = 6 spans more decades than f64
        // holds: a rank with the usual SVD tolerance (max dim · ε · σ_max) misses directions
        // that the scaled staircase finds (Theorem 1's conditions all hold, so rank 12 is right).
        let bar = BarParams::rvm_paper();
        let beam = ModalBeam::<6, 1>::new(bar, [RvmModule::new(1.9, 0.1, 1e-3)]).unwrap();
        let ss = ModalStateSpace::<6, 1, 12>::new(&beam, Damping::Ratio(0.01)).unwrap();
        let a = ss.a_state();
        let mut krylov = SMatrix::<f64, 12, 12>::zeros();
        let mut column = ss.b();
        for k in 0..12 {
            krylov.set_column(k, &column);
            column = a * column;
        }
        let sv = krylov.svd(false, false).singular_values;
        let (max, min) = sv
            .iter()
            .fold((0.0_f64, f64::INFINITY), |(m, n), v| (m.max(*v), n.min(*v)));
        let naive = sv
            .iter()
            .filter(|v| **v > 12.0 * f64::EPSILON * max)
            .count();
        std::println!(
            "raw Krylov σ_max/σ_min = {:e}, naive rank {naive}",
            max / min
        );
        assert!(naive < 12, "naive rank {naive}");
        assert!(ss.theorem1().all());
        assert_eq!(ss.controllability_rank(), 12);
    }
}
