//! The vibration-suppression control law of Sec. IV-D: LQR state feedback about the
//! feed-forward equilibrium, u = λ_ff − K_lqr [δ̇; δ − δ_e] (the gain comes from the analysis
//! crate's Riccati solver).

use nalgebra::{SMatrix, SVector};

use crate::Error;

/// State feedback plus gravity feed-forward for M modes, K modules, S = 2M states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VibrationController<const M: usize, const K: usize, const S: usize> {
    /// LQR gain K_lqr for u = −K_lqr x̃ in the state x = [δ̇; δ] of eq. (10).
    pub gain: SMatrix<f64, K, S>,
    /// Feed-forward thrusts λ_ff [N] (Sec. IV-A).
    pub feedforward: SVector<f64, K>,
    /// Equilibrium modal deflection δ_e.
    pub delta_e: SVector<f64, M>,
}

impl<const M: usize, const K: usize, const S: usize> VibrationController<M, K, S> {
    /// A controller from a gain and a feed-forward solution; rejects non-finite entries.
    pub fn new(
        gain: SMatrix<f64, K, S>,
        feedforward: SVector<f64, K>,
        delta_e: SVector<f64, M>,
    ) -> Result<Self, Error> {
        const { assert!(S == 2 * M, "S must be 2 M") };
        if let Some(index) = gain.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "LQR gain",
                index,
            });
        }
        crate::error::check_finite("feed-forward thrusts", feedforward.as_slice())?;
        crate::error::check_finite("equilibrium deflection", delta_e.as_slice())?;
        Ok(Self {
            gain,
            feedforward,
            delta_e,
        })
    }

    /// Thrusts λ_m = λ_ff − K_lqr [δ̇; δ − δ_e] [N] for the measured modal state.
    pub fn thrusts(
        &self,
        delta_dot: &SVector<f64, M>,
        delta: &SVector<f64, M>,
    ) -> Result<SVector<f64, K>, Error> {
        crate::error::check_finite("modal velocity", delta_dot.as_slice())?;
        crate::error::check_finite("modal deflection", delta.as_slice())?;
        let mut x = SVector::<f64, S>::zeros();
        for (i, (v, (d, e))) in delta_dot
            .iter()
            .zip(delta.iter().zip(self.delta_e.iter()))
            .enumerate()
        {
            if let Some(slot) = x.get_mut(i) {
                *slot = *v;
            }
            if let Some(slot) = x.get_mut(i + M) {
                *slot = d - e;
            }
        }
        let u = self.feedforward - self.gain * x;
        if u.iter().all(|v| v.is_finite()) {
            Ok(u)
        } else {
            Err(Error::NumericalFailure {
                what: "vibration controller output",
            })
        }
    }
}
