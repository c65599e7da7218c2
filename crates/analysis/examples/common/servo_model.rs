//! The gimbal-servo models of issue 15, item 6, shared by `examples/servo_region.rs` and
//! `tests/fidelity_servo_region.rs` (included with `#[path]`).
//!
//! The conventional actuator loop of DRAGON (38)–(39) is `φ̈ + k_φd φ̇ + k_φp φ = k_φp φ^des`
//! with the D term feeding back `φ^des ∋ (k'/k_φp) φ̇` (the roll inertia's reaction on the body
//! rate, eq. 33–35), i.e. the denominator `s² + (k_φd − k') s + k_φp`. Here the command is
//! also delayed: continuously by τ (Padé (2,2)), or sampled at the controller rate (period T,
//! zero-order hold, `d` whole periods of latency), the servo's own loop staying continuous.
#![allow(dead_code)]

use aerolink_core::stability::{routh_hurwitz, Polynomial};
use nalgebra::DMatrix;

/// Gazebo effort PID of the gimbals (`paper_era_2021.servos.gimbals.sim_pid`,
/// dragon_quad.json) [N m/rad]; its i = 0.01 is inactive (no i_clamp).
pub const SIM_P: f64 = 50.0;
/// Its D gain [N m s/rad].
pub const SIM_D: f64 = 0.0;
/// URDF joint damping of gimbal{i}_roll (`gazebo_damping`) [N m s/rad].
pub const URDF_DAMPING: f64 = 0.1;
/// The paper-era controller's rate (the whole attitude loop and the servo commands) \[Hz\].
pub const CONTROL_RATE: f64 = 40.0;

/// Inertia of everything distal to gimbal{i}_roll about its axis (x of the roll frame), from
/// the paper-era URDF numbers of dragon_quad.json: roll module (m 0.4578, CoG (−0.02767,
/// 0.00042, 0.01523), ixx 0.0004) and pitch module with both EDFs (m 0.4235, CoG (0, 0.00046,
/// −0.0073) in the pitch frame, which sits 0.037 m along the roll frame's z, ixx 0.0048)
/// [kg m²] (parallel-axis theorem).
pub fn urdf_roll_inertia() -> f64 {
    let roll = 0.0004 + 0.4578 * (0.00042f64.powi(2) + 0.01523f64.powi(2));
    let pitch = 0.0048 + 0.4235 * (0.00046f64.powi(2) + (0.037f64 - 0.0073).powi(2));
    roll + pitch
}

/// (ω_n, ζ) of `I φ̈ = p (φ_ref − φ) − (d + c) φ̇`: `ω_n = √(p/I)`, `ζ = (d + c) / (2 √(p I))`.
pub fn effort_pid_servo(p: f64, d: f64, damping: f64, inertia: f64) -> (f64, f64) {
    (
        (p / inertia).sqrt(),
        (d + damping) / (2.0 * (p * inertia).sqrt()),
    )
}

/// `(s² + k_d s + k_p)(b s² + a s + 1) − k' s (b s² − a s + 1)`, a = τ/2, b = τ²/12: eq. 38's
/// denominator with the command delayed by τ, e^{−sτ} ≈ (1 − a s + b s²)/(1 + a s + b s²).
/// τ = 0 gives `s² + (k_d − k') s + k_p`. Valid while the loop's frequencies ω satisfy
/// ω τ ≲ 3 (the (2,2) approximant's phase error stays below ~10°).
pub fn pade_actuator_polynomial(
    k_p: f64,
    k_d: f64,
    k_prime: f64,
    tau: f64,
) -> Result<Polynomial, aerolink_core::Error> {
    if tau <= 0.0 {
        return Polynomial::from_descending(&[1.0, k_d - k_prime, k_p]);
    }
    let (a, b) = (tau / 2.0, tau * tau / 12.0);
    Polynomial::from_descending(&[
        b,
        a + k_d * b - k_prime * b,
        1.0 + k_d * a + k_p * b + k_prime * a,
        k_d + k_p * a - k_prime,
        k_p,
    ])
}

/// Routh–Hurwitz on [`pade_actuator_polynomial`].
pub fn pade_stable(k_p: f64, k_d: f64, k_prime: f64, tau: f64) -> bool {
    pade_actuator_polynomial(k_p, k_d, k_prime, tau)
        .map(|p| routh_hurwitz(&p).stable)
        .unwrap_or(false)
}

