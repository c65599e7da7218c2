//! What the controller sees (DRAGON paper Sec. 5.1: motion capture of the root link, onboard
//! gyro, joint and gimbal servo encoders), with the noise levels of
//! `dragon_quad.json` → `simulation` and a motion-capture latency. All draws come from one
//! seeded ChaCha generator, so a seed fixes a run.

use std::collections::VecDeque;

use aerolink_core::multilink::JointAngles;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::SensorConfig;
use crate::world::JointState;

/// One motion-capture sample of the root link `{L_1}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MocapReading {
    /// Time at which the measured pose was true \[s\] (reading time minus latency).
    pub sample_time: f64,
    /// Position of the `{L_1}` origin, world frame \[m\].
    pub position: Vector3<f64>,
    /// Attitude `{W}R_{L_1}`.
    pub attitude: UnitQuaternion<f64>,
    /// Velocity of the `{L_1}` origin, world frame [m/s].
    pub velocity: Vector3<f64>,
    /// Angular velocity of `{L_1}` in its own axes [rad/s].
    pub angular_velocity: Vector3<f64>,
}

/// Everything the controller receives at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorReadings<const N: usize> {
    /// Time of the reading \[s\].
    pub time: f64,
    /// Latest motion-capture sample (held between samples).
    pub mocap: MocapReading,
    /// Gyro: angular velocity of `{L_1}` in its own axes, with white noise [rad/s].
    pub gyro: Vector3<f64>,
    /// Joint encoders q \[rad\] (quantised).
    pub joints: JointAngles<N>,
    /// Gimbal roll encoders φ \[rad\] (quantised).
    pub phi: [f64; N],
    /// Gimbal pitch encoders θ \[rad\] (quantised).
    pub theta: [f64; N],
}

impl<const N: usize> SensorReadings<N> {
    /// What the controller knows of the robot: root pose and velocity from motion capture, the
    /// gyro's angular velocity, the encoders' q, φ, θ.
    pub fn robot_estimate(&self) -> aerolink_core::control::RobotEstimate<N> {
        aerolink_core::control::RobotEstimate {
            root_position: self.mocap.position,
            root_velocity: self.mocap.velocity,
            root_attitude: *self.mocap.attitude.to_rotation_matrix().matrix(),
            root_angular_velocity: self.gyro,
            q: self.joints,
            phi: self.phi,
            theta: self.theta,
        }
    }

    /// The readings as JSON (for logs).
    pub fn to_json(&self) -> serde_json::Value {
        let q = self.mocap.attitude;
        serde_json::json!({
            "time": self.time,
            "mocap": {
                "sample_time": self.mocap.sample_time,
                "position": self.mocap.position.as_slice(),
                "attitude_wxyz": [q.w, q.i, q.j, q.k],
                "velocity": self.mocap.velocity.as_slice(),
                "angular_velocity": self.mocap.angular_velocity.as_slice(),
            },
            "gyro": self.gyro.as_slice(),
            "q_pitch": &self.joints.pitch[..N.saturating_sub(1)],
            "q_yaw": &self.joints.yaw[..N.saturating_sub(1)],
            "phi": self.phi.as_slice(),
            "theta": self.theta.as_slice(),
        })
    }
}

/// True root state at one instant (kept for the latency buffer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootSample {
    /// Time \[s\].
    pub time: f64,
    /// `{W}T_{L_1}`.
    pub pose: Isometry3<f64>,
    /// Velocity of the `{L_1}` origin, world [m/s].
    pub velocity: Vector3<f64>,
    /// Angular velocity, world [rad/s].
    pub angular_velocity: Vector3<f64>,
}

/// The sensor model: latency buffer, sample-and-hold of the mocap, noise.
#[derive(Debug, Clone)]
pub struct SensorModel<const N: usize> {
    config: SensorConfig,
    rng: ChaCha8Rng,
    history: VecDeque<RootSample>,
    held: Option<(i64, MocapReading)>,
    mocap_blocked: bool,
}

fn quantise(v: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        (v / resolution).round() * resolution
    } else {
        v
    }
}

