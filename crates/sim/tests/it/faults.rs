//! Every fault kind of `aerolink_sim::faults` against what it must do, each compared with an
//! independent expectation: the rotor limits of the model, the closed-form servo step
//! response of DRAGON (13) (shifted by the delay, or frozen at the angle the gimbal had),
//! the motion-capture sample clock. Also the text form: both spellings, a round trip through
//! `Display`, and typed refusals.

use aerolink_core::control::actuators::ServoParams;
use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::faults::{Fault, FaultError, FaultKind, FaultSchedule};
use aerolink_sim::{ActuatorCommand, InitialState, SimConfig, Simulation};

fn parse(s: &str) -> Result<Fault, FaultError> {
    s.parse()
}

#[test]
fn faults_parse_in_both_spellings_and_round_trip_through_display() {
    assert_eq!(parse("rotor-out@5:2"), parse("rotor-out:2@5"));
    let expected = Fault {
        time: 5.0,
        kind: FaultKind::RotorOut { rotor: 1 },
    };
    assert_eq!(parse("rotor-out@5:2"), Ok(expected));
    for text in [
        "rotor-out@5:2",
        "rotor-weak@1.5:3:0.25",
        "gimbal-stuck@0:4",
        "mocap-loss@5:0.5",
        "servo-delay@2:0.02",
    ] {
        let fault = parse(text).unwrap();
        assert_eq!(parse(&fault.to_string()), Ok(fault), "{text}");
        assert_eq!(fault.to_string(), text);
    }
    assert!(matches!(parse("rotor-out"), Err(FaultError::Syntax { .. })));
    assert!(matches!(
        parse("spin@1:1"),
        Err(FaultError::UnknownKind { .. })
    ));
    assert!(matches!(
        parse("rotor-out@1"),
        Err(FaultError::Arguments { .. })
    ));
    assert!(matches!(
        parse("rotor-weak@1:1:2"),
        Err(FaultError::OutOfRange { .. })
    ));
    assert!(matches!(
        parse("rotor-out@1:x"),
        Err(FaultError::NotANumber { .. })
    ));
    assert!(matches!(
        FaultSchedule::new(vec![parse("rotor-out@1:5").unwrap()], 4),
        Err(FaultError::OutOfRange { .. })
    ));
}

fn fixed_sim(faults: &[&str], thrust: bool) -> Simulation<4> {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let config = SimConfig {
        fixed_root: true,
        gravity_enabled: false,
        thrust_enabled: thrust,
        sensors: SensorConfig::ideal(),
        ..SimConfig::default()
    };
    let initial = InitialState {
        q,
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, config, &initial).unwrap();
    let faults = faults.iter().map(|f| parse(f).unwrap()).collect();
    sim.set_faults(FaultSchedule::new(faults, 4).unwrap());
    sim
}

fn run_until(sim: &mut Simulation<4>, t: f64) {
    while sim.time() < t - 1e-9 {
        sim.step().unwrap();
    }
}

#[test]
fn a_rotor_out_gives_nothing_and_a_weak_rotor_at_most_k_times_its_maximum() {
    let mut sim = fixed_sim(&["rotor-out@0.5:2", "rotor-weak@0.5:3:0.2"], true);
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut cmd = ActuatorCommand::at_joints(q);
    cmd.lambda = [10.0; 4];
    sim.set_command(cmd);
    run_until(&mut sim, 0.45);
    // Before the faults every rotor has followed its command (first-order lag, eq. 12).
    for (i, t) in sim.thrust().iter().enumerate() {
        assert!(
            (t - 10.0).abs() < 0.05,
            "rotor {i}: {t} N before the faults"
        );
    }
    run_until(&mut sim, 1.0);
    let cap = 0.2 * DRAGON_QUAD.links[2].gimbal.thrust_max;
    let thrust = *sim.thrust();
    assert_eq!(thrust[1], 0.0);
    assert!(
        (thrust[2] - cap).abs() < 1e-12,
        "weak rotor {} N",
        thrust[2]
    );
    assert!((thrust[0] - 10.0).abs() < 1e-3 && (thrust[3] - 10.0).abs() < 1e-3);
    assert_eq!(sim.fault_events().len(), 2);
}

