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

/// Gimbal 1's roll angle after a roll step of `step` \[rad\] with the link held fixed (fixed
/// root, gravity and thrust off, ideal sensors), robot `params` in the normal form, under
/// `servo`, physics step `dt` \[s\]: `(time, φ, φ̇)` per physics step for `duration` \[s\], and
/// the roll inertia I_φ of gimbal 1. Also used by `roll_inertia_step`.
pub(crate) fn roll_step(
    params: &aerolink_core::multilink::RobotParams<4>,
    servo: aerolink_sim::config::GimbalServoModel,
    step: f64,
    duration: f64,
    dt: f64,
) -> (Vec<(f64, f64, f64)>, f64) {
    let model = RobotModel::new(*params).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let config = SimConfig {
        fixed_root: true,
        gravity_enabled: false,
        thrust_enabled: false,
        sensors: SensorConfig::ideal(),
        gimbal_servo_model: servo,
        physics_dt: dt,
        ..SimConfig::default()
    };
    let initial = InitialState {
        q,
        ..InitialState::default()
    };
    let i_phi = aerolink_sim::world::gimbal_axis_inertias(model.params(), 0, 0.0).0;
    let mut sim = Simulation::with_initial_state(model, config, &initial).unwrap();
    let mut cmd = ActuatorCommand::at_joints(q);
    cmd.phi[0] = step;
    sim.set_command(cmd);
    let mut out = Vec::new();
    for _ in 0..(duration / config.physics_dt).round() as usize {
        sim.step().unwrap();
        let s = sim.joint_state();
        out.push((sim.time(), s.phi[0], s.phi_rate[0]));
    }
    (out, i_phi)
}

/// The source simulator's servo (Gazebo effort PID p = 50 N m/rad, d = 0, URDF damping
/// c = 0.1 N m s/rad; issue 15 item 6) with the link held fixed is the damped oscillator
/// `I φ̈ + c φ̇ + p φ = p φ_des`, ω_n = √(p/I), ζ = c/(2 √(p I)): a 0.02 rad step (1 N m,
/// below the 3 N m effort limit) follows its closed form (the core's eq. 13 solution with
/// k_p = p/I, k_d = c/I) within 1 % of the step over 0.4 s at a 0.1 ms physics step. (At the
/// default 1 ms step the error is 4.2 %, 2.1 % at 0.5 ms, 0.8 % at 0.2 ms: first order in the
/// step, rapier's semi-implicit Euler at ω_n dt = 0.094, not the servo model.)
#[test]
fn source_pid_step_is_the_damped_oscillator_of_p_and_the_urdf_damping() {
    let servo = aerolink_sim::config::GimbalServoModel::source_pid();
    let step = 0.02;
    let (trace, i_phi) = roll_step(&DRAGON_QUAD, servo, step, 0.4, 1e-4);
    let (p, c) = (50.0, 0.1);
    let closed = ServoParams {
        kp: p / i_phi,
        kd: c / i_phi,
        inertia: 0.0,
    };
    let worst = trace
        .iter()
        .map(|&(t, phi, _)| (phi - closed.step_response(t, 0.0, step)).abs() / step)
        .fold(0.0f64, f64::max);
    println!(
        "source PID: I_phi {i_phi:.5}, omega_n {:.1} rad/s, zeta {:.3}, worst error {:.3} % of the step",
        closed.natural_frequency(),
        closed.damping_ratio(),
        100.0 * worst
    );
    assert!(worst < 0.01, "{:.3} %", 100.0 * worst);
}

/// The hardware-like position servo (issue 15 item 6) with the link held fixed: a 1 rad step
/// reaches the goal register 10 ms (the default command delay) later; while the error
/// saturates the duty (> τ_max/k_p = 0.22 rad) the motor gives `τ = τ_max (1 − φ̇/ω_max)`, so
/// `φ̇ = ω_max (1 − e^{−s/T})`, `φ = ω_max (s − T (1 − e^{−s/T}))`, T = I ω_max/τ_max, s = t −
/// 10 ms (within 1 % of the step up to φ = 0.7 rad); the rate never exceeds ω_max = 12.5
/// rad/s; after 1 s the angle rests within one encoder pulse (0.001534 rad) of the quantised
/// goal.
#[test]
fn position_servo_step_is_delayed_torque_and_speed_limited_and_ends_on_the_quantised_goal() {
    let servo = aerolink_sim::config::GimbalServoModel::position();
    let step = 1.0;
    let (trace, i_phi) = roll_step(&DRAGON_QUAD, servo, step, 1.0, 1e-3);
    let (tau_max, w_max, delay, pulse) = (3.0, 12.5, 0.01, 0.001534);
    let t_m = i_phi * w_max / tau_max;
    let mut worst = 0.0f64;
    let mut max_rate = 0.0f64;
    for &(t, phi, rate) in &trace {
        max_rate = max_rate.max(rate.abs());
        let s = (t - delay).max(0.0);
        let expected = w_max * (s - t_m * (1.0 - (-s / t_m).exp()));
        if expected <= 0.7 {
            worst = worst.max((phi - expected).abs() / step);
        }
    }
    let goal = (step / pulse).round() * pulse;
    let (_, last, _) = trace[trace.len() - 1];
    println!(
        "position servo: I_phi {i_phi:.5}, T {t_m:.4} s, worst saturated-phase error {:.3} %, max rate {max_rate:.3} rad/s, final error {:.2} pulses",
        100.0 * worst,
        (last - goal) / pulse
    );
    assert!(
        worst < 0.01,
        "saturated phase off by {:.3} %",
        100.0 * worst
    );
    assert!(max_rate <= w_max * (1.0 + 1e-3), "rate {max_rate}");
    assert!((last - goal).abs() <= pulse, "final {last} vs goal {goal}");
}