impl<const N: usize> SensorModel<N> {
    /// A sensor model with noise from `seed`.
    pub fn new(config: SensorConfig, seed: u64) -> Self {
        Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            history: VecDeque::new(),
            held: None,
            mocap_blocked: false,
        }
    }

    /// While `true`, motion capture delivers no new sample: the last one is held (its
    /// `sample_time` ages), as when the markers are occluded (the `mocap-loss` fault).
    pub fn set_mocap_blocked(&mut self, blocked: bool) {
        self.mocap_blocked = blocked;
    }

    /// Records the true root state at `sample.time` (call once per physics step, in order).
    pub fn record(&mut self, sample: RootSample) {
        let keep = self.config.mocap_latency
            + if self.config.mocap_rate > 0.0 {
                2.0 / self.config.mocap_rate
            } else {
                0.0
            }
            + 0.01;
        self.history.push_back(sample);
        while self
            .history
            .front()
            .is_some_and(|s| s.time < sample.time - keep)
            && self.history.len() > 1
        {
            self.history.pop_front();
        }
    }

    fn gaussian3(&mut self, sigma: f64) -> Vector3<f64> {
        if sigma <= 0.0 {
            return Vector3::zeros();
        }
        let mut draw = || -> f64 { StandardNormal.sample(&mut self.rng) };
        Vector3::new(draw(), draw(), draw()) * sigma
    }

    /// The true state at or just before `t` (the oldest one if `t` predates the buffer).
    fn state_at(&self, t: f64) -> Option<RootSample> {
        let mut best = self.history.front().copied();
        for s in &self.history {
            if s.time <= t + 1e-12 {
                best = Some(*s);
            } else {
                break;
            }
        }
        best
    }

    /// Reads every sensor at time `time`, with the true joint state `joints`.
    pub fn read(&mut self, time: f64, joints: &JointState<N>) -> SensorReadings<N> {
        let c = self.config;
        let index = if c.mocap_rate > 0.0 {
            (time * c.mocap_rate + 1e-9).floor() as i64
        } else {
            (time * 1e9).round() as i64
        };
        let sample_instant = if c.mocap_rate > 0.0 {
            index as f64 / c.mocap_rate
        } else {
            time
        };
        let needs_sample =
            !self.mocap_blocked && self.held.map(|(k, _)| k != index).unwrap_or(true);
        if needs_sample {
            let t_true = sample_instant - c.mocap_latency;
            if let Some(s) = self.state_at(t_true) {
                let r_inv = s.pose.rotation.inverse();
                let dp = self.gaussian3(c.mocap_position_noise);
                let dr = self.gaussian3(c.mocap_rotation_noise);
                let dv = self.gaussian3(c.mocap_velocity_noise);
                let dw = self.gaussian3(c.mocap_angular_velocity_noise);
                let reading = MocapReading {
                    sample_time: s.time,
                    position: s.pose.translation.vector + dp,
                    attitude: UnitQuaternion::from_scaled_axis(dr) * s.pose.rotation,
                    velocity: s.velocity + dv,
                    angular_velocity: r_inv * s.angular_velocity + dw,
                };
                self.held = Some((index, reading));
            }
        }
        let mocap = self.held.map(|(_, m)| m).unwrap_or(MocapReading {
            sample_time: time,
            position: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        });
        let now = self.history.back().copied();
        let gyro_true = now
            .map(|s| s.pose.rotation.inverse() * s.angular_velocity)
            .unwrap_or_else(Vector3::zeros);
        let gyro = gyro_true + self.gaussian3(c.gyro_noise);
        let mut q = joints.q;
        for v in q.pitch.iter_mut().chain(q.yaw.iter_mut()) {
            *v = quantise(*v, c.joint_encoder_resolution);
        }
        let phi = joints.phi.map(|v| quantise(v, c.gimbal_encoder_resolution));
        let theta = joints
            .theta
            .map(|v| quantise(v, c.gimbal_encoder_resolution));
        SensorReadings {
            time,
            mocap,
            gyro,
            joints: q,
            phi,
            theta,
        }
    }
}
