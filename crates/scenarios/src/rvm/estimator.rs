//! Modal state estimation from motion capture (RVM paper, Sec. V: "MoCap is used to measure the
//! position and orientation of each RVM and load-tip deflection").
//!
//! 1. **Least squares on the mode shapes.** The measurement vector y stacks the deflections
//!    w(l_k) and slopes w'(l_k) of the K modules (module position and orientation in the clamp
//!    frame) and the tip deflection w(l_f). With y = H δ + v, H = [Φ(l_k); Φ'(l_k); Φ(l_f)] and
//!    the noise weights W = diag(σ_p⁻², σ_θ⁻², σ_p⁻²), the modal deflection is
//!    δ̂_LS = (HᵀWH)⁻¹HᵀW y with covariance R = (HᵀWH)⁻¹.
//! 2. **Kalman filter on eq. (10).** The state x̃ = [δ̇; δ − δ_e] follows
//!    x̃⁺ = A_d x̃ + B_d (λ − λ_ff) with A_d = e^{AT}, B_d = ∫₀ᵀ e^{As} ds B (zero-order hold, one
//!    augmented matrix exponential), process noise Q_d = σ_a² T G Gᵀ (white modal accelerations,
//!    G = [I; 0]: the disturbance impulses are not modelled), measurement δ̂_LS − δ_e with
//!    covariance R. The filter supplies δ̇, which motion capture does not measure.

use nalgebra::{DMatrix, DVector};

use crate::error::ScenarioError;

/// Estimator settings (meaning, unit, default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorSettings {
    /// Motion-capture position noise σ_p (1σ) \[m\], default 0.5e-3.
    pub position_noise: f64,
    /// Motion-capture orientation noise σ_θ (1σ) \[rad\], default 2e-3.
    pub angle_noise: f64,
    /// Process noise σ_a of the modal accelerations [√kg m/s² /√Hz], default 3.
    pub process_noise: f64,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        Self {
            position_noise: 0.5e-3,
            angle_noise: 2e-3,
            process_noise: 3.0,
        }
    }
}

/// Least squares + Kalman filter for the M-mode state (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalEstimator {
    modes: usize,
    ls: DMatrix<f64>,
    r: DMatrix<f64>,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    qd: DMatrix<f64>,
    /// State estimate x̃ = [δ̇; δ − δ_e].
    pub x: DVector<f64>,
    /// Covariance of x̃.
    pub p: DMatrix<f64>,
}

impl ModalEstimator {
    /// An estimator for the model (A, B) sampled every `period` \[s\], measurement rows
    /// `phi_modules` (K × M), `dphi_modules` (K × M), `phi_tip` (M).
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        phi_modules: &DMatrix<f64>,
        dphi_modules: &DMatrix<f64>,
        phi_tip: &DVector<f64>,
        period: f64,
        settings: &EstimatorSettings,
    ) -> Result<Self, ScenarioError> {
        let s = a.nrows();
        let m = s / 2;
        let k = b.ncols();
        if a.ncols() != s || b.nrows() != s || phi_modules.ncols() != m || phi_tip.len() != m {
            return Err(ScenarioError::Core(aerolink_core::Error::WrongLength {
                what: "estimator model and measurement sizes",
                expected: s,
                got: a.ncols(),
            }));
        }
        if !(period > 0.0 && settings.position_noise > 0.0 && settings.angle_noise > 0.0) {
            return Err(ScenarioError::InvalidOption {
                option: "estimator period and noise levels",
                value: period
                    .min(settings.position_noise)
                    .min(settings.angle_noise),
                requirement: "> 0",
            });
        }
        let rows = 2 * phi_modules.nrows() + 1;
        let mut h = DMatrix::zeros(rows, m);
        let mut w = DVector::zeros(rows);
        for i in 0..phi_modules.nrows() {
            h.set_row(i, &phi_modules.row(i));
            h.set_row(phi_modules.nrows() + i, &dphi_modules.row(i));
            w[i] = settings.position_noise.powi(-2);
            w[phi_modules.nrows() + i] = settings.angle_noise.powi(-2);
        }
        h.set_row(rows - 1, &phi_tip.transpose());
        w[rows - 1] = settings.position_noise.powi(-2);
        let htw = h.transpose() * DMatrix::from_diagonal(&w);
        let info = &htw * &h;
        let r = info.clone().try_inverse().ok_or_else(|| {
            ScenarioError::Core(aerolink_core::Error::Singular {
                what: "estimator information matrix (the measurements do not observe every mode)",
            })
        })?;
        let ls = &r * htw;
        // Zero-order-hold discretisation by one augmented exponential.
        let mut aug = DMatrix::zeros(s + k, s + k);
        aug.view_mut((0, 0), (s, s)).copy_from(&(a * period));
        aug.view_mut((0, s), (s, k)).copy_from(&(b * period));
        let e = aug.exp();
        let ad = e.view((0, 0), (s, s)).into_owned();
        let bd = e.view((0, s), (s, k)).into_owned();
        let mut qd = DMatrix::zeros(s, s);
        for i in 0..m {
            qd[(i, i)] = settings.process_noise.powi(2) * period;
        }
        let mut p = DMatrix::zeros(s, s);
        for i in 0..m {
            p[(i, i)] = 1e-2;
            p[(m + i, m + i)] = r[(i, i)];
        }
        Ok(Self {
            modes: m,
            ls,
            r,
            ad,
            bd,
            qd,
            x: DVector::zeros(s),
            p,
        })
    }

    /// δ̂_LS from a measurement vector y = [w(l_k)…, w'(l_k)…, w(l_f)].
    pub fn least_squares(&self, y: &DVector<f64>) -> DVector<f64> {
        &self.ls * y
    }

    /// Covariance (HᵀWH)⁻¹ of the least-squares modal deflection.
    pub fn least_squares_covariance(&self) -> &DMatrix<f64> {
        &self.r
    }

    /// One filter cycle: predict with the input deviation `du` = λ − λ_ff applied over the last
    /// period, then update with the measurement `y` (relative to δ_e: pass `delta_e`).
    /// Non-finite measurements skip the update.
    pub fn update(&mut self, du: &DVector<f64>, y: &DVector<f64>, delta_e: &DVector<f64>) {
        let m = self.modes;
        let du_ok = du.iter().all(|v| v.is_finite());
        let x_pred = if du_ok {
            &self.ad * &self.x + &self.bd * du
        } else {
            &self.ad * &self.x
        };
        let p_pred = &self.ad * &self.p * self.ad.transpose() + &self.qd;
        if !y.iter().all(|v| v.is_finite()) {
            self.x = x_pred;
            self.p = p_pred;
            return;
        }
        let z = self.least_squares(y) - delta_e;
        let mut c = DMatrix::zeros(m, 2 * m);
        for i in 0..m {
            c[(i, m + i)] = 1.0;
        }
        let s = &c * &p_pred * c.transpose() + &self.r;
        let Some(s_inv) = s.try_inverse() else {
            self.x = x_pred;
            self.p = p_pred;
            return;
        };
        let gain = &p_pred * c.transpose() * s_inv;
        let innovation = z - &c * &x_pred;
        self.x = &x_pred + &gain * innovation;
        let i = DMatrix::<f64>::identity(2 * m, 2 * m);
        self.p = (i - &gain * &c) * p_pred;
    }

    /// Estimated modal velocity δ̇ and deflection deviation δ − δ_e.
    pub fn state(&self) -> (DVector<f64>, DVector<f64>) {
        let m = self.modes;
        (
            self.x.rows(0, m).into_owned(),
            self.x.rows(m, m).into_owned(),
        )
    }
}
