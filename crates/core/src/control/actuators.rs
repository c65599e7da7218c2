//! Actuator models of the DRAGON paper, Sec. 2.3 (eq. 11–15): the rotor's first-order response,
//! the gimbal servo's second-order PD response, the gimbal roll inertia, and a rate-limited joint
//! target generator for the slow joint servos.
//!
//! The core owns these models so that the simulator, the benches and the stability analysis use
//! the same maths. Every step is an exact discretisation for a command held constant over `dt`
//! (zero-order hold), so the result does not depend on how a simulator splits its time steps.

use nalgebra::ComplexField;

use crate::error::check_finite;
use crate::Error;

/// Time constant \[s\] equivalent to the source simulator's rotor lag `f ← 0.9 f + 0.1 f_cmd` per
/// 1 ms step (`data/dragon_quad.json`, `simulation.rotor_model`): `T = −1 ms / ln 0.9`.
pub const SOURCE_SIM_ROTOR_TIME_CONSTANT: f64 = 9.491221581029906e-3;

/// Stiffness of the simulated joint servos [N m/rad]: the position servo that holds each link
/// joint at its (speed-limited) reference, in the rapier world and in the MJCF export, so that
/// both engines model the same servo. Its torque is clamped at the joint's `max_torque`.
pub const SIM_JOINT_SERVO_STIFFNESS: f64 = 1000.0;

/// Damping of the simulated joint servos [N m s/rad] (see [`SIM_JOINT_SERVO_STIFFNESS`]).
pub const SIM_JOINT_SERVO_DAMPING: f64 = 20.0;

/// Which rotor quantity lags behind its command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RotorLag {
    /// The thrust itself follows a first-order lag, `λ̇ = (λ^des − λ) / T_Ω` (the linearisation of
    /// eq. 11–12 about a hovering speed; what the source simulator does). Default.
    #[default]
    Thrust,
    /// The rotor speed follows eq. 12, `Ω̇ = (Ω^des − Ω) / T_Ω`, and the thrust is eq. 11,
    /// `λ = c_F Ω²`, with `Ω^des = √(λ^des / c_F)`.
    Speed {
        /// Speed-to-force ratio c_F \[N s²/rad²\], > 0.
        c_f: f64,
    },
}

/// Parameters of one rotor (eq. 11–12). For DRAGON a "rotor" is the dual-EDF module of one link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorParams {
    /// Time constant T_Ω of the lag \[s\], ≥ 0; default 0.0 (instantaneous, the paper's
    /// approximation λ ≈ λ^des, Sec. 2.3.1). The source simulator's value is
    /// [`SOURCE_SIM_ROTOR_TIME_CONSTANT`].
    pub time_constant: f64,
    /// Smallest thrust λ_min \[N\]; default 2.0 (`min_force` of the source robot description).
    pub thrust_min: f64,
    /// Largest thrust λ_max \[N\]; default 30.0 (`max_force`, paper Table 2 f̄ = 30).
    pub thrust_max: f64,
    /// Which quantity lags; default [`RotorLag::Thrust`].
    pub lag: RotorLag,
}

impl Default for RotorParams {
    fn default() -> Self {
        Self {
            time_constant: 0.0,
            thrust_min: 2.0,
            thrust_max: 30.0,
            lag: RotorLag::Thrust,
        }
    }
}

impl RotorParams {
    /// Checks `T_Ω ≥ 0`, `λ_min ≤ λ_max` (finite), and for [`RotorLag::Speed`] `c_F > 0` and
    /// `λ_min ≥ 0`.
    pub fn validate(&self) -> Result<(), Error> {
        check_finite(
            "rotor parameters [T, thrust_min, thrust_max]",
            &[self.time_constant, self.thrust_min, self.thrust_max],
        )?;
        if self.time_constant < 0.0 {
            return Err(Error::InvalidParameter {
                what: "rotor time constant: must be >= 0",
                index: 0,
                value: self.time_constant,
            });
        }
        if self.thrust_min > self.thrust_max {
            return Err(Error::InvalidParameter {
                what: "rotor thrust_min: must be <= thrust_max",
                index: 0,
                value: self.thrust_min,
            });
        }
        if let RotorLag::Speed { c_f } = self.lag {
            if !(c_f.is_finite() && c_f > 0.0) {
                return Err(Error::InvalidParameter {
                    what: "rotor c_F: must be finite and > 0",
                    index: 0,
                    value: c_f,
                });
            }
            if self.thrust_min < 0.0 {
                return Err(Error::InvalidParameter {
                    what: "rotor thrust_min: must be >= 0 with a speed lag (λ = c_F Ω²)",
                    index: 0,
                    value: self.thrust_min,
                });
            }
        }
        Ok(())
    }
}

