//! All actuators of one robot between the held command and the physics (the rotors of
//! DRAGON (11)–(12), the joint references, the gimbal servos of DRAGON (13)–(14)), turning the
//! held command and the true joint state into what one physics step applies
//! ([`Actuation`]). The rapier [`crate::Simulation`] steps it, and so can another engine (the
//! Python `aerolink.mujoco` through the bindings).

use aerolink_core::multilink::{JointAngles, RobotParams};

use crate::actuators::{rotor_params, servo_params, JointReference, RotorModel};
use crate::config::{GimbalServoModel, SimConfig};
use crate::controller::ActuatorCommand;
use crate::gimbal_servo::{source_pid_torque, PositionServo};
use crate::world::{gimbal_axis_inertias, Actuation, JointState};
use crate::SimError;

/// The actuators of an N-link robot between the held command and the physics: one rotor model
/// per rotor (eq. 11–12), the speed-limited joint references, the gimbal servos (eq. 13–14, or
/// the model [`SimConfig::gimbal_servo_model`] names).
#[derive(Debug, Clone)]
pub struct ActuatorBank<const N: usize> {
    rotors: [RotorModel; N],
    thrust: [f64; N],
    joint_reference: [[JointReference; 2]; N],
    /// Gimbal rates (φ̇, θ̇) of the previous step, for the mid-step rate of the servo's D term.
    previous_gimbal_rates: Option<([f64; N], [f64; N])>,
    /// The hardware-like position servos `[roll, pitch]` of every gimbal
    /// ([`GimbalServoModel::Position`] only; empty otherwise).
    position_servos: Vec<[PositionServo; 2]>,
    /// Faults: a cap on each rotor's thrust \[N\] (∞ when healthy) and gimbals whose servo
    /// holds fixed angles (φ, θ) ([`crate::faults`]).
    thrust_cap: [f64; N],
    stuck: [Option<(f64, f64)>; N],
}

impl<const N: usize> ActuatorBank<N> {
    /// The actuators of `params` at rest: rotors already producing `lambda` \[N\] (clamped to
    /// their limits), joint references at `q`, position servos (if that is the model) holding
    /// the gimbals at rest (φ = θ = 0; see [`Self::with_gimbals`]).
    pub fn new(
        params: &RobotParams<N>,
        config: &SimConfig,
        lambda: &[f64; N],
        q: &JointAngles<N>,
    ) -> Result<Self, SimError> {
        Self::with_gimbals(params, config, lambda, q, &[0.0; N], &[0.0; N])
    }

