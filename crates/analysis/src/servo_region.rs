//! The gimbal-servo region of a pose by the linear analysis of DRAGON Sec. 3.1.3 and App. C–D
//! (issue 15 item 6, issue 16 item 3): for a roll servo of natural frequency ω_n and damping
//! ratio ζ (eq. 13, `k_φp = ω_n²`, `k_φd = 2 ζ ω_n`) and a roll inertia I_φ, is the attitude
//! loop of the conventional or of the proposed method unstable?
//!
//! Three one-axis loops, on every body axis whose torque the roll angles carry (coupling
//! `c_a = Σ γ_{i,a} β_{i,a}` of eq. 157 from the core's `analyse_pose`, β from the allocation of
//! the pose — independent of the inertias and the servo):
//!
//! * **eq. 38** alone (the conventional actuator loop `s² + (k_φd − k') s + k_φp`,
//!   `k' = k_φp k_τd c I_φ`, eq. 39): the core's verdict, `aerolink dragon oscillation --map`'s
//!   `conventional_oscillates` ([`PoseRegion::actuator_unstable`]);
//! * **D_conv**, the conventional attitude loop with the servo, derived as App. D derives
//!   eq. 163 but with the whole PID torque through φ ([`conventional_attitude_polynomial`]);
//! * **eq. 163**, the proposed attitude loop (the D torque through λ,
//!   [`proposed_attitude_polynomial`]);
//!
//! each continuous (Routh–Hurwitz) or sampled at the controller's 40 Hz with a zero-order hold
//! and whole periods of latency ([`sampled_attitude_loop`]). The body inertia I_Σ cancels in
//! k' (docs: Fidelity, item 6), so the verdicts depend on I_φ only through `c I_φ`.

use aerolink_core::control::oscillation::analyse_pose;
use aerolink_core::control::pose::PoseGains;
use aerolink_core::multilink::{JointAngles, RobotModel};
use aerolink_core::stability::{analyse, routh_hurwitz, GainSet, Polynomial};
use nalgebra::{DMatrix, Matrix3};

/// The paper-era controller's rate (the whole attitude loop and the servo commands) \[Hz\].
pub const CONTROL_RATE: f64 = 40.0;

/// The gains and coupling of the one-axis attitude loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLoop {
    /// Servo k_φp = ω_n² [1/s²] (eq. 13).
    pub k_p: f64,
    /// Servo k_φd = 2 ζ ω_n [1/s] (eq. 13).
    pub k_d: f64,
    /// Attitude P gain k_τp [1/s²] (eq. 26, Table 2).
    pub k_tau_p: f64,
    /// Attitude I gain k_τi [1/s³].
    pub k_tau_i: f64,
    /// Attitude D gain k_τd [1/s].
    pub k_tau_d: f64,
    /// c I_φ \[s²\] (eq. 157, 168): roll inertia coupling, c = Σ γ_i β_i [rad/(N m)].
    pub c_i_phi: f64,
}

/// The conventional method's attitude loop with the servo, derived as App. D derives eq. 163
/// but with the whole PID torque through φ: the body `I_Σ s² θ = S(s) (1 − c I_φ s²) u`,
/// `S = k_p / (s² + k_d s + k_p)`, `u = −I_Σ (k_τp + k_τi/s + k_τd s) θ`, so
/// `s³ (s² + k_d s + k_p) + k_p (k_τd s² + k_τp s + k_τi)(1 − c I_φ s²)`, descending:
/// `[1, k_d − k_p k_τd c I_φ, k_p − k_p k_τp c I_φ, k_p (k_τd − k_τi c I_φ), k_p k_τp,
/// k_p k_τi]`. Its s⁴ coefficient is eq. 38's `k_φd − k'` with `k' = k_φp k_τd c I_φ` (eq. 39).
pub fn conventional_attitude_polynomial(
    l: &AttitudeLoop,
) -> Result<Polynomial, aerolink_core::Error> {
    let ci = l.c_i_phi;
    Polynomial::from_descending(&[
        1.0,
        l.k_d - l.k_p * l.k_tau_d * ci,
        l.k_p - l.k_p * l.k_tau_p * ci,
        l.k_p * (l.k_tau_d - l.k_tau_i * ci),
        l.k_p * l.k_tau_p,
        l.k_p * l.k_tau_i,
    ])
}