/// Result of one [`RotorModel::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorStep {
    /// Thrust λ at the end of the step \[N\], always within `[thrust_min, thrust_max]`.
    pub thrust: f64,
    /// The command was outside `[thrust_min, thrust_max]` and was clamped.
    pub saturated: bool,
}

/// A rotor with its lag state (eq. 11–12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorModel {
    params: RotorParams,
    /// Thrust λ \[N\].
    thrust: f64,
}

impl RotorModel {
    /// A rotor at thrust `initial_thrust` (clamped to the thrust range) with validated `params`.
    pub fn new(params: RotorParams, initial_thrust: f64) -> Result<Self, Error> {
        params.validate()?;
        let mut rotor = Self {
            params,
            thrust: 0.0,
        };
        rotor.reset(initial_thrust)?;
        Ok(rotor)
    }

    /// The parameters.
    pub fn params(&self) -> &RotorParams {
        &self.params
    }

    /// Current thrust λ \[N\].
    pub fn thrust(&self) -> f64 {
        self.thrust
    }

    /// Current rotor speed Ω = √(λ / c_F) \[rad/s\] for [`RotorLag::Speed`], `None` otherwise.
    pub fn speed(&self) -> Option<f64> {
        match self.params.lag {
            RotorLag::Thrust => None,
            RotorLag::Speed { c_f } => Some(crate::math::sqrt(self.thrust / c_f)),
        }
    }

    /// Sets the thrust (clamped to the thrust range); errors on a non-finite value.
    pub fn reset(&mut self, thrust: f64) -> Result<(), Error> {
        check_finite("rotor thrust", &[thrust])?;
        self.thrust = thrust
            .max(self.params.thrust_min)
            .min(self.params.thrust_max);
        Ok(())
    }

    /// Advances the rotor by `dt` \[s\] (> 0) with the thrust command `command` \[N\] held constant:
    /// the command is clamped to `[thrust_min, thrust_max]` (flagged in
    /// [`RotorStep::saturated`]) and the lag is integrated exactly, `x ← x_c + (x − x_c) e^{−dt/T}`
    /// with `x = λ` ([`RotorLag::Thrust`]) or `x = Ω` ([`RotorLag::Speed`], eq. 12, then eq. 11).
    /// A NaN/∞ command or a bad `dt` is refused and the state is left unchanged.
    pub fn step(&mut self, command: f64, dt: f64) -> Result<RotorStep, Error> {
        check_finite("rotor thrust command", &[command])?;
        check_finite("rotor dt", &[dt])?;
        if dt <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "rotor dt: must be > 0",
                index: 0,
                value: dt,
            });
        }
        let p = &self.params;
        let target = command.max(p.thrust_min).min(p.thrust_max);
        let saturated = target != command;
        let decay = if p.time_constant > 0.0 {
            ComplexField::exp(-dt / p.time_constant)
        } else {
            0.0
        };
        let thrust = match p.lag {
            RotorLag::Thrust => target + (self.thrust - target) * decay,
            RotorLag::Speed { c_f } => {
                let omega = crate::math::sqrt(self.thrust / c_f);
                let omega_des = crate::math::sqrt(target / c_f);
                let omega = omega_des + (omega - omega_des) * decay;
                c_f * omega * omega
            }
        };
        // Between the old thrust and the target, both in range; clamp off rounding.
        let thrust = thrust.max(p.thrust_min).min(p.thrust_max);
        if !thrust.is_finite() {
            return Err(Error::NumericalFailure {
                what: "rotor model step",
            });
        }
        self.thrust = thrust;
        Ok(RotorStep { thrust, saturated })
    }
}

