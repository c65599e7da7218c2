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

/// The quad in the normal form, at rest, with gravity and thrust off and ideal sensors: no
/// force acts on it but what a test applies.
fn force_free_quad() -> Simulation<4> {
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
    Simulation::with_initial_state(model, config, &initial).unwrap()
}

#[test]
fn a_push_changes_the_linear_momentum_by_its_impulse() {
    let mut sim = force_free_quad();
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

/// Newton's first law for the whole robot: with gravity, thrust and pushes off and the root
/// spinning at 1 rad/s about z (joint rates zero), no external force acts, so the system CoG
/// must move in a straight line at its initial velocity. Compares the CoG position after
/// 0.5 s (from the bodies' poses) with the straight line of its velocity (from the bodies'
/// velocities).
///
/// **Fails today (2026-12-17), hence ignored**: the velocity stays constant (−0.2582, 0.0273)
/// → (−0.2580, 0.0274) m/s and its integral is the straight line (−0.129, 0.0137) m, but the
/// CoG of the poses moves (−0.154, 0.125) m. The world's reading is rapier's own state (unit
/// test `world::tests`): rapier's multibody integrates the poses inconsistently with its
/// velocities when the free root spins (the root link's centre of mass is off its frame
/// origin). This is the disturbance run's CoG lag against MuJoCo (docs/src/your-robot.md).
#[test]
#[ignore = "rapier's free multibody root: poses drift from the velocities under spin (2026-12-17, doc above)"]
fn a_spinning_robot_without_forces_keeps_its_cog_on_a_straight_line() {
    let mut sim = force_free_quad();
    sim.world_mut()
        .set_root_velocity(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 1.0));
    let (c0, v0) = sim.cog();
    let steps = 500;
    let dt = sim.world().dt();
    let mut integral = Vector3::zeros();
    let mut previous = v0;
    for _ in 0..steps {
        sim.step().unwrap();
        let (_, v) = sim.cog();
        integral += (previous + v) * 0.5 * dt;
        previous = v;
    }
    let (c1, v1) = sim.cog();
    let moved = c1 - c0;
    let expected = v0 * (steps as f64 * dt);
    eprintln!(
        "CoG moved {moved:?} m; straight line {expected:?} m; integral of v {integral:?} m; \
         v0 {v0:?}, v1 {v1:?}"
    );
    assert!(
        (moved - integral).norm() < 1e-3,
        "the CoG's positions ({moved:?}) and its velocities (integral {integral:?}) disagree"
    );
    assert!(
        (moved - expected).norm() < 1e-3,
        "{moved:?} vs {expected:?}"
    );
}