/// The proposed method's attitude loop, eq. 162–163 written out (the D torque through λ, no
/// servo): `s⁵ + (k_d + k_τd) s⁴ + (k_p + k_τd k_d − k_p c I_φ k_τp) s³ +
/// k_p (k_τd − c I_φ k_τi) s² + k_p k_τp s + k_p k_τi`.
pub fn proposed_attitude_polynomial(l: &AttitudeLoop) -> Result<Polynomial, aerolink_core::Error> {
    let ci = l.c_i_phi;
    Polynomial::from_descending(&[
        1.0,
        l.k_d + l.k_tau_d,
        l.k_p + l.k_tau_d * l.k_d - l.k_p * ci * l.k_tau_p,
        l.k_p * (l.k_tau_d - ci * l.k_tau_i),
        l.k_p * l.k_tau_p,
        l.k_p * l.k_tau_i,
    ])
}

/// Which method's attitude loop is analysed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// PID torque through φ (servo) only (DRAGON Sec. 3.1).
    Conventional,
    /// P and I through φ (servo), D through λ (instantaneous) — Sec. 3.2.
    Proposed,
}

/// Which form of the one-axis loop a verdict is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Continuous (Routh–Hurwitz).
    Continuous,
    /// Sampled at [`CONTROL_RATE`] (ZOH) with this many periods of latency (spectral radius ≥ 1).
    Sampled(usize),
}

/// Closed-loop transition matrix of the one-axis attitude loop sampled at period T (ZOH):
/// plant `x = [θ, θ̇, v, v̇]` (v = the torque φ realises, per unit I_Σ),
/// `v̈ = k_p (u − v) − k_d v̇`, `θ̈ = v − c I_φ v̈ + w` (eq. 33: the roll inertia's reaction),
/// the servo command u and the direct torque w held over a period; the controller samples θ,
/// θ̇ (gyro), integrates `z_{k+1} = z_k + T θ_k`, and sends `u = −k_τp θ − k_τi z − k_τd θ̇`,
/// w = 0 (conventional) or `u = −k_τp θ − k_τi z`, `w = −k_τd θ̇` (proposed), `latency`
/// periods late. State `[x, z, (u, w) delayed …]`, size 5 + 2 `latency`.
pub fn sampled_attitude_loop(
    l: &AttitudeLoop,
    method: Method,
    period: f64,
    latency: usize,
) -> DMatrix<f64> {
    let ci = l.c_i_phi;
    // Continuous [x; (u, w)] augmented for the ZOH exponential (6 × 6).
    let mut m = DMatrix::<f64>::zeros(6, 6);
    m[(0, 1)] = 1.0;
    // θ̈ = v − cI (k_p (u − v) − k_d v̇) + w
    m[(1, 2)] = 1.0 + ci * l.k_p;
    m[(1, 3)] = ci * l.k_d;
    m[(1, 4)] = -ci * l.k_p;
    m[(1, 5)] = 1.0;
    m[(2, 3)] = 1.0;
    m[(3, 2)] = -l.k_p;
    m[(3, 3)] = -l.k_d;
    m[(3, 4)] = l.k_p;
    let e = (m * period).exp();
    let phi = e.view((0, 0), (4, 4)).into_owned();
    let gamma = e.view((0, 4), (4, 2)).into_owned();
    // Controller: (u, w) = K [θ, θ̇, v, v̇, z].
    let mut k = DMatrix::<f64>::zeros(2, 5);
    k[(0, 0)] = -l.k_tau_p;
    k[(0, 4)] = -l.k_tau_i;
    match method {
        Method::Conventional => k[(0, 1)] = -l.k_tau_d,
        Method::Proposed => k[(1, 1)] = -l.k_tau_d,
    }
    let n = 5 + 2 * latency;
    let mut a = DMatrix::<f64>::zeros(n, n);
    a.view_mut((0, 0), (4, 4)).copy_from(&phi);
    // z_{k+1} = z_k + T θ_k
    a[(4, 4)] = 1.0;
    a[(4, 0)] = period;
    if latency == 0 {
        let gk = &gamma * &k;
        let mut top = a.view_mut((0, 0), (4, 5));
        top += gk;
    } else {
        // x_{k+1} = Φ x_k + Γ (u, w)_{k−latency}; register [(u, w)_{k−1}, …, (u, w)_{k−latency}].
        a.view_mut((0, n - 2), (4, 2)).copy_from(&gamma);
        a.view_mut((5, 0), (2, 5)).copy_from(&k);
        for j in 1..latency {
            let (r, c) = (5 + 2 * j, 5 + 2 * (j - 1));
            a[(r, c)] = 1.0;
            a[(r + 1, c + 1)] = 1.0;
        }
    }
    a
}