    /// As [`Self::new`], with the gimbals at `phi`, `theta` \[rad\]: a
    /// [`GimbalServoModel::Position`] servo starts with its goal and every command in flight at
    /// its gimbal's angle (the other models keep no gimbal state).
    pub fn with_gimbals(
        params: &RobotParams<N>,
        config: &SimConfig,
        lambda: &[f64; N],
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<Self, SimError> {
        let mut position_servos = Vec::new();
        if let GimbalServoModel::Position(servo) = config.gimbal_servo_model {
            for i in 0..N {
                position_servos.push([
                    PositionServo::new(servo, config.physics_dt, phi[i])?,
                    PositionServo::new(servo, config.physics_dt, theta[i])?,
                ]);
            }
        }
        let mut rotors = [RotorModel::new(rotor_params(&config.rotor, [0.0, 1.0]), 0.0)?; N];
        let mut thrust = [0.0; N];
        for (i, rotor) in rotors.iter_mut().enumerate() {
            let g = &params.links[i].gimbal;
            *rotor = RotorModel::new(
                rotor_params(&config.rotor, [g.thrust_min, g.thrust_max]),
                lambda[i],
            )?;
            thrust[i] = if config.thrust_enabled {
                rotor.thrust()
            } else {
                0.0
            };
        }
        let mut joint_reference = [[JointReference::default(); 2]; N];
        for (i, r) in joint_reference
            .iter_mut()
            .enumerate()
            .take(N.saturating_sub(1))
        {
            r[0].position = q.pitch[i];
            r[1].position = q.yaw[i];
        }
        Ok(Self {
            rotors,
            thrust,
            joint_reference,
            previous_gimbal_rates: None,
            position_servos,
            thrust_cap: [f64::INFINITY; N],
            stuck: [None; N],
        })
    }

    /// Faults from now on: rotor i gives at most `thrust_cap[i]` \[N\] (0: out; ∞: healthy),
    /// and gimbal i's servo holds `stuck[i] = Some((φ, θ))` whatever it is commanded.
    pub fn set_faults(&mut self, thrust_cap: [f64; N], stuck: [Option<(f64, f64)>; N]) {
        self.thrust_cap = thrust_cap;
        self.stuck = stuck;
    }

    /// The thrust each rotor produces now (after the lag and the limits) \[N\].
    pub fn thrust(&self) -> &[f64; N] {
        &self.thrust
    }

    /// The faults' cap on each rotor's thrust now \[N\] (∞ when healthy, 0 for a rotor that is
    /// out; [`Self::set_faults`]).
    pub fn thrust_cap(&self) -> &[f64; N] {
        &self.thrust_cap
    }

    /// The joint servo references now, `[pitch_i, yaw_i]`.
    pub fn joint_reference(&self) -> &[[JointReference; 2]; N] {
        &self.joint_reference
    }

    /// Advances every actuator by `config.physics_dt` with the held `command` and the true
    /// joint state `js` at the start of the step: joint references move toward the (clamped)
    /// targets at the joint speed limit, rotors follow eq. 12, gimbal servos give eq. 13–14's
    /// torque with the gimbal's actual inertia about its axis. Returns what the step applies
    /// (no external force).
    pub fn actuate(
        &mut self,
        params: &RobotParams<N>,
        config: &SimConfig,
        command: &ActuatorCommand<N>,
        js: &JointState<N>,
    ) -> Result<Actuation<N>, SimError> {
        let dt = config.physics_dt;
        let mut act = Actuation::<N>::default();
        for (i, link) in params.links.iter().enumerate() {
            if i + 1 < N {
                let speed = link.joint.max_speed;
                let target_p = command.joints.pitch[i]
                    .clamp(link.joint.pitch_limits[0], link.joint.pitch_limits[1]);
                let target_y =
                    command.joints.yaw[i].clamp(link.joint.yaw_limits[0], link.joint.yaw_limits[1]);
                if target_p.is_finite() {
                    self.joint_reference[i][0].advance(target_p, speed, dt);
                }
                if target_y.is_finite() {
                    self.joint_reference[i][1].advance(target_y, speed, dt);
                }
            }
            if config.thrust_enabled {
                let cmd = finite_or(command.lambda[i], 0.0);
                self.thrust[i] = self.rotors[i].step(cmd, dt)?.thrust.min(self.thrust_cap[i]);
            } else {
                self.thrust[i] = 0.0;
            }
            let g = &link.gimbal;
            let phi_target =
                finite_or(command.phi[i], js.phi[i]).clamp(g.roll_limits[0], g.roll_limits[1]);
            let theta_target = finite_or(command.theta[i], js.theta[i])
                .clamp(g.pitch_limits[0], g.pitch_limits[1]);
            let (phi_target, theta_target) = self.stuck[i].unwrap_or((phi_target, theta_target));
            let (i_roll, i_pitch) = gimbal_axis_inertias(params, i, js.theta[i]);
            // rapier integrates semi-implicitly: the rate after a step belongs to the middle of
            // that step. The D term uses the rate extrapolated to now, which keeps eq. 13's
            // damping second-order accurate instead of lagging by dt/2.
            let (phi_rate, theta_rate) = match self.previous_gimbal_rates {
                Some((p, t)) => (
                    1.5 * js.phi_rate[i] - 0.5 * p[i],
                    1.5 * js.theta_rate[i] - 0.5 * t[i],
                ),
                None => (js.phi_rate[i], js.theta_rate[i]),
            };
            match &config.gimbal_servo_model {
                GimbalServoModel::Pd => {
                    let s = &config.gimbal_servo;
                    act.roll_torque[i] = servo_params(s.roll_kp, s.roll_kd, i_roll)
                        .torque(js.phi[i], phi_rate, phi_target);
                    act.pitch_torque[i] = servo_params(s.pitch_kp, s.pitch_kd, i_pitch).torque(
                        js.theta[i],
                        theta_rate,
                        theta_target,
                    );
                }
                GimbalServoModel::SourcePid(s) => {
                    act.roll_torque[i] = source_pid_torque(s, js.phi[i], phi_rate, phi_target);
                    act.pitch_torque[i] =
                        source_pid_torque(s, js.theta[i], theta_rate, theta_target);
                }
                GimbalServoModel::Position(_) => {
                    let Some([roll, pitch]) = self.position_servos.get_mut(i) else {
                        return Err(SimError::World {
                            what: "position servos missing (bank built for another model)",
                        });
                    };
                    act.roll_torque[i] = roll.step(phi_target, js.phi[i], phi_rate);
                    act.pitch_torque[i] = pitch.step(theta_target, js.theta[i], theta_rate);
                }
            }
        }
        self.previous_gimbal_rates = Some((js.phi_rate, js.theta_rate));
        act.thrust = self.thrust;
        act.joint_reference = self.joint_reference;
        Ok(act)
    }
}

fn finite_or(v: f64, fallback: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        fallback
    }
}
