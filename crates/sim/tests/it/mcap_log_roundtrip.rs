//! A logged run reads back with the mcap crate: every channel is there with its Foxglove or
//! aerolink schema (`jsonschema`, messages `json`), message counts match the control and visual
//! rates, log times never go backwards, and messages parse as JSON with the expected fields.
//! A run that diverges, and a logger that is dropped without being finished, still leave a
//! valid file (summary and footer written).

use std::collections::BTreeMap;

use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::controller::{ControlDiagnostics, ControllerError, ControllerOutput};
use aerolink_sim::mcap_log::topics;
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::{
    ActuatorCommand, InitialState, McapLogger, McapLoggerConfig, RunOutcome, SimConfig,
    SimObserver, Simulation,
};

const HOVER: [f64; 4] = [15.717, 20.784, 20.345, 15.278];

fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("aerolink-sim-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Per topic: (message count, schema name, message encoding).
type Channels = BTreeMap<String, (usize, String, String)>;
/// (topic, log time [ns], message) in file order.
type Messages = Vec<(String, u64, serde_json::Value)>;

fn read_back(path: &std::path::Path) -> (Channels, Messages) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the file has a summary section");
    let mut channels = BTreeMap::new();
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(c.message_encoding, "json");
        channels.insert(
            c.topic.clone(),
            (0usize, schema.name.clone(), c.message_encoding.clone()),
        );
    }
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if let Some(entry) = channels.get_mut(&m.channel.topic) {
            entry.0 += 1;
        }
        messages.push((m.channel.topic.clone(), m.log_time, v));
    }
    (channels, messages)
}

fn hover_sim(config: SimConfig) -> Simulation<4> {
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let initial = InitialState {
        q,
        lambda: HOVER,
        ..InitialState::default()
    };
    Simulation::with_initial_state(RobotModel::new(DRAGON_QUAD).unwrap(), config, &initial).unwrap()
}

