//! The gimbal servo models other than DRAGON (13)–(14) (issue 15 item 6): the source
//! simulator's effort PID ([`source_pid_torque`]) and a position servo as the real hardware is
//! ([`PositionServo`]: delayed, quantised goal; internal loop on the quantised encoder; torque
//! and speed limits). Both give the torque between the link and the gimbal directly \[N m\];
//! [`crate::actuator_bank::ActuatorBank`] applies them. The settings are
//! [`crate::config::GimbalServoModel`].

use std::collections::VecDeque;

use crate::config::{PositionServoConfig, SourcePidServoConfig};
use crate::SimError;

/// Torque of the source simulator's servo \[N m\] at angle `angle` \[rad\], rate `rate` [rad/s] and
/// command `target` \[rad\]: `clamp(p (φ^des − φ) − d φ̇, ±effort_limit) − c φ̇` (Gazebo's effort
/// PID, saturated at the URDF effort, plus the URDF joint damping). See
/// [`SourcePidServoConfig`].
pub fn source_pid_torque(config: &SourcePidServoConfig, angle: f64, rate: f64, target: f64) -> f64 {
    let pid = (config.p * (target - angle) - config.d * rate)
        .clamp(-config.effort_limit, config.effort_limit);
    pid - config.damping * rate
}

/// `value` rounded to a whole number of `resolution` (unchanged for resolution 0) \[rad\].
pub fn quantise(value: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        (value / resolution).round() * resolution
    } else {
        value
    }
}

/// One hardware-like position servo with its state (see [`PositionServoConfig`]): the
/// commands in flight, the quantised goal, the duty held between the internal loop's ticks and
/// the last encoder reading.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionServo {
    config: PositionServoConfig,
    /// Commands of the last `delay_steps` physics steps, oldest first \[rad\].
    in_flight: VecDeque<f64>,
    delay_steps: usize,
    internal_steps: u64,
    /// Physics steps since the last tick of the internal loop.
    since_tick: u64,
    /// Goal position, a whole number of pulses \[rad\].
    goal: f64,
    /// Motor duty u ∈ [−1, 1], held between ticks.
    duty: f64,
    /// The encoder at the last tick \[rad\].
    last_encoder: Option<f64>,
}

