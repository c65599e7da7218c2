//! The core's const-generic modal model ([`aerolink_core::beam`]) for mode and module counts
//! chosen at run time (1..=8 modes, 1..=4 modules), returned as vectors and faer matrices.

use aerolink_core::beam::{
    gravity_feedforward, Damping, ModalBeam, ModalStateSpace, RvmModule, Theorem1Conditions,
};
use faer::Mat;
use nalgebra::SMatrix;

use super::bar_file::BarSpec;
use super::RvmError;

/// Calls `f::<M, K, 2M>(args…)` for run-time `m` (1..=8) and `k` (1..=4).
macro_rules! with_sizes {
    ($m:expr, $k:expr, $f:ident ( $($arg:expr),* )) => {
        $crate::rvm::model::with_sizes!(@m $m, $k, $f, ($($arg),*),
            (1, 2) (2, 4) (3, 6) (4, 8) (5, 10) (6, 12) (7, 14) (8, 16))
    };
    (@m $m:expr, $k:expr, $f:ident, $args:tt, $(($M:literal, $S:literal))*) => {
        match $m {
            $( $M => $crate::rvm::model::with_sizes!(@k $k, $f, $M, $S, $args), )*
            other => Err($crate::rvm::RvmError::input(format!(
                "number of modes must be 1..=8, got {other}"
            ))),
        }
    };
    (@k $k:expr, $f:ident, $M:literal, $S:literal, ($($arg:expr),*)) => {
        match $k {
            1 => $f::<$M, 1, $S>($($arg),*),
            2 => $f::<$M, 2, $S>($($arg),*),
            3 => $f::<$M, 3, $S>($($arg),*),
            4 => $f::<$M, 4, $S>($($arg),*),
            other => Err($crate::rvm::RvmError::input(format!(
                "number of modules must be 1..=4, got {other}"
            ))),
        }
    };
}
pub(crate) use with_sizes;

/// Copies a nalgebra matrix into a faer matrix.
pub fn to_faer<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Mat<f64> {
    Mat::from_fn(R, C, |i, j| m[(i, j)])
}

/// Builds the core's modal beam and state space for fixed sizes.
pub fn core_model<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
    damping: Damping,
) -> Result<(ModalBeam<M, K>, ModalStateSpace<M, K, S>), RvmError> {
    let array: [RvmModule; K] = modules
        .try_into()
        .map_err(|_| RvmError::input(format!("expected {K} modules, got {}", modules.len())))?;
    let beam = ModalBeam::<M, K>::new(spec.bar, array)?;
    let ss = ModalStateSpace::<M, K, S>::new(&beam, damping)?;
    Ok((beam, ss))
}

/// Theorem 2's diagonal gramian (eq. 15) in both coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Theorem2Diagonal {
    /// Diagonal in the state [δ̇; δ].
    pub state: Vec<f64>,
    /// Diagonal in the energy-scaled state [δ̇; Ω δ].
    pub energy: Vec<f64>,
}

/// The modal model of a bar with modules, sizes fixed at run time.
#[derive(Debug, Clone)]
pub struct ModalSummary {
    /// Natural frequencies ω_i [rad/s].
    pub omega: Vec<f64>,
    /// Dimensionless β_i l_f.
    pub lambda: Vec<f64>,
    /// Damping ratios ζ_i.
    pub zeta: Vec<f64>,
    /// φ_i(l_j): `[module j][mode i]`.
    pub phi_at_modules: Vec<Vec<f64>>,
    /// φ_i'(l_j): `[module j][mode i]`.
    pub dphi_at_modules: Vec<Vec<f64>>,
    /// φ_i(l_f).
    pub phi_tip: Vec<f64>,
    /// b_δm (m × K): column j = Φ(l_j)ᵀ cos θ_{t,j}.
    pub b_modal: Mat<f64>,
    /// A of eq. (10) with damping, state [δ̇; δ].
    pub a_state: Mat<f64>,
    /// A in the energy-scaled state [δ̇; Ω δ].
    pub a_energy: Mat<f64>,
    /// B = [b_δm; 0].
    pub b: Mat<f64>,
    /// Numerical rank of the controllability matrix (eq. 11).
    pub rank: usize,
    /// Theorem 1's conditions.
    pub conditions: Theorem1Conditions,
    /// Theorem 2's gramian; `None` when some mode has no damping.
    pub theorem2: Option<Theorem2Diagonal>,
}

