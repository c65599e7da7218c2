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
    /// Feed-forward thrusts λ_ff \[N\] (Sec. IV-A).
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

    /// Thrusts λ_m = λ_ff − K_lqr [δ̇; δ − δ_e] \[N\] for the measured modal state.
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

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    //! The control law is the feed-forward at equilibrium and linear in the deviation.
    use super::*;

    #[test]
    fn thrusts_are_feedforward_minus_gain_times_deviation() {
        let mut gain = SMatrix::<f64, 2, 4>::zeros();
        gain[(0, 0)] = 2.0;
        gain[(1, 3)] = -3.0;
        let ff = SVector::<f64, 2>::new(1.0, 4.0);
        let de = SVector::<f64, 2>::new(0.1, -0.2);
        let c = VibrationController::<2, 2, 4>::new(gain, ff, de).unwrap();
        let at_rest = c.thrusts(&SVector::zeros(), &de).unwrap();
        assert!((at_rest - ff).norm() < 1e-15);
        let u = c
            .thrusts(
                &nalgebra::Vector2::new(0.5, 0.0),
                &(de + nalgebra::Vector2::new(0.0, 0.25)),
            )
            .unwrap();
        assert!((u - nalgebra::Vector2::new(1.0 - 1.0, 4.0 + 0.75)).norm() < 1e-15);
        assert!(c
            .thrusts(&nalgebra::Vector2::new(f64::NAN, 0.0), &de)
            .is_err());
        gain[(0, 1)] = f64::INFINITY;
        assert!(VibrationController::<2, 2, 4>::new(gain, ff, de).is_err());
    }
}