/// Natural frequency of the default gimbal servo \[rad/s\] (assumption, see [`ServoParams`]).
pub const DEFAULT_SERVO_NATURAL_FREQUENCY: f64 = 25.0;
/// Damping ratio of the default gimbal servo \[-\] (assumption, see [`ServoParams`]).
pub const DEFAULT_SERVO_DAMPING_RATIO: f64 = 0.7;

pub use crate::multilink::model::roll_inertia;

/// Parameters of a position servo with PD control (eq. 13, and eq. 14 for θ):
/// `I φ̈ = τ = I (k_p (φ^des − φ) − k_d φ̇)`. (Eq. 14 prints `θ̈` in the D term; it is `θ̇`.)
///
/// The paper does not give k_φ,p and k_φ,d. **Assumption:** a well-damped servo with natural
/// frequency ω_n = [`DEFAULT_SERVO_NATURAL_FREQUENCY`] = 25 rad/s and damping ratio
/// ζ = [`DEFAULT_SERVO_DAMPING_RATIO`] = 0.7, i.e. `k_p = ω_n² = 625`, `k_d = 2 ζ ω_n = 35`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoParams {
    /// P gain k_p \[1/s²\], > 0; default 625 (= 25², assumption).
    pub kp: f64,
    /// D gain k_d \[1/s\], ≥ 0; default 35 (= 2·0.7·25, assumption).
    pub kd: f64,
    /// Inertia about the servo axis \[kg m²\], ≥ 0; default I_φ = 2 m l² (eq. 15) with the
    /// source robot's gimbal pitch module (0.4235 kg, i.e. 0.21175 kg per EDF) at l = 0.1115 m:
    /// 5.2654e-3 kg m².
    pub inertia: f64,
}

impl Default for ServoParams {
    fn default() -> Self {
        Self {
            kp: DEFAULT_SERVO_NATURAL_FREQUENCY * DEFAULT_SERVO_NATURAL_FREQUENCY,
            kd: 2.0 * DEFAULT_SERVO_DAMPING_RATIO * DEFAULT_SERVO_NATURAL_FREQUENCY,
            inertia: 2.0 * 0.21175 * 0.1115 * 0.1115,
        }
    }
}

/// `(C(t), S(t))` with `C'' = −μC`, `C(0) = 1`, `C'(0) = 0`, `S = ∫C`, i.e. `cos(√μ t)`,
/// `sin(√μ t)/√μ` for μ > 0, `cosh`, `sinh/√−μ` for μ < 0 and `(1, t)` for μ = 0, all multiplied
/// by `e^{−σt}`. A series is used near μ t² = 0 (no division by a small frequency) and the
/// overdamped case is written with decaying exponentials only (no overflow).
fn damped_basis(mu: f64, sigma: f64, t: f64) -> (f64, f64) {
    let z = mu * t * t;
    if z.abs() < 1e-2 {
        let c = 1.0 - z / 2.0 + z * z / 24.0 - z * z * z / 720.0;
        let s = t * (1.0 - z / 6.0 + z * z / 120.0 - z * z * z / 5040.0);
        let e = ComplexField::exp(-sigma * t);
        (e * c, e * s)
    } else if mu > 0.0 {
        let w = crate::math::sqrt(mu);
        let (sn, cs) = crate::math::libm_sincos(w * t);
        let e = ComplexField::exp(-sigma * t);
        (e * cs, e * sn / w)
    } else {
        let b = crate::math::sqrt(-mu);
        let slow = ComplexField::exp(-(sigma - b) * t);
        let fast = ComplexField::exp(-(sigma + b) * t);
        (0.5 * (slow + fast), 0.5 * (slow - fast) / b)
    }
}

