//! Internal wrench for grasping with the vectored thrust (DRAGON paper, Sec. 4.1–4.2.1,
//! eq. 90–97): the closed-form minimiser of the thrust and joint-torque effort.
//!
//! With the statics of eq. 90 (`Σ f_in = 0`, `Σ p_Fi × f_in = 0`,
//! `τ_q + Σ J_ciᵀ f_ci + Σ J_riᵀ f_in,i = 0`) and desired contact forces
//! `f_c1 = −f_c2 = f_c^ref n_c` (eq. 91), the problem of eq. 92
//!
//! ```text
//! min_F  Fᵀ W1 F + τ_qᵀ W2 τ_q,   τ_q = −(A1 F + b),   s.t. A2 F = 0
//! ```
//!
//! has the closed form of eq. 93–97:
//! `F = −(E − Φ A2ᵀ (A2 Φ A2ᵀ)⁻¹ A2) Φ A1ᵀ W2 b`, `Φ = (W1 + A1ᵀ W2 A1)⁻¹`,
//! `b = Σ J_ciᵀ f_ci^ref`, `A1 = [J_r1ᵀ … J_rNᵀ]`, `A2 = [Ĵ_1 … Ĵ_N]`, `Ĵ_i = [E; [p_Fi×]]`.
//!
//! Sizes: N rotors, `M = 3N` stacked force entries (checked at compile time), J joints
//! (`2(N − 1)` for the DRAGON joints; any count the Jacobians are given for). All forces are in the CoG frame; the Jacobians J_ri, J_ci (∂position/∂q, 3 × J) may be
//! taken in the CoG or the root-link frame: since the internal forces and the contact pair are
//! self-balanced, the joint torques do not depend on that choice.

use nalgebra::{Cholesky, SMatrix, SVector, Vector3, Vector6};

use crate::error::check_finite;
use crate::math::{skew, solve_symmetric};
use crate::Error;

/// Diagonal weights of DRAGON (92) (`min Fᵀ W1 F + τ_qᵀ W2 τ_q`), the grasp minimiser's option.
///
/// Only the ratio W2/W1 (per entry) matters for the solution: scaling both by the same factor
/// leaves DRAGON (93) unchanged, scaling b (DRAGON (95)) scales F and τ_q alike (the relief in per cent
/// does not change), and expressing the Jacobians of DRAGON (96) in other length units (A1 → s A1)
/// acts as W2/W1 → s² W2/W1. Two readings of DRAGON Table 2 / Sec. 4.2.1 are provided by
/// [`GraspWeightReading`]; see `docs/src/fidelity.md` (item 1) for which reproduces the paper's
/// Sec. 5.4.2 relief.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspWeights<const M: usize, const J: usize> {
    /// Diagonal of W1 on the stacked internal forces F_in (DRAGON (92)) \[1/N², relative\];
    /// default 4 (W1 = 4 E₁₂ for the quad, DRAGON Table 2 as printed). Must be > 0 and finite.
    pub thrust: SVector<f64, M>,
    /// Diagonal of W2 on the joint torques τ_q (DRAGON (92)) \[1/(N m)², relative\]; default 1
    /// (W2 = E₆, DRAGON Table 2 as printed). Must be ≥ 0 and finite.
    pub joint_torque: SVector<f64, J>,
}

impl<const M: usize, const J: usize> Default for GraspWeights<M, J> {
    /// [`GraspWeightReading::Table2`]: W1 = 4 E (on F_in), W2 = E (on τ_q).
    fn default() -> Self {
        Self::reading(GraspWeightReading::Table2)
    }
}

/// Which of DRAGON Table 2's grasp weights (4 and 1, DRAGON (92)) goes on which term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GraspWeightReading {
    /// As printed (Table 2 and Sec. 4.2.1: "W1 > W2 … to avoid the saturation of thrust
    /// force"): W1 = 4 E on F_in \[1/N²\], W2 = E on τ_q \[1/(N m)²\]. The default.
    #[default]
    Table2,
    /// Roles exchanged, W1/W2 = 1/4: W1 = E on F_in, W2 = 4 E on τ_q. This is the reading whose
    /// relief matches the printed Sec. 5.4.2 torques ([4.22, 5.83, 1.4] → [2.95, 3.26, 0.78]
    /// N m, DRAGON (93)) and the sense (torque weighted more than force) of the original
    /// implementation's defaults.
    Exchanged,
}

impl GraspWeightReading {
    /// Both readings, in the order above.
    pub const ALL: [GraspWeightReading; 2] = [Self::Table2, Self::Exchanged];

    /// `(w1, w2)`: the uniform diagonal values of W1 (on F_in) and W2 (on τ_q), DRAGON (92).
    pub fn values(self) -> (f64, f64) {
        match self {
            Self::Table2 => (4.0, 1.0),
            Self::Exchanged => (1.0, 4.0),
        }
    }

    /// Short name (`"table2"`, `"exchanged"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Table2 => "table2",
            Self::Exchanged => "exchanged",
        }
    }
}

impl<const M: usize, const J: usize> GraspWeights<M, J> {
    /// Uniform weights: W1 = `thrust` E on F_in, W2 = `joint_torque` E on τ_q (DRAGON (92)).
    /// Not validated here; [`internal_wrench`] rejects W1 ≤ 0 or W2 < 0.
    pub fn uniform(thrust: f64, joint_torque: f64) -> Self {
        Self {
            thrust: SVector::from_element(thrust),
            joint_torque: SVector::from_element(joint_torque),
        }
    }