/// Spectral radius of [`sampled_attitude_loop`] (< 1: stable; NaN inputs give NaN, which
/// [`PoseRegion::unstable`] reads as unstable).
pub fn sampled_attitude_radius(
    l: &AttitudeLoop,
    method: Method,
    period: f64,
    latency: usize,
) -> f64 {
    sampled_attitude_loop(l, method, period, latency)
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Step of the ζ grid of [`PoseRegion::boundary`] (the boundary tables of docs/src/fidelity.md).
pub const ZETA_STEP: f64 = 0.005;
/// Largest ζ of that grid (300 steps).
pub const ZETA_MAX: f64 = 1.5;

/// A pose (q, attitude `{W}R_{CoG}`), the pose gains (Table 2) and a roll inertia I_φ \[kg m²\]:
/// the couplings of the axes whose torque φ carries, and the verdicts of the module
/// documentation per servo (ω_n, ζ).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseRegion {
    /// The pose gains (the controller's, Table 2 by default).
    pub gains: PoseGains,
    /// I_φ \[kg m²\].
    pub i_phi: f64,
    /// (axis, c_a [rad/(N m)]) of the axes with c ≠ 0 (eq. 157).
    pub couplings: Vec<(usize, f64)>,
}

impl PoseRegion {
    /// The couplings of `model` in pose `q` with attitude `attitude` (core's `analyse_pose`)
    /// for the roll inertia `i_phi` \[kg m²\]. Errors (core's) on a pose out of the joint limits,
    /// a non-finite or negative `i_phi`, or an allocation that fails.
    pub fn new<const N: usize>(
        model: &RobotModel<N>,
        q: &JointAngles<N>,
        attitude: &Matrix3<f64>,
        gains: PoseGains,
        i_phi: f64,
    ) -> Result<Self, aerolink_core::Error> {
        if !(i_phi.is_finite() && i_phi >= 0.0) {
            return Err(aerolink_core::Error::InvalidParameter {
                what: "roll inertia I_phi must be a finite number >= 0",
                index: 0,
                value: i_phi,
            });
        }
        let probe = analyse_pose(model, q, attitude, &gains, 625.0, 35.0, i_phi)?;
        let couplings = probe
            .axes
            .iter()
            .enumerate()
            .filter(|(_, a)| a.coupling.abs() > 1e-9)
            .map(|(i, a)| (i, a.coupling))
            .collect();
        Ok(Self {
            gains,
            i_phi,
            couplings,
        })
    }

    /// The Fig. 6(c) pose of the built-in quad (normal form, `Rx(π/2) Rz(π/4)`) with Table 2's
    /// gains and the roll inertia `i_phi` \[kg m²\].
    pub fn quad_fig6c(i_phi: f64) -> Result<Self, aerolink_core::Error> {
        use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
        let model = RobotModel::new(aerolink_core::multilink::DRAGON_QUAD)?;
        let q = JointAngles::from_slice(&NORMAL_FORM)?;
        Self::new(&model, &q, &fig6c_attitude(), PoseGains::default(), i_phi)
    }

    fn axis_gains(&self, axis: usize) -> (f64, f64, f64) {
        let g = &self.gains;
        let pick = |v: &nalgebra::Vector3<f64>| v.get(axis).copied().unwrap_or(0.0);
        (pick(&g.ktau_p), pick(&g.ktau_i), pick(&g.ktau_d))
    }

    /// The one-axis loop of `axis` with coupling `c` and the servo (ω_n `w`, ζ `z`).
    pub fn attitude_loop(&self, w: f64, z: f64, axis: usize, c: f64) -> AttitudeLoop {
        let (k_tau_p, k_tau_i, k_tau_d) = self.axis_gains(axis);
        AttitudeLoop {
            k_p: w * w,
            k_d: 2.0 * z * w,
            k_tau_p,
            k_tau_i,
            k_tau_d,
            c_i_phi: c * self.i_phi,
        }
    }

    /// True when `method`'s attitude loop (D_conv or eq. 163) is unstable on some coupled axis
    /// with the servo k_φ,p = ω_n², k_φ,d = 2 ζ ω_n (`w` [rad/s], `z`), in `form`.
    pub fn unstable(&self, method: Method, w: f64, z: f64, form: Form) -> bool {
        self.couplings.iter().any(|&(axis, c)| {
            let l = self.attitude_loop(w, z, axis, c);
            match form {
                Form::Continuous => {
                    let p = match method {
                        Method::Conventional => conventional_attitude_polynomial(&l),
                        Method::Proposed => proposed_attitude_polynomial(&l),
                    };
                    p.map(|p| !routh_hurwitz(&p).stable).unwrap_or(true)
                }
                Form::Sampled(latency) => {
                    let r = sampled_attitude_radius(&l, method, 1.0 / CONTROL_RATE, latency);
                    r.is_nan() || r >= 1.0
                }
            }
        })
    }

