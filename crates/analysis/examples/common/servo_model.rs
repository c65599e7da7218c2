//! The gimbal-servo models of issue 15, item 6, shared by `examples/servo_region.rs` and
//! `tests/fidelity_servo_region.rs` (included with `#[path]`): the actuator loop of eq. 38 with
//! delays, the source simulator's servo; the attitude loops are `aerolink_analysis::servo_region`'s.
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
// The attitude loops (D_conv, eq. 163, their 40 Hz sampling) live in the library since issue 16
// (the Python study draws them for any I_φ); re-exported so that `use servo_model::*` sees them.
#[allow(unused_imports)] // reason: each includer uses a part
pub use aerolink_analysis::servo_region::{
    conventional_attitude_polynomial, proposed_attitude_polynomial, sampled_attitude_loop,
    sampled_attitude_radius, AttitudeLoop, Method, CONTROL_RATE,
};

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