    /// The weights of one reading of DRAGON Table 2 (DRAGON (92)).
    pub fn reading(reading: GraspWeightReading) -> Self {
        let (w1, w2) = reading.values();
        Self::uniform(w1, w2)
    }
}

/// Result of eq. 93: the internal forces and the joint torques that remain (eq. 90).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspSolution<const N: usize, const J: usize> {
    /// `{CoG}f_in,i` per rotor \[N\]; feed to `AllocationRequest::internal_forces` (eq. 73–74).
    pub internal_forces: [Vector3<f64>; N],
    /// Joint torques `τ_q = −(b + Σ J_riᵀ f_in,i)` \[N m\] (eq. 90).
    pub joint_torque: SVector<f64, J>,
}

/// `b = Σ J_ciᵀ f_ci^ref` (eq. 95) for the contact pair of eq. 91,
/// `f_c1 = −f_c2 = force · normal` (`force` \[N\] ≥ 0, `normal` n_c a unit vector in the same
/// frame as the Jacobians). Errors on non-finite input or a zero normal.
pub fn contact_joint_torque<const J: usize>(
    contact_jacobians: &[SMatrix<f64, 3, J>; 2],
    normal: &Vector3<f64>,
    force: f64,
) -> Result<SVector<f64, J>, Error> {
    check_finite("contact normal n_c", normal.as_slice())?;
    check_finite("contact force f_c^ref", &[force])?;
    for j in contact_jacobians.iter() {
        check_finite("contact Jacobian J_c", j.as_slice())?;
    }
    let n = normal.norm();
    if n < 1e-12 {
        return Err(Error::InvalidParameter {
            what: "contact normal n_c (zero)",
            index: 0,
            value: n,
        });
    }
    let fc = normal * (force / n);
    let [j1, j2] = contact_jacobians;
    Ok(j1.transpose() * fc - j2.transpose() * fc)
}

/// Closed-form internal wrench of eq. 93–97.
///
/// `rotor_positions` p_Fi (CoG frame \[m\]), `rotor_jacobians` J_ri (3 × J, \[m/rad\]),
/// `b` from [`contact_joint_torque`] \[N m\]. The result satisfies eq. 70–71 (Σ f_in = 0,
/// Σ p_Fi × f_in = 0) up to rounding; a rank-deficient A2 (collinear rotors) is handled by a
/// pseudo-inverse. Errors on non-finite input, non-positive W1 or negative W2.
pub fn internal_wrench<const N: usize, const M: usize, const J: usize>(
    rotor_positions: &[Vector3<f64>; N],
    rotor_jacobians: &[SMatrix<f64, 3, J>; N],
    b: &SVector<f64, J>,
    weights: &GraspWeights<M, J>,
) -> Result<GraspSolution<N, J>, Error> {
    const { assert!(M == 3 * N, "M must be 3 N") };
    for p in rotor_positions.iter() {
        check_finite("rotor positions p_Fi", p.as_slice())?;
    }
    for jr in rotor_jacobians.iter() {
        check_finite("rotor Jacobians J_r", jr.as_slice())?;
    }
    check_finite("contact joint torque b", b.as_slice())?;
    for (index, w) in weights.thrust.iter().enumerate() {
        if !w.is_finite() || *w <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "grasp weight W1 (must be > 0)",
                index,
                value: *w,
            });
        }
    }
    for (index, w) in weights.joint_torque.iter().enumerate() {
        if !w.is_finite() || *w < 0.0 {
            return Err(Error::InvalidParameter {
                what: "grasp weight W2 (must be >= 0)",
                index,
                value: *w,
            });
        }
    }

    // A1 (J × M, eq. 96) and A2 (6 × M, eq. 97).
    let mut a1 = SMatrix::<f64, J, M>::zeros();
    let mut a2 = SMatrix::<f64, 6, M>::zeros();
    for (i, (p, jr)) in rotor_positions
        .iter()
        .zip(rotor_jacobians.iter())
        .enumerate()
    {
        // 3 i + 3 ≤ 3 N = M: in bounds by the compile-time check above.
        a1.fixed_view_mut::<J, 3>(0, 3 * i)
            .copy_from(&jr.transpose());
        a2.fixed_view_mut::<3, 3>(0, 3 * i)
            .copy_from(&nalgebra::Matrix3::identity());
        a2.fixed_view_mut::<3, 3>(3, 3 * i).copy_from(&skew(p));
    }
    let w2 = SMatrix::<f64, J, J>::from_diagonal(&weights.joint_torque);
    let phi_inv = SMatrix::<f64, M, M>::from_diagonal(&weights.thrust) + a1.transpose() * w2 * a1;
    let chol = Cholesky::new(phi_inv).ok_or(Error::Singular {
        what: "grasp matrix W1 + A1ᵀ W2 A1 (eq. 94)",
    })?;
    // y = Φ A1ᵀ W2 b, X = Φ A2ᵀ.
    let y = chol.solve(&(a1.transpose() * (w2 * b)));
    let x = chol.solve(&a2.transpose());
    let s = a2 * x;
    let z: Vector6<f64> = a2 * y;
    let (mu, _) = solve_symmetric(&s, &z)?;
    let f = -(y - x * mu);
    if !f.iter().all(|v| v.is_finite()) {
        return Err(Error::NumericalFailure {
            what: "grasp internal wrench (eq. 93)",
        });
    }
    let mut internal_forces = [Vector3::zeros(); N];
    for (i, out) in internal_forces.iter_mut().enumerate() {
        *out = f.fixed_rows::<3>(3 * i).into_owned();
    }
    let joint_torque = -(b + a1 * f);
    Ok(GraspSolution {
        internal_forces,
        joint_torque,
    })
}