impl PositionServo {
    /// A servo at rest at `angle` \[rad\] (its goal and every command in flight at `angle`), for
    /// physics steps of `physics_dt` \[s\]; errors on invalid settings, naming the field.
    pub fn new(config: PositionServoConfig, physics_dt: f64, angle: f64) -> Result<Self, SimError> {
        crate::config::positive("physics_dt", physics_dt)?;
        config.validate(physics_dt)?;
        if !angle.is_finite() {
            return Err(crate::error::invalid(
                "position servo initial angle",
                angle,
                "finite",
            ));
        }
        let delay_steps = config.delay_steps(physics_dt);
        Ok(Self {
            config,
            in_flight: std::iter::repeat_n(angle, delay_steps).collect(),
            delay_steps,
            internal_steps: config.internal_steps(physics_dt),
            since_tick: 0,
            goal: quantise(angle, config.resolution),
            duty: 0.0,
            last_encoder: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> &PositionServoConfig {
        &self.config
    }

    /// The goal position the servo tracks now (quantised) \[rad\].
    pub fn goal(&self) -> f64 {
        self.goal
    }

    /// The motor duty held now, in [−1, 1].
    pub fn duty(&self) -> f64 {
        self.duty
    }

    /// Advances by one physics step: `command` \[rad\] is the controller's held command now
    /// (it becomes the goal `command_delay` later), `angle` \[rad\] and `rate` [rad/s] the true
    /// joint state. On a tick of the internal loop the encoder is read (quantised) and the
    /// duty set; returns the motor torque for this step,
    /// `clamp(τ_max (u − φ̇/ω_max), ±τ_max)` \[N m\].
    pub fn step(&mut self, command: f64, angle: f64, rate: f64) -> f64 {
        let c = &self.config;
        let delivered = if self.delay_steps == 0 {
            command
        } else {
            self.in_flight.push_back(command);
            self.in_flight.pop_front().unwrap_or(command)
        };
        if delivered.is_finite() {
            self.goal = quantise(delivered, c.resolution);
        }
        if self.since_tick == 0 {
            let encoder = quantise(angle, c.resolution);
            let rate_estimate = match self.last_encoder {
                Some(last) => (encoder - last) / c.internal_period,
                None => 0.0,
            };
            let drive = c.kp * (self.goal - encoder) - c.kd * rate_estimate;
            let duty = (drive / c.torque_limit).clamp(-1.0, 1.0);
            if duty.is_finite() {
                self.duty = duty;
            }
            self.last_encoder = Some(encoder);
        }
        self.since_tick = (self.since_tick + 1) % self.internal_steps;
        (c.torque_limit * (self.duty - rate / c.velocity_limit))
            .clamp(-c.torque_limit, c.torque_limit)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn source_pid_is_p_plus_damping_and_only_the_pid_is_saturated() {
        let c = SourcePidServoConfig::default();
        // 0.01 rad short, at 2 rad/s: 50·0.01 − 0.1·2 = 0.3 N m.
        assert!((source_pid_torque(&c, 0.0, 2.0, 0.01) - 0.3).abs() < 1e-12);
        // 0.5 rad short: p e = 25 N m, saturated at 3 N m; the damping comes on top.
        assert!((source_pid_torque(&c, 0.0, 1.0, 0.5) - (3.0 - 0.1)).abs() < 1e-12);
        assert!((source_pid_torque(&c, 0.5, -1.0, 0.0) - (-3.0 + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn default_position_gain_is_the_dynamixel_default_mapped_to_the_torque_limit() {
        let c = PositionServoConfig::default();
        // 800/128 = 6.25 PWM units per pulse, 885 units full scale, 3 N m at full scale.
        let per_rad = 6.25 / 885.0 / 0.001534;
        assert!((c.kp - 3.0 * per_rad).abs() < 1e-9, "{}", c.kp);
        assert!((c.kp - 13.81).abs() < 0.01);
    }

    #[test]
    fn goal_is_quantised_and_arrives_after_the_delay() {
        let c = PositionServoConfig {
            command_delay: 0.005,
            ..PositionServoConfig::default()
        };
        let mut s = PositionServo::new(c, 0.001, 0.0).unwrap();
        let cmd = 0.1234;
        for k in 0..5 {
            s.step(cmd, 0.0, 0.0);
            assert_eq!(s.goal(), 0.0, "step {k}: arrived early");
        }
        s.step(cmd, 0.0, 0.0);
        let bits = s.goal() / 0.001534;
        assert!(
            (bits - bits.round()).abs() < 1e-9,
            "goal {} not whole pulses",
            s.goal()
        );
        assert!((s.goal() - cmd).abs() <= 0.5 * 0.001534 + 1e-12);
        assert_eq!(bits.round(), 80.0); // 0.1234 / 0.001534 = 80.44
    }

    #[test]
    fn the_encoder_deadband_and_the_duty_hold_between_ticks() {
        let c = PositionServoConfig {
            command_delay: 0.0,
            internal_period: 0.004,
            ..PositionServoConfig::default()
        };
        let mut s = PositionServo::new(c, 0.001, 0.0).unwrap();
        // Less than half a pulse off the goal: the encoder reads the goal, no torque.
        assert_eq!(s.step(0.0, 0.7e-3, 0.0), 0.0);
        // A new goal 10 pulses away: the duty is set on the next tick (every 4 steps) only.
        for _ in 0..3 {
            assert_eq!(s.step(10.0 * 0.001534, 0.0, 0.0), 0.0);
        }
        let tau = s.step(10.0 * 0.001534, 0.0, 0.0);
        assert!((tau - c.kp * 10.0 * 0.001534).abs() < 1e-9, "{tau}");
        // The duty is held while the encoder moves between ticks.
        let held = s.step(10.0 * 0.001534, 0.01, 0.0);
        assert_eq!(held, tau);
    }

    #[test]
    fn torque_and_speed_limits_hold_in_every_state() {
        let c = PositionServoConfig {
            command_delay: 0.0,
            ..PositionServoConfig::default()
        };
        let mut s = PositionServo::new(c, 0.001, 0.0).unwrap();
        for k in 0..2000 {
            let goal = if k % 200 < 100 { 2.0 } else { -2.0 };
            let angle = 0.37 * ((k as f64) * 0.013).sin();
            let rate = 20.0 * ((k as f64) * 0.007).cos();
            let tau = s.step(goal, angle, rate);
            assert!(tau.abs() <= 3.0 + 1e-12, "torque {tau}");
            // At or above the speed limit the motor cannot drive further along the motion.
            if rate >= 12.5 {
                assert!(tau <= 1e-12, "rate {rate}: torque {tau}");
            }
            if rate <= -12.5 {
                assert!(tau >= -1e-12, "rate {rate}: torque {tau}");
            }
        }
    }

    #[test]
    fn invalid_settings_name_the_field() {
        let bad = PositionServoConfig {
            internal_period: 0.0015,
            ..PositionServoConfig::default()
        };
        let e = PositionServo::new(bad, 0.001, 0.0).unwrap_err();
        assert!(e.to_string().contains("internal_period"), "{e}");
        let bad = PositionServoConfig {
            torque_limit: -1.0,
            ..PositionServoConfig::default()
        };
        let e = PositionServo::new(bad, 0.001, 0.0).unwrap_err();
        assert!(e.to_string().contains("torque_limit"), "{e}");
        let bad = SourcePidServoConfig {
            p: f64::NAN,
            ..SourcePidServoConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains(" p"));
    }
}