impl ModalSummary {
    /// Number of modes m.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }
    /// Controllable (rank 2m).
    pub fn controllable(&self) -> bool {
        self.rank == 2 * self.modes()
    }
    /// Natural frequencies \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

fn summary_sized<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
) -> Result<ModalSummary, RvmError> {
    let (beam, ss) = core_model::<M, K, S>(spec, modules, spec.damping)?;
    let phi = beam.phi_at_modules()?;
    let dphi = beam.dphi_at_modules()?;
    let columns = |m: &SMatrix<f64, M, K>| -> Vec<Vec<f64>> {
        (0..K)
            .map(|j| m.column(j).iter().copied().collect())
            .collect()
    };
    let theorem2 = ss.theorem2_gramian().ok().map(|g| Theorem2Diagonal {
        state: g.state.iter().copied().collect(),
        energy: g.energy.iter().copied().collect(),
    });
    Ok(ModalSummary {
        omega: beam.omega().iter().copied().collect(),
        lambda: beam.lambda().iter().copied().collect(),
        zeta: ss.zeta().iter().copied().collect(),
        phi_at_modules: columns(&phi),
        dphi_at_modules: columns(&dphi),
        phi_tip: beam
            .values_at(spec.bar.length)?
            .phi
            .iter()
            .copied()
            .collect(),
        b_modal: to_faer(ss.b_modal()),
        a_state: to_faer(&ss.a_state()),
        a_energy: to_faer(&ss.a_energy()),
        b: to_faer(&ss.b()),
        rank: ss.controllability_rank(),
        conditions: ss.theorem1(),
        theorem2,
    })
}

/// The modal model (frequencies, shapes at the modules, A, B, rank, Theorem 1 and 2) of the
/// bar in `spec` carrying `modules` (1..=4) with `spec.modes` modes.
pub fn modal_summary(spec: &BarSpec, modules: &[RvmModule]) -> Result<ModalSummary, RvmError> {
    with_sizes!(spec.modes, modules.len(), summary_sized(spec, modules))
}

/// The gravity feed-forward of Sec. IV-A, sizes fixed at run time.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedforwardSummary {
    /// Thrusts λ_m \[N\] per module.
    pub thrusts: Vec<f64>,
    /// Equilibrium modal deflection δ_e.
    pub delta_e: Vec<f64>,
    /// Tip deflection without thrust \[m\] (linear modal model).
    pub tip_before: f64,
    /// Tip deflection with the feed-forward \[m\].
    pub tip_after: f64,
}

fn feedforward_sized<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
    bar_angle: f64,
    gravity: f64,
) -> Result<FeedforwardSummary, RvmError> {
    let (beam, _) = core_model::<M, K, S>(spec, modules, spec.damping)?;
    let ff = gravity_feedforward(&beam, bar_angle, gravity)?;
    Ok(FeedforwardSummary {
        thrusts: ff.thrusts.iter().copied().collect(),
        delta_e: ff.delta_e.iter().copied().collect(),
        tip_before: ff.tip_before,
        tip_after: ff.tip_after,
    })
}

/// Sec. IV-A feed-forward thrusts and equilibrium for the bar at `bar_angle` \[rad\].
pub fn feedforward(
    spec: &BarSpec,
    modules: &[RvmModule],
    bar_angle: f64,
    gravity: f64,
) -> Result<FeedforwardSummary, RvmError> {
    with_sizes!(
        spec.modes,
        modules.len(),
        feedforward_sized(spec, modules, bar_angle, gravity)
    )
}

/// The modes of the bar without modules: the clamped–free Euler–Bernoulli cantilever of
/// Sec. III-A (β_n l_f = 1.8751, 4.6941, …, ω_n = (β_n l_f)² √(EI / (ρA l_f⁴))), mass-normalised
/// under eq. (5). Controllability (eq. 11) and the gramians of Sec. IV-C need inputs, so they
/// have no meaning here.
#[derive(Debug, Clone, PartialEq)]
pub struct BareModes {
    /// Natural frequencies ω_i [rad/s].
    pub omega: Vec<f64>,
    /// Dimensionless β_i l_f.
    pub lambda: Vec<f64>,
    /// Damping ratios ζ_i of the bar's damping model.
    pub zeta: Vec<f64>,
    /// φ_i(l_f) [1/√kg].
    pub phi_tip: Vec<f64>,
}

impl BareModes {
    /// Natural frequencies \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

fn bare_sized<const M: usize>(spec: &BarSpec) -> Result<BareModes, RvmError> {
    spec.damping.validate()?;
    let beam = ModalBeam::<M, 0>::new(spec.bar, [])?;
    let omega: Vec<f64> = beam.omega().iter().copied().collect();
    Ok(BareModes {
        zeta: omega.iter().map(|w| spec.damping.ratio_at(*w)).collect(),
        lambda: beam.lambda().iter().copied().collect(),
        phi_tip: beam
            .values_at(spec.bar.length)?
            .phi
            .iter()
            .copied()
            .collect(),
        omega,
    })
}

/// The modes of the bar in `spec` without its modules (`spec.modes` of them, 1..=8).
pub fn bare_modes(spec: &BarSpec) -> Result<BareModes, RvmError> {
    match spec.modes {
        1 => bare_sized::<1>(spec),
        2 => bare_sized::<2>(spec),
        3 => bare_sized::<3>(spec),
        4 => bare_sized::<4>(spec),
        5 => bare_sized::<5>(spec),
        6 => bare_sized::<6>(spec),
        7 => bare_sized::<7>(spec),
        8 => bare_sized::<8>(spec),
        other => Err(RvmError::input(format!(
            "number of modes must be 1..=8, got {other}"
        ))),
    }
}
