//! A push is an impulse on the whole robot: with gravity and thrust off, 20 N for 0.1 s on the
//! end of link 4 (the `disturbance` scenario's push) changes the total linear momentum by
//! F Δt = 2 N s (Newton's second law for the system; where the force acts only decides how much
//! of it turns into rotation). (The CoG *position* is another matter: measured 2026-12-17 with
//! gravity on, the CoG moved 3.3 mm along the push in the 0.1 s while the integral of its
//! velocity is F t² / 2m = 13.6 mm, with the robot yawing at 0.98 rad/s; see
//! docs/src/your-robot.md, "MuJoCo check". Not asserted here: it is what disagrees.)

use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::simulation::ExternalPush;
use aerolink_sim::{InitialState, SimConfig, Simulation};
use nalgebra::Vector3;

#[test]
fn a_push_changes_the_linear_momentum_by_its_impulse() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let config = SimConfig {
        gravity_enabled: false,
        thrust_enabled: false,
        sensors: SensorConfig::ideal(),
        ..SimConfig::default()
    };
    let initial = InitialState {
        q: JointAngles::from_slice(&NORMAL_FORM).unwrap(),
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, config, &initial).unwrap();
    sim.set_push(Some(ExternalPush {
        link: 3,
        force: Vector3::new(0.0, 20.0, 0.0),
        start: 0.0,
        duration: 0.1,
    }));
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let p = sim.momentum().linear;
    let (_, v) = sim.cog();
    eprintln!("P after the push {p:?}, CoG velocity {v:?}");
    assert!((p - Vector3::new(0.0, 2.0, 0.0)).norm() < 0.02, "{p:?}");
}
