//! The controller's model of the bar from the core and analysis crates: the first M modes
//! (eq. 5), the modal state space x = [δ̇; δ] of eq. (10), the Sec. IV-A gravity feed-forward
//! and the LQR gain of Sec. IV-D (analysis crate's Riccati solver), for 1..=4 modules.
//!
//! The feed-forward thrusts are computed with [`FEEDFORWARD_MODES`] modes (the static
//! deflection converges like Σ 1/ω_i², two modes leave several cm at the tip of the paper's
//! bar); the first M entries of its δ_e are the controller's equilibrium (the mode shapes are
//! exact per mode, so they agree with the M-mode model).

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_analysis::rvm::model::to_faer;
use aerolink_analysis::rvm::riccati::lqr;
use aerolink_core::beam::{gravity_feedforward, ModalBeam, ModalStateSpace, RvmModule};
use nalgebra::{DMatrix, DVector, SMatrix};

use crate::error::ScenarioError;
use aerolink_sim::SimError;

/// Modes in the controller (the paper's m = 2).
pub const CONTROL_MODES: usize = 2;
/// Modes used for the gravity feed-forward thrusts.
pub const FEEDFORWARD_MODES: usize = 6;

/// LQR weights (meaning, default) for the cost ∫ xᵀQx + uᵀRu in x = [δ̇; δ − δ_e]:
/// Q = diag(q_v, …, q_v, q_d ω_1², …, q_d ω_M²) (q_v = q_d weighs the modal energy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrWeights {
    /// Velocity weight q_v [1/(kg m²/s²)... per unit δ̇²], default 1.
    pub energy: f64,
    /// Deflection weight q_d (times ω_i²), default 1.
    pub deflection: f64,
    /// Thrust weight R = r · I [1/N²], default 0.2.
    pub thrust: f64,
}

impl Default for LqrWeights {
    fn default() -> Self {
        Self {
            energy: 1.0,
            deflection: 1.0,
            thrust: 0.2,
        }
    }
}

/// The controller-side modal model (dynamic sizes).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDesign {
    /// Natural frequencies ω_i of the M control modes [rad/s].
    pub omega: Vec<f64>,
    /// Damping ratios ζ_i.
    pub zeta: Vec<f64>,
    /// A of eq. (10), x = [δ̇; δ].
    pub a: DMatrix<f64>,
    /// B of eq. (10).
    pub b: DMatrix<f64>,
    /// LQR gain K (K × 2M) for u = −K x.
    pub gain: DMatrix<f64>,
    /// Feed-forward thrusts λ_ff \[N\] (Sec. IV-A).
    pub feedforward: DVector<f64>,
    /// Equilibrium modal deflection δ_e of the control modes.
    pub delta_e: DVector<f64>,
    /// Linear-model tip deflection without thrust \[m\].
    pub tip_linear_before: f64,
    /// Φ(x) rows at the requested points (points × M).
    pub phi: DMatrix<f64>,
    /// Φ'(x) rows at the requested points (points × M).
    pub dphi: DMatrix<f64>,
    /// First three natural frequencies \[Hz\] (for reports).
    pub frequencies_hz: Vec<f64>,
}

fn sm_to_d<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

fn build<const K: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
    points: &[f64],
    weights: &LqrWeights,
    gravity: f64,
    bar_angle: f64,
) -> Result<ModalDesign, ScenarioError> {
    let err = |e: aerolink_core::Error| SimError::Core(e);
    let array: [RvmModule; K] =
        modules
            .try_into()
            .map_err(|_| aerolink_core::Error::WrongLength {
                what: "RVM modules",
                expected: K,
                got: modules.len(),
            })?;
    let beam = ModalBeam::<CONTROL_MODES, K>::new(spec.bar, array).map_err(err)?;
    let ss = ModalStateSpace::<CONTROL_MODES, K, 4>::new(&beam, spec.damping).map_err(err)?;
    let beam_ff = ModalBeam::<FEEDFORWARD_MODES, K>::new(spec.bar, array).map_err(err)?;
    let ff = gravity_feedforward(&beam_ff, bar_angle, gravity).map_err(err)?;
    let beam3 = ModalBeam::<3, K>::new(spec.bar, array).map_err(err)?;
    let a = ss.a_state();
    let b = ss.b();
    let omega = ss.omega();
    let mut q = SMatrix::<f64, 4, 4>::zeros();
    for i in 0..CONTROL_MODES {
        q[(i, i)] = weights.energy;
        q[(i + CONTROL_MODES, i + CONTROL_MODES)] = weights.deflection * omega[i] * omega[i];
    }
    let r = SMatrix::<f64, K, K>::identity() * weights.thrust;
    let sol = lqr(
        to_faer(&a).as_ref(),
        to_faer(&b).as_ref(),
        to_faer(&q).as_ref(),
        to_faer(&r).as_ref(),
    )?;
    let gain = DMatrix::from_fn(K, 4, |i, j| sol.gain[(i, j)]);
    let mut phi = DMatrix::zeros(points.len(), CONTROL_MODES);
    let mut dphi = DMatrix::zeros(points.len(), CONTROL_MODES);
    for (row, x) in points.iter().enumerate() {
        let v = beam.values_at(x.clamp(0.0, spec.bar.length)).map_err(err)?;
        for i in 0..CONTROL_MODES {
            phi[(row, i)] = v.phi[i];
            dphi[(row, i)] = v.dphi[i];
        }
    }
    Ok(ModalDesign {
        omega: omega.iter().copied().collect(),
        zeta: ss.zeta().iter().copied().collect(),
        a: sm_to_d(&a),
        b: sm_to_d(&b),
        gain,
        feedforward: DVector::from_iterator(K, ff.thrusts.iter().copied()),
        delta_e: DVector::from_iterator(
            CONTROL_MODES,
            ff.delta_e.iter().take(CONTROL_MODES).copied(),
        ),
        tip_linear_before: ff.tip_before,
        phi,
        dphi,
        frequencies_hz: beam3.frequencies_hz().iter().copied().collect(),
    })
}

impl ModalDesign {
    /// The model of `spec` with `modules` (1..=4), mode shapes sampled at `points` \[m\], for the
    /// bar pitched by `bar_angle` \[rad\] under `gravity` [m/s²].
    pub fn new(
        spec: &BarSpec,
        modules: &[RvmModule],
        points: &[f64],
        weights: &LqrWeights,
        gravity: f64,
        bar_angle: f64,
    ) -> Result<Self, ScenarioError> {
        match modules.len() {
            1 => build::<1>(spec, modules, points, weights, gravity, bar_angle),
            2 => build::<2>(spec, modules, points, weights, gravity, bar_angle),
            3 => build::<3>(spec, modules, points, weights, gravity, bar_angle),
            4 => build::<4>(spec, modules, points, weights, gravity, bar_angle),
            n => Err(ScenarioError::InvalidOption {
                option: "modules",
                value: n as f64,
                requirement: "1..=4 modules",
            }),
        }
    }

    /// Number of control modes M.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }
}