/// Roll step of `step` rad on gimbal 1 commanded at `t_cmd`; returns (t, φ) per physics step.
fn roll_after(sim: &mut Simulation<4>, t_cmd: f64, step: f64, until: f64) -> Vec<(f64, f64)> {
    run_until(sim, t_cmd);
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut cmd = ActuatorCommand::at_joints(q);
    cmd.phi[0] = step;
    sim.set_command(cmd);
    let mut out = Vec::new();
    while sim.time() < until - 1e-9 {
        sim.step().unwrap();
        out.push((sim.time(), sim.joint_state().phi[0]));
    }
    out
}

fn closed_form(t: f64, step: f64) -> f64 {
    let g = SimConfig::default().gimbal_servo;
    if t <= 0.0 {
        return 0.0;
    }
    ServoParams {
        kp: g.roll_kp,
        kd: g.roll_kd,
        inertia: 0.0,
    }
    .step_response(t, 0.0, step)
}

#[test]
fn a_servo_delay_shifts_the_step_response_by_the_delay() {
    let (delay, t_cmd, step) = (0.05, 0.2, 0.5);
    let mut sim = fixed_sim(&["servo-delay@0.1:0.05"], false);
    let worst = roll_after(&mut sim, t_cmd, step, 0.9)
        .iter()
        .map(|(t, phi)| (phi - closed_form(t - t_cmd - delay, step)).abs() / step)
        .fold(0.0_f64, f64::max);
    // Same bound as the undelayed step response test (1 % of the step at a 1 ms step).
    assert!(worst < 0.01, "delayed step off by {:.3} %", 100.0 * worst);
}

#[test]
fn a_stuck_gimbal_holds_the_angle_it_had_when_the_fault_started() {
    let (t_cmd, t_stuck, step) = (0.0, 0.03, 0.5);
    let mut sim = fixed_sim(&["gimbal-stuck@0.03:1"], false);
    let trace = roll_after(&mut sim, t_cmd, step, 1.0);
    let at_fault = closed_form(t_stuck, step);
    assert!(
        at_fault > 0.05 && at_fault < 0.45,
        "mid-step when it sticks"
    );
    let (_, end) = *trace.last().unwrap();
    // Held by the PD servo from a moving start: it settles on the angle of t = 0.03 s.
    assert!(
        (end - at_fault).abs() < 0.02 * step,
        "stuck at {end} rad, expected {at_fault} rad"
    );
    assert!((end - step).abs() > 0.5 * step, "it followed the command");
}

#[test]
fn motion_capture_loss_holds_the_last_sample_for_its_duration() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let config = SimConfig {
        fixed_root: true,
        gravity_enabled: false,
        thrust_enabled: false,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(model, config).unwrap();
    sim.set_faults(FaultSchedule::new(vec![parse("mocap-loss@0.2:0.3").unwrap()], 4).unwrap());
    let rate = config.sensors.mocap_rate;
    let latency = config.sensors.mocap_latency;
    let mut held = None;
    while sim.time() < 0.8 {
        sim.step().unwrap();
        let t = sim.time();
        let reading = sim.read_sensors();
        let fresh = (t * rate + 1e-9).floor() / rate - latency;
        if t > 0.21 && t < 0.5 {
            // No sample after the loss began: the one of t ≤ 0.2 s is held.
            let h = *held.get_or_insert(reading.mocap.sample_time);
            assert_eq!(reading.mocap.sample_time, h, "t = {t}");
            assert!(h <= 0.2, "t = {t}: sample of {h}");
        } else if t > 0.52 {
            assert!(
                (reading.mocap.sample_time - fresh).abs() < 2e-3,
                "t = {t}: sample of {}, expected {fresh}",
                reading.mocap.sample_time
            );
        }
    }
    assert!(held.is_some());
}