impl ServoParams {
    /// Checks `k_p > 0`, `k_d ≥ 0`, inertia ≥ 0, all finite.
    pub fn validate(&self) -> Result<(), Error> {
        check_finite(
            "servo parameters [kp, kd, inertia]",
            &[self.kp, self.kd, self.inertia],
        )?;
        if self.kp <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "servo kp: must be > 0",
                index: 0,
                value: self.kp,
            });
        }
        if self.kd < 0.0 {
            return Err(Error::InvalidParameter {
                what: "servo kd: must be >= 0",
                index: 1,
                value: self.kd,
            });
        }
        if self.inertia < 0.0 {
            return Err(Error::InvalidParameter {
                what: "servo inertia: must be >= 0",
                index: 2,
                value: self.inertia,
            });
        }
        Ok(())
    }

    /// Natural frequency ω_n = √k_p \[rad/s\].
    pub fn natural_frequency(&self) -> f64 {
        crate::math::sqrt(self.kp)
    }

    /// Damping ratio ζ = k_d / (2 √k_p) \[-\] (0 if k_p ≤ 0).
    pub fn damping_ratio(&self) -> f64 {
        let wn = self.natural_frequency();
        if wn > 0.0 {
            self.kd / (2.0 * wn)
        } else {
            0.0
        }
    }

    /// Angular acceleration of eq. 13, `k_p (φ^des − φ) − k_d φ̇` \[rad/s²\].
    pub fn acceleration(&self, phi: f64, phi_dot: f64, phi_des: f64) -> f64 {
        self.kp * (phi_des - phi) - self.kd * phi_dot
    }

    /// Servo torque of eq. 13, `τ_φ = I (k_p (φ^des − φ) − k_d φ̇)` \[N m\].
    pub fn torque(&self, phi: f64, phi_dot: f64, phi_des: f64) -> f64 {
        self.inertia * self.acceleration(phi, phi_dot, phi_des)
    }

    /// Closed-form solution of eq. 13 at time `t` \[s\] ≥ 0 from `(phi0, phi_dot0)` with a constant
    /// command `phi_des`: with `x = φ − φ^des`, `σ = k_d/2`, `μ = k_p − σ²`,
    /// `x(t) = e^{−σt} (x₀ C + (ẋ₀ + σ x₀) S)`, `ẋ(t) = e^{−σt} (ẋ₀ C − (σ ẋ₀ + k_p x₀) S)` with
    /// `C, S = cos(√μ t), sin(√μ t)/√μ` (underdamped), `1, t` (critically damped),
    /// `cosh(√−μ t), sinh(√−μ t)/√−μ` (overdamped). Returns `(φ, φ̇)`.
    pub fn free_response(&self, t: f64, phi0: f64, phi_dot0: f64, phi_des: f64) -> (f64, f64) {
        let sigma = 0.5 * self.kd;
        let mu = self.kp - sigma * sigma;
        let (c, s) = damped_basis(mu, sigma, t);
        let x0 = phi0 - phi_des;
        let x = x0 * c + (phi_dot0 + sigma * x0) * s;
        let v = phi_dot0 * c - (sigma * phi_dot0 + self.kp * x0) * s;
        (phi_des + x, v)
    }

    /// Step response of eq. 13 from rest at `phi0` towards `phi_des`, at time `t` \[s\]: the angle
    /// of [`free_response`](Self::free_response) with `φ̇₀ = 0` \[rad\].
    pub fn step_response(&self, t: f64, phi0: f64, phi_des: f64) -> f64 {
        self.free_response(t, phi0, 0.0, phi_des).0
    }
}

/// A servo (eq. 13 or 14) with its state (angle, rate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoModel {
    params: ServoParams,
    /// Angle φ \[rad\].
    angle: f64,
    /// Rate φ̇ \[rad/s\].
    rate: f64,
}

