//! Actuator models, in one place: the glue between the simulator and the core's models
//! (`aerolink_core::control::actuators`):
//!
//! * [`rotor_params`] → the core's [`RotorModel`]: the first-order rotor of eq. 11–12 with the
//!   thrust limits;
//! * [`servo_params`] → the core's [`ServoParams`]: the PD servo of eq. 13–14;
//! * [`JointReference`]: the speed-limited reference the joint servos track.
//!
//! [`crate::actuator_bank::ActuatorBank`] holds all of them for one robot.

pub use aerolink_core::control::actuators::{RotorLag, RotorModel, RotorParams, ServoParams};

use crate::config::RotorConfig;

/// The core's rotor parameters (eq. 11–12, speed lag with `c_F`) for a rotor with thrust limits
/// `limits` \[N\].
pub fn rotor_params(config: &RotorConfig, limits: [f64; 2]) -> RotorParams {
    RotorParams {
        time_constant: config.time_constant,
        thrust_min: limits[0],
        thrust_max: limits[1],
        lag: RotorLag::Speed {
            c_f: config.thrust_coefficient,
        },
    }
}

/// The core's servo model (eq. 13–14) with gains `kp`, `kd` and the inertia the servo actually
/// drives, `inertia` \[kg m²\]: its torque `inertia · (k_p (φ^des − φ) − k_d φ̇)` gives the
/// closed-form response of eq. 13 when the link is held fixed.
pub fn servo_params(kp: f64, kd: f64, inertia: f64) -> ServoParams {
    ServoParams { kp, kd, inertia }
}

/// The reference a joint servo tracks: it moves toward the commanded angle at no more than the
/// joint speed limit (paper Table 1: 0.31 rad/s, Sec. 5.1's quasi-static assumption).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointReference {
    /// Reference angle \[rad\].
    pub position: f64,
    /// Reference rate [rad/s], |rate| ≤ the speed limit.
    pub velocity: f64,
}

impl JointReference {
    /// Moves the reference toward `target` \[rad\] by at most `max_speed · dt`.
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
    fn rotor_speed_lag_matches_the_exponential() {
        let cfg = RotorConfig {
            time_constant: 0.01,
            thrust_coefficient: 1.0,
        };
        let mut r = RotorModel::new(rotor_params(&cfg, [2.0, 30.0]), 4.0).unwrap();
        // Ω from 2 to 4 √N over one time constant: Ω = 4 − 2 e^{-1}.
        for _ in 0..100 {
            r.step(16.0, 1e-4).unwrap();
        }
        let omega = 4.0 - 2.0 * (-1.0f64).exp();
        assert!((r.thrust() - omega * omega).abs() < 1e-9, "{}", r.thrust());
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
