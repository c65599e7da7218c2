//! MCAP logs that Foxglove opens with a useful view and no setup: `/tf`
//! (`foxglove.FrameTransforms`: every link, inter-joint, gimbal-roll and rotor frame, and the
//! CoG frame), `/scene` (`foxglove.SceneUpdate`: link rods, ducted fans, thrust arrows scaled
//! with λ, the CoG), and JSON channels (schema encoding `jsonschema`, message encoding `json`):
//! `/setpoint`, `/state_estimate`, `/errors`, `/wrench` (desired and truncated), `/command`
//! (λ, φ, θ, joint targets, the thrust actually produced), `/allocation`, `/sensors`,
//! `/true_state`.
//!
//! Log times are simulated time in nanoseconds. The file is finished when the run ends
//! ([`SimObserver::on_finish`]), by [`McapLogger::finish`], or when the logger is dropped, so an
//! interrupted or diverged run still leaves a valid file.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde_json::{json, Value};

use crate::controller::ControllerOutput;
use crate::foxglove_schemas as schemas;
use crate::run::RunReport;
use crate::sensors::SensorReadings;
use crate::simulation::{SimObserver, Simulation};
use crate::SimError;

/// Topic names of the channels written.
pub mod topics {
    /// `foxglove.FrameTransforms`.
    pub const TF: &str = "/tf";
    /// `foxglove.SceneUpdate`.
    pub const SCENE: &str = "/scene";
    /// Controller setpoint (JSON).
    pub const SETPOINT: &str = "/setpoint";
    /// Controller state estimate (JSON).
    pub const STATE_ESTIMATE: &str = "/state_estimate";
    /// Tracking errors (JSON).
    pub const ERRORS: &str = "/errors";
    /// Desired and truncated wrench (JSON).
    pub const WRENCH: &str = "/wrench";
    /// Actuator commands λ, φ, θ, q (JSON).
    pub const COMMAND: &str = "/command";
    /// Allocation status (JSON).
    pub const ALLOCATION: &str = "/allocation";
    /// Sensor readings the controller saw (JSON).
    pub const SENSORS: &str = "/sensors";
    /// Ground truth (JSON).
    pub const TRUE_STATE: &str = "/true_state";
    /// Faults as they start (JSON, [`crate::faults`]).
    pub const FAULTS: &str = "/faults";
    /// Every topic, in registration order.
    pub const ALL: [&str; 11] = [
        TF,
        SCENE,
        SETPOINT,
        STATE_ESTIMATE,
        ERRORS,
        WRENCH,
        COMMAND,
        ALLOCATION,
        SENSORS,
        TRUE_STATE,
        FAULTS,
    ];
}

/// Logger settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McapLoggerConfig {
    /// Rate of `/tf`, `/scene` and `/true_state` \[Hz\], default 50 (at most one per physics step).
    pub visual_rate: f64,
    /// Thrust arrow length per newton [m/N], default 0.02 (30 N → 0.6 m).
    pub arrow_length_per_newton: f64,
}

impl Default for McapLoggerConfig {
    fn default() -> Self {
        Self {
            visual_rate: 50.0,
            arrow_length_per_newton: 0.02,
        }
    }
}

/// Writes a run to an MCAP file (see the module documentation).
pub struct McapLogger {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    config: McapLoggerConfig,
    last_visual_time: Option<f64>,
    last_time_ns: u64,
    faults_logged: usize,
}