impl ServoModel {
    /// A servo at rest at `angle` \[rad\] with validated `params`.
    pub fn new(params: ServoParams, angle: f64) -> Result<Self, Error> {
        params.validate()?;
        check_finite("servo angle", &[angle])?;
        Ok(Self {
            params,
            angle,
            rate: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ServoParams {
        &self.params
    }

    /// Angle φ \[rad\].
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// Rate φ̇ \[rad/s\].
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Sets angle \[rad\] and rate \[rad/s\]; errors on non-finite values.
    pub fn reset(&mut self, angle: f64, rate: f64) -> Result<(), Error> {
        check_finite("servo state [angle, rate]", &[angle, rate])?;
        self.angle = angle;
        self.rate = rate;
        Ok(())
    }

    /// Acceleration of eq. 13 at the current state for command `phi_des` \[rad/s²\].
    pub fn acceleration(&self, phi_des: f64) -> f64 {
        self.params.acceleration(self.angle, self.rate, phi_des)
    }

    /// Torque of eq. 13 at the current state for command `phi_des` \[N m\].
    pub fn torque(&self, phi_des: f64) -> f64 {
        self.params.torque(self.angle, self.rate, phi_des)
    }

    /// Advances by `dt` \[s\] (> 0) with `phi_des` \[rad\] held constant, exactly (closed form of
    /// [`ServoParams::free_response`]). Returns `(φ, φ̇)`; bad input leaves the state unchanged.
    pub fn step(&mut self, phi_des: f64, dt: f64) -> Result<(f64, f64), Error> {
        check_finite("servo command", &[phi_des])?;
        check_finite("servo dt", &[dt])?;
        if dt <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "servo dt: must be > 0",
                index: 0,
                value: dt,
            });
        }
        let (angle, rate) = self
            .params
            .free_response(dt, self.angle, self.rate, phi_des);
        if !(angle.is_finite() && rate.is_finite()) {
            return Err(Error::NumericalFailure {
                what: "servo model step",
            });
        }
        self.angle = angle;
        self.rate = rate;
        Ok((angle, rate))
    }
}

/// Speed and torque limits of the joint servos (paper Sec. 5: max joint torque 7.0 Nm, Table 2
/// τ_max; max joint speed 0.31 rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointServoLimits {
    /// Largest joint speed \[rad/s\], > 0; default 0.31.
    pub max_speed: f64,
    /// Largest joint torque \[N m\], > 0; default 7.0.
    pub max_torque: f64,
}

impl Default for JointServoLimits {
    fn default() -> Self {
        Self {
            max_speed: 0.31,
            max_torque: 7.0,
        }
    }
}

impl JointServoLimits {
    /// Checks both limits are finite and > 0.
    pub fn validate(&self) -> Result<(), Error> {
        for (index, v) in [self.max_speed, self.max_torque].into_iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidParameter {
                    what: "joint servo limit [max_speed, max_torque]: must be finite and > 0",
                    index,
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// Clamps a joint torque to `±max_torque`; returns `(torque, saturated)`. A NaN torque is
    /// mapped to 0 and flagged.
    pub fn saturate_torque(&self, torque: f64) -> (f64, bool) {
        if torque.is_nan() {
            (0.0, true)
        } else if torque > self.max_torque {
            (self.max_torque, true)
        } else if torque < -self.max_torque {
            (-self.max_torque, true)
        } else {
            (torque, false)
        }
    }
}

/// Rate-limited joint target generator: each of the `M` joints moves toward its target at most
/// at `max_speed`, and stops exactly on it (no overshoot). Models the slow joint servos
/// (q̇ ≈ 0 assumption of Sec. 2.4) for scenarios.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTrajectory<const M: usize> {
    q: [f64; M],
    target: [f64; M],
    max_speed: f64,
}

impl<const M: usize> JointTrajectory<M> {
    /// Starts at rest at `q0` \[rad\] (target = `q0`) with speed limit `max_speed` \[rad/s\] > 0.
    pub fn new(q0: [f64; M], max_speed: f64) -> Result<Self, Error> {
        check_finite("joint trajectory start q0", &q0)?;
        if !(max_speed.is_finite() && max_speed > 0.0) {
            return Err(Error::InvalidParameter {
                what: "joint trajectory max_speed: must be finite and > 0",
                index: 0,
                value: max_speed,
            });
        }
        Ok(Self {
            q: q0,
            target: q0,
            max_speed,
        })
    }

