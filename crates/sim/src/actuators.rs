//! Actuator models, kept in one place so they can be swapped for the core's
//! (`aerolink_core::control::actuators`) once those land:
//!
//! * [`RotorLag`]: the first-order rotor of eq. 11–12 with the thrust limits;
//! * [`gimbal_servo_acceleration`]: the PD servo of eq. 13–14 in acceleration form;
//! * [`JointReference`]: the speed-limited reference the joint servos track.

use crate::config::RotorConfig;

/// State of one dual rotor: its speed Ω (eq. 11–12).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RotorLag {
    /// Rotor speed Ω [rad/s, with c_F = 1: √N].
    pub speed: f64,
}

impl RotorLag {
    /// A rotor already spinning at the speed that gives thrust `lambda` [N].
    pub fn at_thrust(lambda: f64, config: &RotorConfig) -> Self {
        Self {
            speed: (lambda.max(0.0) / config.thrust_coefficient).sqrt(),
        }
    }

    /// Thrust λ = c_F Ω² (eq. 11) [N].
    pub fn thrust(&self, config: &RotorConfig) -> f64 {
        config.thrust_coefficient * self.speed * self.speed
    }

    /// Advances eq. 12 by `dt` [s] towards the command `lambda_cmd` [N] (already clamped to
    /// the thrust limits), with the exact solution of the linear lag over the step:
    /// `Ω ← Ω_des + (Ω − Ω_des) e^{−dt/T_Ω}`. Returns the new thrust [N].
    pub fn advance(&mut self, lambda_cmd: f64, dt: f64, config: &RotorConfig) -> f64 {
        let target = (lambda_cmd.max(0.0) / config.thrust_coefficient).sqrt();
        if config.time_constant <= 0.0 {
            self.speed = target;
        } else {
            let decay = (-dt / config.time_constant).exp();
            self.speed = target + (self.speed - target) * decay;
        }
        self.thrust(config)
    }
}

/// Clamps a thrust command to `[λ_min, λ_max]` [N]; a non-finite command becomes λ_min.
pub fn clamp_thrust(lambda: f64, limits: [f64; 2]) -> f64 {
    if lambda.is_finite() {
        lambda.clamp(limits[0], limits[1])
    } else {
        limits[0]
    }
}

/// Eq. 13–14: the servo's angular acceleration `k_p (target − angle) − k_d rate` [rad/s²].
pub fn gimbal_servo_acceleration(kp: f64, kd: f64, target: f64, angle: f64, rate: f64) -> f64 {
    kp * (target - angle) - kd * rate
}

/// Closed-form response of eq. 13 to a step of the target from rest at `start` to `target`,
/// at time `t` [s] after the step (under-, critically or over-damped). Used by the tests.
pub fn servo_step_response(kp: f64, kd: f64, start: f64, target: f64, t: f64) -> f64 {
    let wn = kp.sqrt();
    let zeta = kd / (2.0 * wn);
    let a = target - start;
    let shape = if (zeta - 1.0).abs() < 1e-9 {
        1.0 - (-wn * t).exp() * (1.0 + wn * t)
    } else if zeta < 1.0 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        1.0 - (-zeta * wn * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
    } else {
        let s = (zeta * zeta - 1.0).sqrt();
        let r1 = -wn * (zeta - s);
        let r2 = -wn * (zeta + s);
        1.0 - (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r2 - r1)
    };
    start + a * shape
}

/// The reference a joint servo tracks: it moves toward the commanded angle at no more than the
/// joint speed limit (paper Table 1: 0.31 rad/s, Sec. 5.1's quasi-static assumption).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointReference {
    /// Reference angle [rad].
    pub position: f64,
    /// Reference rate [rad/s], |rate| ≤ the speed limit.
    pub velocity: f64,
}

impl JointReference {
    /// Moves the reference toward `target` [rad] by at most `max_speed · dt`.
    pub fn advance(&mut self, target: f64, max_speed: f64, dt: f64) {
        let step = (target - self.position).clamp(-max_speed * dt, max_speed * dt);
        if step.is_finite() && dt > 0.0 {
            self.position += step;
            self.velocity = step / dt;
        } else {
            self.velocity = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotor_lag_matches_the_exponential_and_its_steady_state() {
        let cfg = RotorConfig::default();
        let mut r = RotorLag::at_thrust(4.0, &cfg);
        // Ω from 2 to 4 √N: after one time constant, Ω = 4 − 2 e^{-1}.
        let dt = cfg.time_constant / 100.0;
        for _ in 0..100 {
            r.advance(16.0, dt, &cfg);
        }
        let expected = 4.0 - 2.0 * (-1.0f64).exp();
        assert!((r.speed - expected).abs() < 1e-12, "{} vs {expected}", r.speed);
        for _ in 0..100_000 {
            r.advance(16.0, dt, &cfg);
        }
        assert!((r.thrust(&cfg) - 16.0).abs() < 1e-9);
    }

    #[test]
    fn step_response_solves_the_servo_ode() {
        // Finite-difference check of s'' = kp (1 − s) − kd s' on the closed form.
        for (kp, kd) in [(400.0, 28.0), (400.0, 40.0), (400.0, 60.0)] {
            let h = 1e-5;
            for t in [0.01, 0.05, 0.2] {
                let f = |t: f64| servo_step_response(kp, kd, 0.0, 1.0, t);
                let d1 = (f(t + h) - f(t - h)) / (2.0 * h);
                let d2 = (f(t + h) - 2.0 * f(t) + f(t - h)) / (h * h);
                let residual = d2 - (kp * (1.0 - f(t)) - kd * d1);
                assert!(residual.abs() < 1e-3 * kp, "kp {kp} kd {kd} t {t}: {residual}");
            }
            assert!(servo_step_response(kp, kd, 0.0, 1.0, 0.0).abs() < 1e-12);
        }
    }

    #[test]
    fn joint_reference_respects_the_speed_limit() {
        let mut r = JointReference::default();
        for _ in 0..1000 {
            r.advance(1.0, 0.31, 0.001);
        }
        assert!((r.position - 0.31).abs() < 1e-12);
        assert!((r.velocity - 0.31).abs() < 1e-9);
        for _ in 0..10_000 {
            r.advance(1.0, 0.31, 0.001);
        }
        assert!((r.position - 1.0).abs() < 1e-12);
        assert_eq!(r.velocity, 0.0);
    }
}