fn time_json(t: f64) -> Value {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn vec_json(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat_json(q: &UnitQuaternion<f64>) -> Value {
    json!({"x": q.i, "y": q.j, "z": q.k, "w": q.w})
}

fn transform_json(t: f64, parent: &str, child: &str, pose: &Isometry3<f64>) -> Value {
    json!({
        "timestamp": time_json(t),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": vec_json(&pose.translation.vector),
        "rotation": quat_json(&pose.rotation),
    })
}

fn pose_json(position: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Value {
    json!({"position": vec_json(&position), "orientation": quat_json(&orientation)})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

impl McapLogger {
    /// Creates `path` and registers every channel.
    pub fn create(path: impl AsRef<Path>, config: McapLoggerConfig) -> Result<Self, SimError> {
        let file = File::create(path.as_ref())?;
        let mut writer = mcap::WriteOptions::new()
            .library("aerolink-sim")
            .create(BufWriter::new(file))?;
        let mut channels = BTreeMap::new();
        let meta = BTreeMap::new();
        let tf_schema = writer.add_schema(
            schemas::FRAME_TRANSFORMS,
            "jsonschema",
            schemas::frame_transforms_schema().as_bytes(),
        )?;
        channels.insert(
            topics::TF,
            writer.add_channel(tf_schema, topics::TF, "json", &meta)?,
        );
        let scene_schema = writer.add_schema(
            schemas::SCENE_UPDATE,
            "jsonschema",
            schemas::scene_update_schema().as_bytes(),
        )?;
        channels.insert(
            topics::SCENE,
            writer.add_channel(scene_schema, topics::SCENE, "json", &meta)?,
        );
        let json_channels: [(&'static str, &str, &str, &[&str]); 9] = [
            (
                topics::SETPOINT,
                "aerolink.Setpoint",
                "controller setpoint",
                &["setpoint"],
            ),
            (
                topics::STATE_ESTIMATE,
                "aerolink.StateEstimate",
                "controller state estimate",
                &["estimate"],
            ),
            (
                topics::ERRORS,
                "aerolink.Errors",
                "tracking errors",
                &["errors"],
            ),
            (
                topics::WRENCH,
                "aerolink.Wrench",
                "desired and truncated wrench [fx, fy, fz, tx, ty, tz] in the CoG frame [N, N m]",
                &["desired", "truncated"],
            ),
            (
                topics::COMMAND,
                "aerolink.Command",
                "commands: lambda [N], phi, theta, q [rad]; thrust produced [N]",
                &["lambda", "phi", "theta", "q_pitch", "q_yaw", "thrust"],
            ),
            (
                topics::ALLOCATION,
                "aerolink.AllocationStatus",
                "allocation status",
                &["status"],
            ),
            (
                topics::SENSORS,
                "aerolink.SensorReadings",
                "what the controller saw",
                &["mocap", "gyro", "q_pitch", "q_yaw", "phi", "theta"],
            ),
            (
                topics::TRUE_STATE,
                "aerolink.TrueState",
                "ground truth: root pose/twist, CoG, joints, gimbals, momentum (world, SI)",
                &[
                    "root_position",
                    "root_attitude_wxyz",
                    "root_velocity",
                    "root_angular_velocity",
                    "cog",
                    "cog_velocity",
                    "q_pitch",
                    "q_yaw",
                    "phi",
                    "theta",
                    "linear_momentum",
                    "angular_momentum",
                ],
            ),
            (
                topics::FAULTS,
                "aerolink.Fault",
                "a fault that started (kind, time [s], rotor 1-based, scale, duration, delay)",
                &["fault"],
            ),
        ];
        for (topic, title, description, fields) in json_channels {
            let schema = writer.add_schema(
                title,
                "jsonschema",
                schemas::object_schema(title, description, fields).as_bytes(),
            )?;
            channels.insert(topic, writer.add_channel(schema, topic, "json", &meta)?);
        }
        Ok(Self {
            writer: Some(writer),
            channels,
            sequence: 0,
            config,
            last_visual_time: None,
            last_time_ns: 0,
            faults_logged: 0,
        })
    }

    /// Writes one JSON message on `topic` at simulated time `time` \[s\]. Log times never go
    /// backwards (a time before the last message's is logged at the last message's time).
    pub fn write_json<T: serde::Serialize + ?Sized>(
        &mut self,
        topic: &str,
        time: f64,
        value: &T,
    ) -> Result<(), SimError> {
        let Some(&channel_id) = self.channels.get(topic) else {
            return Err(SimError::UnknownTopic {
                topic: topic.to_string(),
            });
        };
        let Some(writer) = self.writer.as_mut() else {
            return Err(SimError::LogFinished);
        };
        let ns = ((time.max(0.0) * 1e9).round() as u64).max(self.last_time_ns);
        self.last_time_ns = ns;
        let data = serde_json::to_vec(value)?;
        writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            },
            &data,
        )?;
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    /// Registers one more JSON channel (schema encoding `jsonschema`) on `topic`, with the
    /// given schema title, description and field names.
    pub fn add_json_channel(
        &mut self,
        topic: &'static str,
        title: &str,
        description: &str,
        fields: &[&str],
    ) -> Result<(), SimError> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(SimError::LogFinished);
        };
        let schema = writer.add_schema(
            title,
            "jsonschema",
            schemas::object_schema(title, description, fields).as_bytes(),
        )?;
        let channel = writer.add_channel(schema, topic, "json", &BTreeMap::new())?;
        self.channels.insert(topic, channel);
        Ok(())
    }

    /// Writes the summary and footer; later writes fail. Idempotent.
    pub fn finish(&mut self) -> Result<(), SimError> {
        if let Some(mut w) = self.writer.take() {
            w.finish()?;
        }
        Ok(())
    }

    /// Writes `/tf`, `/scene` and `/true_state` for the current state of `sim`.
    pub fn write_visuals<const N: usize>(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        let t = sim.time();
        let world = sim.world();
        let params = *world.params();
        let mut transforms = Vec::with_capacity(4 * N + 1);
        let mut entities = Vec::with_capacity(2 * N + 1);
        for i in 0..N {
            let link = world.link_pose(i);
            let roll = world.roll_pose(i);
            let rotor = world.rotor_pose(i);
            let link_name = format!("link{}", i + 1);
            let roll_name = format!("gimbal{}_roll", i + 1);
            let rotor_name = format!("rotor{}", i + 1);
            transforms.push(transform_json(t, "world", &link_name, &link));
            transforms.push(transform_json(
                t,
                &link_name,
                &roll_name,
                &(link.inverse() * roll),
            ));
            transforms.push(transform_json(
                t,
                &roll_name,
                &rotor_name,
                &(roll.inverse() * rotor),
            ));
            let length = params.links[i].joint.pitch_origin[0].abs().max(0.05);
            entities.push(json!({
                "timestamp": time_json(t),
                "frame_id": link_name,
                "id": link_name,
                "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": true,
                "cubes": [{
                    "pose": pose_json(Vector3::new(length / 2.0, 0.0, 0.0), UnitQuaternion::identity()),
                    "size": {"x": length, "y": 0.04, "z": 0.04},
                    "color": color(0.25, 0.45, 0.85, 1.0),
                }],
            }));
            let lambda = sim.thrust()[i];
            let arm = params.links[i].gimbal.rotor_arm;
            let to_z =
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -std::f64::consts::FRAC_PI_2);
            entities.push(json!({
                "timestamp": time_json(t),
                "frame_id": rotor_name,
                "id": rotor_name,
                "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": true,
                "spheres": [
                    {"pose": pose_json(Vector3::new(0.0, arm, 0.0), UnitQuaternion::identity()),
                     "size": {"x": 0.09, "y": 0.09, "z": 0.05}, "color": color(0.3, 0.3, 0.3, 0.9)},
                    {"pose": pose_json(Vector3::new(0.0, -arm, 0.0), UnitQuaternion::identity()),
                     "size": {"x": 0.09, "y": 0.09, "z": 0.05}, "color": color(0.3, 0.3, 0.3, 0.9)},
                ],
                "arrows": [{
                    "pose": pose_json(Vector3::zeros(), to_z),
                    "shaft_length": (lambda * self.config.arrow_length_per_newton).max(1e-3),
                    "shaft_diameter": 0.015,
                    "head_length": 0.05,
                    "head_diameter": 0.04,
                    "color": color(0.95, 0.35, 0.1, 1.0),
                }],
            }));
        }
        for i in 0..N.saturating_sub(1) {
            transforms.push(transform_json(
                t,
                "world",
                &format!("inter_joint{}", i + 1),
                &world.inter_joint_pose(i),
            ));
        }
        let (cog, cog_velocity) = world.cog();
        let root = world.root_pose();
        let cog_pose = Isometry3::from_parts(cog.into(), root.rotation);
        transforms.push(transform_json(t, "world", "cog", &cog_pose));
        entities.push(json!({
            "timestamp": time_json(t),
            "frame_id": "cog",
            "id": "cog",
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": true,
            "spheres": [{"pose": pose_json(Vector3::zeros(), UnitQuaternion::identity()),
                         "size": {"x": 0.05, "y": 0.05, "z": 0.05}, "color": color(0.1, 0.8, 0.2, 1.0)}],
        }));
        self.write_json(topics::TF, t, &json!({ "transforms": transforms }))?;
        self.write_json(
            topics::SCENE,
            t,
            &json!({ "deletions": [], "entities": entities }),
        )?;
        let (v, w) = world.root_twist();
        let js = world.joint_state();
        let m = world.momentum();
        let q = root.rotation;
        self.write_json(
            topics::TRUE_STATE,
            t,
            &json!({
                "time": t,
                "root_position": root.translation.vector.as_slice(),
                "root_attitude_wxyz": [q.w, q.i, q.j, q.k],
                "root_velocity": v.as_slice(),
                "root_angular_velocity": w.as_slice(),
                "cog": cog.as_slice(),
                "cog_velocity": cog_velocity.as_slice(),
                "q_pitch": &js.q.pitch[..N.saturating_sub(1)],
                "q_yaw": &js.q.yaw[..N.saturating_sub(1)],
                "phi": js.phi.as_slice(),
                "theta": js.theta.as_slice(),
                "linear_momentum": m.linear.as_slice(),
                "angular_momentum": m.angular.as_slice(),
            }),
        )?;
        self.last_visual_time = Some(t);
        Ok(())
    }
}

impl Drop for McapLogger {
    fn drop(&mut self) {
        // A failure here cannot be reported; `finish` / `on_finish` report it when called.
        let _ = self.finish();
    }
}

impl<const N: usize> SimObserver<N> for McapLogger {
    fn on_control(
        &mut self,
        sim: &Simulation<N>,
        sensors: &SensorReadings<N>,
        output: &ControllerOutput<N>,
    ) -> Result<(), SimError> {
        let t = sim.time();
        let d = &output.diagnostics;
        if let Some(v) = &d.setpoint {
            self.write_json(topics::SETPOINT, t, &json!({"time": t, "setpoint": v}))?;
        }
        if let Some(v) = &d.estimate {
            self.write_json(
                topics::STATE_ESTIMATE,
                t,
                &json!({"time": t, "estimate": v}),
            )?;
        }
        if let Some(v) = &d.errors {
            self.write_json(topics::ERRORS, t, &json!({"time": t, "errors": v}))?;
        }
        if d.desired_wrench.is_some() || d.truncated_wrench.is_some() {
            self.write_json(
                topics::WRENCH,
                t,
                &json!({"time": t, "desired": d.desired_wrench, "truncated": d.truncated_wrench}),
            )?;
        }
        if let Some(v) = &d.allocation {
            self.write_json(topics::ALLOCATION, t, &json!({"time": t, "status": v}))?;
        }
        let c = &output.command;
        self.write_json(
            topics::COMMAND,
            t,
            &json!({
                "time": t,
                "lambda": c.lambda.as_slice(),
                "phi": c.phi.as_slice(),
                "theta": c.theta.as_slice(),
                "q_pitch": &c.joints.pitch[..N.saturating_sub(1)],
                "q_yaw": &c.joints.yaw[..N.saturating_sub(1)],
                "thrust": sim.thrust().as_slice(),
            }),
        )?;
        self.write_json(topics::SENSORS, t, &sensors.to_json())?;
        if self.last_visual_time.is_none() {
            self.write_visuals(sim)?;
        }
        Ok(())
    }

    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        let started = sim.fault_events();
        while let Some(fault) = started.get(self.faults_logged) {
            let t = sim.time();
            self.write_json(topics::FAULTS, t, &json!({"time": t, "fault": fault}))?;
            self.faults_logged += 1;
        }
        let due = match self.last_visual_time {
            None => true,
            Some(last) => {
                self.config.visual_rate > 0.0
                    && sim.time() - last >= 1.0 / self.config.visual_rate - 1e-9
            }
        };
        if due {
            self.write_visuals(sim)?;
        }
        Ok(())
    }

    fn on_finish(&mut self, sim: &Simulation<N>, report: &RunReport) -> Result<(), SimError> {
        if self.writer.is_some() && self.last_visual_time != Some(sim.time()) {
            self.write_visuals(sim)?;
        }
        let _ = report;
        self.finish()
    }
}