/// Exact discretisation (ZOH, period T) of the servo `ẋ = A x + B u`, x = [φ, φ̇],
/// A = [[0, 1], [−k_p, −k_d]], B = [0, k_p]: (Φ, Γ) from the exponential of the augmented
/// matrix [[A, B], [0, 0]] T.
pub fn discretise(k_p: f64, k_d: f64, period: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut m = DMatrix::<f64>::zeros(3, 3);
    m[(0, 1)] = period;
    m[(1, 0)] = -k_p * period;
    m[(1, 1)] = -k_d * period;
    m[(1, 2)] = k_p * period;
    let e = m.exp();
    (
        e.view((0, 0), (2, 2)).into_owned(),
        e.view((0, 2), (2, 1)).into_owned(),
    )
}

/// Closed-loop transition matrix of the sampled conventional loop: the controller samples φ̇ at
/// t_k, commands `u_k = (k'/k_p) φ̇_k`, which reaches the servo `latency` periods later and is
/// held for one period. State `[φ, φ̇, u_{k−1}, …, u_{k−latency}]`.
pub fn sampled_closed_loop(
    k_p: f64,
    k_d: f64,
    k_prime: f64,
    period: f64,
    latency: usize,
) -> DMatrix<f64> {
    let (phi, gamma) = discretise(k_p, k_d, period);
    let n = 2 + latency;
    let mut a = DMatrix::<f64>::zeros(n, n);
    let g = k_prime / k_p;
    a.view_mut((0, 0), (2, 2)).copy_from(&phi);
    if latency == 0 {
        // x_{k+1} = Φ x_k + Γ g φ̇_k
        for r in 0..2 {
            a[(r, 1)] += gamma[(r, 0)] * g;
        }
    } else {
        // x_{k+1} = Φ x_k + Γ u_{k−latency}; u_k = g φ̇_k enters the shift register.
        for r in 0..2 {
            a[(r, n - 1)] = gamma[(r, 0)];
        }
        a[(2, 1)] = g;
        for k in 3..n {
            a[(k, k - 1)] = 1.0;
        }
    }
    a
}

/// Spectral radius of [`sampled_closed_loop`] (< 1: stable).
pub fn sampled_spectral_radius(
    k_p: f64,
    k_d: f64,
    k_prime: f64,
    period: f64,
    latency: usize,
) -> f64 {
    sampled_closed_loop(k_p, k_d, k_prime, period, latency)
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// The gains and coupling of the one-axis attitude loop.
#[derive(Debug, Clone, Copy)]
pub struct AttitudeLoop {
    /// Servo k_φp = ω_n² [1/s²].
    pub k_p: f64,
    /// Servo k_φd = 2 ζ ω_n [1/s].
    pub k_d: f64,
    /// Attitude P gain k_τp [1/s²] (Table 2).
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
/// k_p k_τi]`. Its s⁴ coefficient is eq. 38's `k_φd − k'` with `k' = k_φp k_τd c I_φ`.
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

/// Which method's attitude loop is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// PID torque through φ (servo) only.
    Conventional,
    /// P and I through φ (servo), D through λ (instantaneous) — Sec. 3.2.
    Proposed,
}

/// Closed-loop transition matrix of the one-axis attitude loop sampled at period T (ZOH):
/// plant `x = [θ, θ̇, v, v̇]` (v = the torque φ realises, per unit I_Σ),
/// `v̈ = k_p (u − v) − k_d v̇`, `θ̈ = v − c I_φ v̈ + w` (eq. 33: the roll inertia's reaction),
/// the servo command u and the direct torque w held over a period; the controller samples θ,
/// θ̇ (gyro), integrates `z_{k+1} = z_k + T θ_k`, and sends `u = −k_τp θ − k_τi z − k_τd θ̇`,
/// w = 0 (conventional) or `u = −k_τp θ − k_τi z`, `w = −k_τd θ̇` (proposed), `latency`
/// periods late. State `[x, z, (u, w) delayed …]`.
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

/// Spectral radius of [`sampled_attitude_loop`] (< 1: stable).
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