#[test]
fn one_second_run_reads_back_with_all_channels_and_rates() {
    let path = temp_path("run.mcap");
    let mut sim = hover_sim(SimConfig::default());
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut controller = |t: f64,
                          s: &SensorReadings<4>|
     -> Result<ControllerOutput<4>, ControllerError> {
        Ok(ControllerOutput {
            command: ActuatorCommand {
                joints: q,
                lambda: HOVER,
                phi: [0.0; 4],
                theta: [0.0; 4],
            },
            diagnostics: ControlDiagnostics {
                setpoint: Some(serde_json::json!({"position": [0.0, 0.0, 1.0]})),
                estimate: Some(serde_json::json!({"root_position": s.mocap.position.as_slice()})),
                errors: Some(serde_json::json!({"t": t})),
                desired_wrench: Some([0.0, 0.0, 72.1, 0.0, 0.0, 0.0]),
                truncated_wrench: Some([0.0, 0.0, 72.1, 0.0, 0.0, 0.0]),
                allocation: Some(serde_json::json!({"mode": "test", "residual": 0.0})),
            },
        })
    };
    {
        let mut logger = McapLogger::create(&path, McapLoggerConfig::default()).unwrap();
        let mut observers: [&mut dyn SimObserver<4>; 1] = [&mut logger];
        let report = sim.run(1.0, &mut controller, &mut observers).unwrap();
        assert_eq!(report.outcome, RunOutcome::Completed);
        assert_eq!(report.control_updates, 40);
    }
    let (channels, messages) = read_back(&path);
    for topic in topics::ALL {
        assert!(channels.contains_key(topic), "missing channel {topic}");
    }
    assert_eq!(channels[topics::TF].1, "foxglove.FrameTransforms");
    assert_eq!(channels[topics::SCENE].1, "foxglove.SceneUpdate");
    // 40 Hz control updates over 1 s (t = 0, 0.025, …, 0.975).
    for topic in [
        topics::SETPOINT,
        topics::STATE_ESTIMATE,
        topics::ERRORS,
        topics::WRENCH,
        topics::COMMAND,
        topics::ALLOCATION,
        topics::SENSORS,
    ] {
        assert_eq!(channels[topic].0, 40, "{topic}");
    }
    // 50 Hz visuals: t = 0, 0.02, …, 1.0 → 51 messages.
    for topic in [topics::TF, topics::SCENE, topics::TRUE_STATE] {
        assert_eq!(channels[topic].0, 51, "{topic}");
    }
    let mut last = 0u64;
    for (topic, t, _) in &messages {
        assert!(*t >= last, "log time goes backwards on {topic}");
        last = *t;
    }
    assert_eq!(last, 1_000_000_000);
    let tf = messages.iter().find(|m| m.0 == topics::TF).unwrap();
    let frames: Vec<String> = tf.2["transforms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["child_frame_id"].as_str().unwrap().to_string())
        .collect();
    for f in [
        "link1",
        "link4",
        "gimbal1_roll",
        "rotor4",
        "inter_joint3",
        "cog",
    ] {
        assert!(
            frames.contains(&f.to_string()),
            "frame {f} missing from /tf"
        );
    }
    let scene = messages.iter().find(|m| m.0 == topics::SCENE).unwrap();
    let arrows = scene.2["entities"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e.get("arrows").is_some())
        .count();
    assert_eq!(arrows, 4, "one thrust arrow per rotor");
    let command = messages.iter().find(|m| m.0 == topics::COMMAND).unwrap();
    assert_eq!(command.2["lambda"].as_array().unwrap().len(), 4);
}

#[test]
fn diverged_run_and_dropped_logger_leave_valid_files() {
    // Full thrust on every rotor: the robot climbs away and passes the 0.2 m divergence bound.
    let path = temp_path("diverged.mcap");
    let mut config = SimConfig::default();
    config.divergence.max_distance = 0.2;
    let mut sim = hover_sim(config);
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut controller = aerolink_sim::HoldController {
        command: ActuatorCommand {
            joints: q,
            lambda: [30.0; 4],
            phi: [0.0; 4],
            theta: [0.0; 4],
        },
    };
    let mut logger = McapLogger::create(&path, McapLoggerConfig::default()).unwrap();
    let mut observers: [&mut dyn SimObserver<4>; 1] = [&mut logger];
    let report = sim.run(10.0, &mut controller, &mut observers).unwrap();
    assert!(
        matches!(report.outcome, RunOutcome::Diverged { .. }),
        "{:?}",
        report.outcome
    );
    assert!(report.end_time < 10.0);
    drop(logger);
    let (channels, messages) = read_back(&path);
    assert!(channels[topics::COMMAND].0 > 0);
    assert!(!messages.is_empty());

    // A logger dropped mid-run (e.g. unwinding after a panic) finishes the file in Drop.
    let path = temp_path("dropped.mcap");
    {
        let mut logger = McapLogger::create(&path, McapLoggerConfig::default()).unwrap();
        let sim = hover_sim(SimConfig::default());
        logger.write_visuals(&sim).unwrap();
    }
    let (channels, messages) = read_back(&path);
    assert_eq!(channels[topics::TF].0, 1);
    assert_eq!(messages.len(), 3);
}

/// Raises the stop flag (what the CLI's Ctrl-C handler does) once the run passes `at` seconds.
struct StopAt {
    at: f64,
    flag: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl SimObserver<4> for StopAt {
    fn on_step(&mut self, sim: &Simulation<4>) -> Result<(), aerolink_sim::SimError> {
        if sim.time() >= self.at {
            self.flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        Ok(())
    }
}

#[test]
fn interrupted_run_leaves_a_valid_file() {
    let path = temp_path("interrupted.mcap");
    let mut sim = hover_sim(SimConfig::default());
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    sim.set_stop_flag(flag.clone());
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut controller = aerolink_sim::HoldController {
        command: ActuatorCommand {
            joints: q,
            lambda: HOVER,
            phi: [0.0; 4],
            theta: [0.0; 4],
        },
    };
    let mut logger = McapLogger::create(&path, McapLoggerConfig::default()).unwrap();
    let mut stop = StopAt { at: 0.3, flag };
    let mut observers: [&mut dyn SimObserver<4>; 2] = [&mut logger, &mut stop];
    let report = sim.run(10.0, &mut controller, &mut observers).unwrap();
    assert_eq!(report.outcome, RunOutcome::Interrupted);
    assert!((report.end_time - 0.3).abs() < 2e-3, "{}", report.end_time);
    let (channels, _) = read_back(&path);
    // The flag is seen before the update due at 0.3 s: control updates at 0, 0.025, …, 0.275
    // (12), visuals every 20 ms up to 0.3 s (16).
    assert_eq!(channels[topics::COMMAND].0, 12);
    assert_eq!(channels[topics::TF].0, 16);
}
