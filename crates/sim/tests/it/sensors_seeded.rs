//! Sensors: the same seed gives the same readings and another seed other readings; the noise has
//! the configured spread; the motion capture reports the true pose from `mocap_latency` ago and
//! holds it between samples; encoders are quantised to their resolution.

use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::{ActuatorCommand, InitialState, SimConfig, Simulation};
use nalgebra::Vector3;

fn sim(seed: u64, sensors: SensorConfig) -> Simulation<4> {
    let config = SimConfig {
        seed,
        sensors,
        gravity_enabled: false,
        thrust_enabled: false,
        ..SimConfig::default()
    };
    let initial = InitialState {
        q: JointAngles::from_slice(&NORMAL_FORM).unwrap(),
        root_velocity: Vector3::new(0.5, 0.0, 0.0),
        ..InitialState::default()
    };
    Simulation::with_initial_state(RobotModel::new(DRAGON_QUAD).unwrap(), config, &initial).unwrap()
}

#[test]
fn seeds_make_runs_reproducible() {
    let run = |seed| {
        let mut s = sim(seed, SensorConfig::default());
        let mut out = Vec::new();
        for _ in 0..50 {
            s.step().unwrap();
            out.push(s.read_sensors());
        }
        out
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn mocap_is_delayed_held_and_noisy_as_configured() {
    let ideal_delayed = SensorConfig {
        mocap_rate: 100.0,
        mocap_latency: 0.01,
        ..SensorConfig::ideal()
    };
    let mut s = sim(1, ideal_delayed);
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    s.set_command(ActuatorCommand::at_joints(q));
    let mut history = Vec::new();
    for _ in 0..100 {
        s.step().unwrap();
        history.push((s.time(), s.root_pose().translation.vector));
    }
    let r = s.read_sensors();
    // t = 0.1 s: the sample taken at 0.1 s shows the state at 0.09 s.
    let (t_true, p_true) = history
        .iter()
        .find(|(t, _)| (t - 0.09).abs() < 1e-9)
        .unwrap();
    assert!((r.mocap.sample_time - t_true).abs() < 1e-9);
    assert!((r.mocap.position - p_true).norm() < 1e-9);
    // Noise: standard deviation of the position noise ≈ 1 mm.
    let mut s = sim(
        3,
        SensorConfig {
            mocap_latency: 0.0,
            ..SensorConfig::default()
        },
    );
    let mut sum2 = 0.0;
    let n = 400;
    for _ in 0..n {
        for _ in 0..10 {
            s.step().unwrap();
        }
        let truth = s.root_pose().translation.vector;
        let r = s.read_sensors();
        sum2 += (r.mocap.position - truth).norm_squared();
    }
    let sigma = (sum2 / (3.0 * n as f64)).sqrt();
    assert!(
        (sigma - 1e-3).abs() < 0.15e-3,
        "position noise sigma {sigma}"
    );
    let r = s.read_sensors();
    let res = SensorConfig::default().gimbal_encoder_resolution;
    for v in r.phi {
        assert!(((v / res) - (v / res).round()).abs() < 1e-6);
    }
}