    /// Current joint angles \[rad\].
    pub fn q(&self) -> &[f64; M] {
        &self.q
    }

    /// Current targets \[rad\].
    pub fn target(&self) -> &[f64; M] {
        &self.target
    }

    /// Sets new targets \[rad\]; errors on non-finite values (targets unchanged).
    pub fn set_target(&mut self, target: [f64; M]) -> Result<(), Error> {
        check_finite("joint trajectory target", &target)?;
        self.target = target;
        Ok(())
    }

    /// All joints are on their targets.
    pub fn reached(&self) -> bool {
        self.q.iter().zip(self.target.iter()).all(|(q, t)| q == t)
    }

    /// Advances by `dt` \[s\] > 0: each joint moves by `min(|target − q|, max_speed·dt)` toward
    /// its target. Returns the new angles.
    pub fn step(&mut self, dt: f64) -> Result<&[f64; M], Error> {
        check_finite("joint trajectory dt", &[dt])?;
        if dt <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "joint trajectory dt: must be > 0",
                index: 0,
                value: dt,
            });
        }
        let max_step = self.max_speed * dt;
        for (q, t) in self.q.iter_mut().zip(self.target.iter()) {
            let delta = t - *q;
            if delta.abs() <= max_step {
                *q = *t;
            } else {
                *q += max_step * delta.signum();
            }
        }
        Ok(&self.q)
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
    //! The rotor lag against e^{−t/T}, the servo's exact step against a fine RK4 integration and
    //! against the textbook peak time and overshoot, eq. 15, and the joint rate limit.
    use super::*;

    #[test]
    fn source_sim_time_constant_matches_the_discrete_lag() {
        let t = -1e-3 / 0.9f64.ln();
        assert!((SOURCE_SIM_ROTOR_TIME_CONSTANT - t).abs() < 1e-15);
        // The exact discretisation at 1 ms reproduces f ← 0.9 f + 0.1 f_cmd.
        let params = RotorParams {
            time_constant: SOURCE_SIM_ROTOR_TIME_CONSTANT,
            ..RotorParams::default()
        };
        let mut rotor = RotorModel::new(params, 10.0).unwrap();
        let s = rotor.step(20.0, 1e-3).unwrap();
        assert!((s.thrust - (0.9 * 10.0 + 0.1 * 20.0)).abs() < 1e-12);
    }

    #[test]
    fn rotor_thrust_lag_reaches_one_minus_inverse_e_after_one_time_constant() {
        let tc = 0.05;
        let params = RotorParams {
            time_constant: tc,
            thrust_min: 0.0,
            thrust_max: 30.0,
            lag: RotorLag::Thrust,
        };
        let (l0, l1) = (5.0, 25.0);
        let mut rotor = RotorModel::new(params, l0).unwrap();
        // 50 steps of 1 ms = one time constant; the split must not matter (exact ZOH).
        for _ in 0..50 {
            rotor.step(l1, 1e-3).unwrap();
        }
        let expected = l0 + (l1 - l0) * (1.0 - (-1.0f64).exp());
        assert!((rotor.thrust() - expected).abs() < 1e-12);
        // Speed lag: Ω reaches 1 − e⁻¹ of its step, the thrust c_F Ω² follows.
        let c_f = 1.5e-5;
        let params = RotorParams {
            lag: RotorLag::Speed { c_f },
            ..params
        };
        let mut rotor = RotorModel::new(params, l0).unwrap();
        let (w0, w1) = ((l0 / c_f).sqrt(), (l1 / c_f).sqrt());
        for _ in 0..10 {
            rotor.step(l1, 5e-3).unwrap();
        }
        let w = w0 + (w1 - w0) * (1.0 - (-1.0f64).exp());
        assert!((rotor.speed().unwrap() - w).abs() < 1e-9 * w);
        assert!((rotor.thrust() - c_f * w * w).abs() < 1e-9);
        // Instantaneous (T = 0): thrust = command.
        let mut rotor = RotorModel::new(RotorParams::default(), 10.0).unwrap();
        assert_eq!(rotor.step(12.5, 0.025).unwrap().thrust, 12.5);
    }

    #[test]
    fn rotor_clamps_and_flags_saturation_and_refuses_nan() {
        let params = RotorParams {
            time_constant: 0.01,
            ..RotorParams::default()
        };
        let mut rotor = RotorModel::new(params, 10.0).unwrap();
        let mut last = rotor.thrust();
        for _ in 0..1000 {
            let s = rotor.step(100.0, 1e-3).unwrap();
            assert!(s.saturated && s.thrust <= 30.0 && s.thrust >= last);
            last = s.thrust;
        }
        assert!((last - 30.0).abs() < 1e-12);
        let s = rotor.step(-5.0, 1.0).unwrap();
        assert!(s.saturated && s.thrust >= 2.0);
        let s = rotor.step(15.0, 1e-3).unwrap();
        assert!(!s.saturated);
        let before = rotor.thrust();
        assert!(matches!(
            rotor.step(f64::NAN, 1e-3),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            rotor.step(10.0, 0.0),
            Err(Error::InvalidParameter { .. })
        ));
        assert_eq!(rotor.thrust(), before);
        let bad = RotorParams {
            thrust_min: 40.0,
            ..RotorParams::default()
        };
        assert!(RotorModel::new(bad, 10.0).is_err());
        let bad = RotorParams {
            lag: RotorLag::Speed { c_f: 0.0 },
            ..RotorParams::default()
        };
        assert!(RotorModel::new(bad, 10.0).is_err());
    }

    /// RK4 of eq. 13 with a fine step: an independent integration of the ODE.
    fn rk4_servo(
        p: &ServoParams,
        phi0: f64,
        v0: f64,
        phi_des: f64,
        t: f64,
        n: usize,
    ) -> (f64, f64) {
        let h = t / n as f64;
        let f = |x: f64, v: f64| (v, p.kp * (phi_des - x) - p.kd * v);
        let (mut x, mut v) = (phi0, v0);
        for _ in 0..n {
            let (a1, b1) = f(x, v);
            let (a2, b2) = f(x + 0.5 * h * a1, v + 0.5 * h * b1);
            let (a3, b3) = f(x + 0.5 * h * a2, v + 0.5 * h * b2);
            let (a4, b4) = f(x + h * a3, v + h * b3);
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        (x, v)
    }

    #[test]
    fn servo_step_is_exact_in_all_damping_regimes() {
        let wn: f64 = 25.0;
        for zeta in [0.0, 0.3, 0.7, 1.0, 1.0 + 1e-9, 1.0 - 1e-9, 2.5] {
            let p = ServoParams {
                kp: wn * wn,
                kd: 2.0 * zeta * wn,
                ..ServoParams::default()
            };
            // Many small steps of the exact step = the closed form at the end time.
            let mut servo = ServoModel::new(p, 0.1).unwrap();
            for _ in 0..500 {
                servo.step(0.6, 1e-3).unwrap();
            }
            let closed = p.step_response(0.5, 0.1, 0.6);
            assert!((servo.angle() - closed).abs() < 1e-9, "zeta {zeta}");
            // The closed form from a moving start against fine RK4.
            for &t in &[0.01, 0.05, 0.2, 0.5] {
                let (x, v) = p.free_response(t, 0.1, -2.0, 0.6);
                let (xr, vr) = rk4_servo(&p, 0.1, -2.0, 0.6, t, 20_000);
                assert!(
                    (x - xr).abs() < 1e-10 && (v - vr).abs() < 1e-8,
                    "zeta {zeta} t {t}"
                );
            }
        }
        // Long horizons do not overflow in the overdamped case.
        let p = ServoParams {
            kp: 1.0,
            kd: 100.0,
            inertia: 0.0,
        };
        let (x, v) = p.free_response(1e4, 0.0, 0.0, 1.0);
        assert!(x.is_finite() && v.is_finite() && (x - 1.0).abs() < 1e-3);
    }

    #[test]
    fn servo_peak_time_and_overshoot_match_the_textbook_formulas() {
        let p = ServoParams::default();
        let wn = p.natural_frequency();
        let zeta = p.damping_ratio();
        assert!((wn - 25.0).abs() < 1e-12 && (zeta - 0.7).abs() < 1e-12);
        // Textbook: ω_d = ω_n √(1 − ζ²), t_p = π / ω_d, M_p = exp(−ζπ / √(1 − ζ²)).
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let tp = core::f64::consts::PI / wd;
        let mp = (-zeta * core::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        // Find the first peak of a unit step on a fine grid.
        let mut servo = ServoModel::new(p, 0.0).unwrap();
        let (mut best_t, mut best) = (0.0, f64::NEG_INFINITY);
        let dt = 1e-6;
        for k in 1..=400_000 {
            let (x, v) = servo.step(1.0, dt).unwrap();
            if x > best {
                best = x;
                best_t = k as f64 * dt;
            }
            if v < 0.0 {
                break;
            }
        }
        assert!(
            (best_t - tp).abs() < 2e-6,
            "peak at {best_t}, textbook {tp}"
        );
        assert!(
            (best - 1.0 - mp).abs() < 1e-9,
            "overshoot {}, textbook {mp}",
            best - 1.0
        );
        // Zero crossings of the rate are spaced by π/ω_d (damped natural frequency).
        let t1 = p.free_response(tp, 0.0, 0.0, 1.0).1;
        let t2 = p.free_response(2.0 * tp, 0.0, 0.0, 1.0).1;
        assert!(t1.abs() < 1e-9 && t2.abs() < 1e-9);
    }

    #[test]
    fn servo_torque_is_inertia_times_eq13_and_roll_inertia_is_eq15() {
        let p = ServoParams {
            kp: 100.0,
            kd: 10.0,
            inertia: 0.01,
        };
        // k_p (φ_des − φ) − k_d φ̇ = 100·0.3 − 10·2 = 10.
        assert!((p.acceleration(0.2, 2.0, 0.5) - 10.0).abs() < 1e-12);
        assert!((p.torque(0.2, 2.0, 0.5) - 0.1).abs() < 1e-12);
        // Two point masses 0.2 kg at 0.1 m: 2·0.2·0.01.
        assert!((roll_inertia(0.2, 0.1) - 0.004).abs() < 1e-15);
        assert!(
            (ServoParams::default().inertia - roll_inertia(0.4235 / 2.0, 0.1115)).abs() < 1e-15
        );
        let mut s = ServoModel::new(p, 0.0).unwrap();
        assert!(s.step(f64::NAN, 0.01).is_err());
        assert!(s.step(0.1, -1.0).is_err());
        assert_eq!((s.angle(), s.rate()), (0.0, 0.0));
        assert!(ServoModel::new(ServoParams { kp: 0.0, ..p }, 0.0).is_err());
    }

    #[test]
    fn joint_trajectory_moves_at_the_speed_limit_without_overshoot() {
        let lim = JointServoLimits::default();
        let mut j = JointTrajectory::new([0.0, 1.0], lim.max_speed).unwrap();
        j.set_target([0.5, 0.9]).unwrap();
        let dt = 0.02;
        let mut steps = 0;
        while !j.reached() {
            let before = *j.q();
            let q = *j.step(dt).unwrap();
            for (a, b) in before.iter().zip(q.iter()) {
                assert!((b - a).abs() <= lim.max_speed * dt + 1e-15);
            }
            assert!(q[0] <= 0.5 && q[1] >= 0.9);
            steps += 1;
            assert!(steps < 1000);
        }
        // 0.5 rad at 0.31 rad/s = 1.613 s = 81 steps of 20 ms (the last one partial).
        assert_eq!(steps, (0.5f64 / (0.31 * dt)).ceil() as usize);
        assert_eq!(*j.q(), [0.5, 0.9]);
        assert!(j.set_target([f64::NAN, 0.0]).is_err());
        assert_eq!(lim.saturate_torque(9.0), (7.0, true));
        assert_eq!(lim.saturate_torque(-3.0), (-3.0, false));
        assert!(JointTrajectory::new([0.0], 0.0).is_err());
    }
}
