//! With the link held fixed (fixed root, gravity and thrust off), gimbal 1's roll angle answers
//! a step of its target like the closed-form solution of eq. 13,
//! `φ̈ = k_φ,p (φ_des − φ) − k_φ,d φ̇`, within 1 % of the step over 0.6 s; likewise its pitch
//! angle for eq. 14. The servo applies its acceleration times the gimbal's real inertia about the
//! axis (roll + pitch modules with their CoG offsets), so the real masses act on the link.
//! The closed form is the core's `ServoParams::step_response` (checked there against the ODE).

use aerolink_core::control::actuators::ServoParams;
use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::{ActuatorCommand, InitialState, SimConfig, Simulation};

fn worst_error(roll: bool, dt: f64) -> f64 {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let config = SimConfig {
        physics_dt: dt,
        fixed_root: true,
        gravity_enabled: false,
        thrust_enabled: false,
        sensors: SensorConfig::ideal(),
        ..SimConfig::default()
    };
    let initial = InitialState {
        q,
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, config, &initial).unwrap();
    let step = 0.5;
    let mut cmd = ActuatorCommand::at_joints(q);
    if roll {
        cmd.phi[0] = step;
    } else {
        cmd.theta[0] = step;
    }
    sim.set_command(cmd);
    let g = config.gimbal_servo;
    let (kp, kd) = if roll {
        (g.roll_kp, g.roll_kd)
    } else {
        (g.pitch_kp, g.pitch_kd)
    };
    let mut worst = 0.0f64;
    for _ in 0..(0.6 / dt).round() as usize {
        sim.step().unwrap();
        let s = sim.joint_state();
        let angle = if roll { s.phi[0] } else { s.theta[0] };
        let expected = ServoParams {
            kp,
            kd,
            inertia: 0.0,
        }
        .step_response(sim.time(), 0.0, step);
        worst = worst.max((angle - expected).abs() / step);
    }
    worst
}

#[test]
fn roll_step_matches_eq13_closed_form() {
    let e = worst_error(true, 1e-3);
    println!("roll step: worst error {:.3} % of the step", 100.0 * e);
    assert!(e < 0.01, "roll step response off by {:.3} %", 100.0 * e);
}

#[test]
fn pitch_step_matches_eq14_closed_form() {
    let e = worst_error(false, 1e-3);
    println!("pitch step: worst error {:.3} % of the step", 100.0 * e);
    assert!(e < 0.01, "pitch step response off by {:.3} %", 100.0 * e);
}