    /// True when eq. 38 alone (the conventional actuator loop, k' of eq. 39) is unstable on some
    /// coupled axis: the core's `stability::analyse` with β per unit acceleration `c I_Σ` (the
    /// verdict `conventional_oscillates` of `analyse_pose` and `dragon oscillation --map`).
    pub fn actuator_unstable(&self, w: f64, z: f64) -> bool {
        self.couplings.iter().any(|&(axis, c)| {
            let (k_tau_p, k_tau_i, k_tau_d) = self.axis_gains(axis);
            let set = GainSet {
                k_phi_p: w * w,
                k_phi_d: 2.0 * z * w,
                k_tau_p,
                k_tau_i,
                k_tau_d,
                ..GainSet::default()
            };
            // I_Σ cancels in k' = k_φp k_τd (c I_Σ) I_φ / I_Σ; 1 stands for it.
            analyse(&set, c, self.i_phi, 1.0, c * self.i_phi)
                .map(|r| !r.conventional_actuator_stable)
                .unwrap_or(true)
        })
    }

    /// The largest ζ of the grid `ZETA_STEP, 2 ZETA_STEP, …, ZETA_MAX` at which `unstable(z)`
    /// holds (0: stable on the whole grid).
    fn largest_unstable(unstable: impl Fn(f64) -> bool) -> f64 {
        let steps = (ZETA_MAX / ZETA_STEP).round() as usize;
        (1..=steps)
            .map(|k| ZETA_STEP * k as f64)
            .filter(|&z| unstable(z))
            .fold(0.0, f64::max)
    }

    /// The largest ζ of the 0.005 grid (0.005 … 1.5) at which `method` is unstable in `form`
    /// at ω_n = `w` (0: stable on the whole grid) — the boundary tables of docs/src/fidelity.md.
    pub fn boundary(&self, method: Method, w: f64, form: Form) -> f64 {
        Self::largest_unstable(|z| self.unstable(method, w, z, form))
    }

    /// [`Self::boundary`] of eq. 38 alone ([`Self::actuator_unstable`]); in closed form
    /// `ζ* = ω_n k_τd max_a(c_a) I_φ / 2` rounded down to the grid.
    pub fn actuator_boundary(&self, w: f64) -> f64 {
        Self::largest_unstable(|z| self.actuator_unstable(w, z))
    }

    /// The smallest I_φ \[kg m²\] at which eq. 38 loses its damping with the servo (ω_n `w`,
    /// ζ `z`) on some coupled axis, `k_φd = k_φp k_τd c I_φ` (DRAGON (38)–(39), the core's
    /// `critical_roll_inertia` with β = c I_Σ): `2 ζ / (ω_n k_τd c)`; +∞ when no axis couples.
    pub fn critical_roll_inertia(&self, w: f64, z: f64) -> f64 {
        self.couplings
            .iter()
            .map(|&(axis, c)| {
                let (.., k_tau_d) = self.axis_gains(axis);
                let set = GainSet {
                    k_phi_p: w * w,
                    k_phi_d: 2.0 * z * w,
                    k_tau_d,
                    ..GainSet::default()
                };
                aerolink_core::stability::critical_roll_inertia(&set, c, 1.0)
                    .unwrap_or(f64::INFINITY)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn eq38_boundary_and_critical_inertia_are_the_closed_form_of_the_coupling() {
        let r = PoseRegion::quad_fig6c(5.68e-3).unwrap();
        let c = r.couplings.iter().map(|&(_, c)| c).fold(0.0, f64::max);
        assert!(c > 0.0);
        let k_tau_d = PoseGains::default().ktau_d.x;
        for w in [25.0, 94.0, 250.0] {
            let exact = w * k_tau_d * c * r.i_phi / 2.0;
            let grid = r.actuator_boundary(w);
            assert!(
                grid <= exact + 1e-12 && exact - grid < ZETA_STEP,
                "{w}: {grid} vs {exact}"
            );
            let critical = r.critical_roll_inertia(w, 0.1);
            assert!((critical - 0.2 / (w * k_tau_d * c)).abs() < 1e-9 * critical);
        }
    }

    #[test]
    fn the_region_grows_with_the_roll_inertia_and_refuses_a_bad_one() {
        let small = PoseRegion::quad_fig6c(5.68e-3).unwrap();
        let large = PoseRegion::quad_fig6c(5.68e-2).unwrap();
        for w in [25.0, 94.0] {
            for form in [Form::Continuous, Form::Sampled(1)] {
                let (a, b) = (
                    small.boundary(Method::Conventional, w, form),
                    large.boundary(Method::Conventional, w, form),
                );
                assert!(b > a, "{w} {form:?}: {a} → {b}");
            }
        }
        assert!(PoseRegion::quad_fig6c(f64::NAN).is_err());
        assert!(PoseRegion::quad_fig6c(-1.0).is_err());
    }
}
