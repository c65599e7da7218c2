//! Gravity feed-forward of the RVM thrusts (RVM paper, Sec. IV-A): the minimum-norm thrusts
//! λ_m = (Φ(l_f) K⁻¹ b_δm)† Φ(l_f) K⁻¹ g_δ that make the tip deflection w(l_f) = Φ(l_f) δ_e
//! vanish at the static equilibrium δ_e = K⁻¹ (b_δm λ_m − g_δ).

use nalgebra::{SMatrix, SVector};

use super::modes::ModalBeam;
use crate::math::libm_sincos;
use crate::Error;

/// Standard gravity [m/s²].
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The feed-forward solution for a bar at a given angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityFeedforward<const M: usize, const K: usize> {
    /// Thrusts λ_m \[N\] of the modules (minimum 2-norm among all that zero the tip deflection).
    pub thrusts: SVector<f64, K>,
    /// Equilibrium modal deflection δ_e [√kg·m].
    pub delta_e: SVector<f64, M>,
    /// Modal gravity force g_δ [N/√kg… per mode] (eq. 7, on the left-hand side).
    pub gravity_force: SVector<f64, M>,
    /// Tip deflection of the linear modal model without thrust, −Φ(l_f) K⁻¹ g_δ \[m\].
    pub tip_before: f64,
    /// Tip deflection with the feed-forward thrusts, Φ(l_f) δ_e \[m\] (0 up to rounding).
    pub tip_after: f64,
}

/// Sec. IV-A feed-forward for the bar pitched by `bar_angle` \[rad\] above the horizontal, under
/// `gravity` [m/s²]: g_δ = g cos(angle) (ρA ∫ Φᵀ dx + Σ m_k Φ(l_k)ᵀ).
pub fn gravity_feedforward<const M: usize, const K: usize>(
    beam: &ModalBeam<M, K>,
    bar_angle: f64,
    gravity: f64,
) -> Result<GravityFeedforward<M, K>, Error> {
    if !bar_angle.is_finite() {
        return Err(Error::NonFinite {
            what: "bar angle",
            index: 0,
        });
    }
    if !gravity.is_finite() {
        return Err(Error::NonFinite {
            what: "gravity",
            index: 0,
        });
    }
    let (_, cos_angle) = libm_sincos(bar_angle);
    let gravity_force = beam.modal_load() * (gravity * cos_angle);
    let omega = beam.omega();
    let k_inv = omega.map(|w| 1.0 / (w * w));
    if !k_inv.iter().all(|v| v.is_finite()) {
        return Err(Error::Singular {
            what: "modal stiffness K",
        });
    }
    let mut cos_thrust = SVector::<f64, K>::zeros();
    for (c, module) in cos_thrust.iter_mut().zip(beam.modules().iter()) {
        *c = libm_sincos(module.thrust_angle).1;
    }
    let b = beam.phi_at_modules()? * SMatrix::<f64, K, K>::from_diagonal(&cos_thrust);
    let phi_tip = beam.values_at(beam.bar().length)?.phi;
    let weighted_tip = phi_tip.component_mul(&k_inv); // (Φ(l_f) K⁻¹)ᵀ
    let a = b.transpose() * weighted_tip; // (Φ(l_f) K⁻¹ b_δm)ᵀ, K × 1
    let s = weighted_tip.dot(&gravity_force);
    let norm2 = a.norm_squared();
    let scale = weighted_tip.norm_squared() * b.norm_squared();
    if !(norm2 > 1e-24 * scale && norm2.is_finite()) {
        return Err(Error::Singular {
            what: "tip-deflection input map Φ(l_f) K⁻¹ b_δm (no module can move the tip)",
        });
    }
    let thrusts = a * (s / norm2);
    let delta_e = (b * thrusts - gravity_force).component_mul(&k_inv);
    let tip_before = -s;
    let tip_after = phi_tip.dot(&delta_e);
    if !(thrusts.iter().all(|v| v.is_finite()) && tip_after.is_finite()) {
        return Err(Error::NumericalFailure {
            what: "gravity feed-forward",
        });
    }
    Ok(GravityFeedforward {
        thrusts,
        delta_e,
        gravity_force,
        tip_before,
        tip_after,
    })
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    //! The feed-forward zeroes the linear model's tip deflection, and the uncompensated tip
    //! deflection converges to the closed-form static cantilever deflection.
    use super::*;
    use crate::beam::{BarParams, RvmModule};

    #[test]
    fn feedforward_zeroes_the_tip_deflection() {
        let bar = BarParams::rvm_paper();
        let modules = [
            RvmModule::new(1.15, 0.3, 1e-3),
            RvmModule::new(1.95, 0.3, 1e-3),
        ];
        let beam = ModalBeam::<4, 2>::new(bar, modules).unwrap();
        let ff = gravity_feedforward(&beam, 0.0, STANDARD_GRAVITY).unwrap();
        assert!(ff.tip_after.abs() < 1e-9, "tip after {}", ff.tip_after);
        assert!(ff.tip_before < -0.5, "tip before {}", ff.tip_before);
        // Minimum norm: λ ∥ (Φ(l_f) K⁻¹ b)ᵀ, so λ is orthogonal to the null space of that row.
        let k_inv = beam.omega().map(|w| 1.0 / (w * w));
        let phi = beam.phi_at_modules().unwrap();
        let tip = beam.values_at(bar.length).unwrap().phi;
        let row = phi.transpose() * tip.component_mul(&k_inv);
        let null = nalgebra::Vector2::new(-row[1], row[0]);
        assert!(ff.thrusts.dot(&null).abs() < 1e-12 * ff.thrusts.norm() * null.norm());
        // The bar tilted by 60° needs half the thrust.
        let tilted = gravity_feedforward(&beam, core::f64::consts::FRAC_PI_3, 9.81).unwrap();
        let level = gravity_feedforward(&beam, 0.0, 9.81).unwrap();
        assert!((tilted.thrusts - level.thrusts * 0.5).norm() < 1e-12);
    }

    #[test]
    fn uncompensated_tip_deflection_matches_static_cantilever() {
        // w(l) = q l⁴ / (8 EI) + P l³ / (3 EI) for self weight q = ρ A g plus a tip load P.
        let bar = BarParams::rvm_paper();
        let tip_mass = 0.2;
        let beam =
            ModalBeam::<8, 1>::new(bar, [RvmModule::new(bar.length, tip_mass, 0.0)]).unwrap();
        let g = 9.81;
        let ff = gravity_feedforward(&beam, 0.0, g).unwrap();
        let ei = bar.flexural_rigidity();
        let q = bar.mass_per_length() * g;
        let exact =
            q * bar.length.powi(4) / (8.0 * ei) + tip_mass * g * bar.length.powi(3) / (3.0 * ei);
        assert!(
            (-ff.tip_before / exact - 1.0).abs() < 1e-3,
            "{} vs {exact}",
            ff.tip_before
        );
        assert!(ff.tip_after.abs() < 1e-9);
        assert!(gravity_feedforward(&beam, f64::NAN, g).is_err());
    }
}
