//! Flying through faults (issue 18): the `rotor-failure` scenario and the faults of a hover.
//!
//! * `rotor-failure` (rotor 2 out at t = 5 s, normal form) with the 2026 rotors (36 N,
//!   `models/dragon_quad_36n.toml`), seeds 0–3: the monitor marks rotor 2 — and only it — out
//!   within 0.3 s, and the quad flies on (no divergence) in the three-rotor form, losing at
//!   most 0.3 m of altitude (the acceptance); the same, with RMS ‖e_r‖ ≤ 0.1 m from
//!   3 s after the failure, for the failure in the middle of the transformation and in the
//!   Fig. 6(c) pose (seeds 0–3; before the single-stage allocation with a rotor out, six of
//!   those eight runs diverged). Without the detection (monitor off) the same failure ends in
//!   a divergence. The integrator hold, with the paper's 30 N rotors (which run at their
//!   limits for 2 s after the failure), lowers the RMS error.
//! * A 0.5 s motion-capture loss in hover: no divergence, the CoG within 5 cm of its setpoint
//!   (the controller propagates its last estimate with the gyro).
//! * The monitor on in the `disturbance` scenario (a 20 N push) marks nothing out.

use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions};

/// The quad with the 2026 rotors (36 N), the numbers of `models/dragon_quad_36n.toml`.
fn quad_36n() -> RobotModel<4> {
    let mut params = DRAGON_QUAD;
    for link in params.links.iter_mut() {
        link.gimbal.thrust_max = 36.0;
    }
    RobotModel::new(params).expect("quad")
}

/// RMS ‖e_r‖ from 3 s after the failure of a run that had one.
fn rms_after_3s(s: &aerolink_scenarios::flight::ScenarioSummary) -> f64 {
    s.rotor_failure
        .as_ref()
        .and_then(|f| f.rms_e_r_after_3s)
        .expect("an RMS after the failure")
}

#[test]
fn rotor_failure_is_found_within_0_3_s_and_the_quad_flies_on() {
    for seed in 0..4 {
        let mut options = ScenarioOptions::default();
        options.config.seed = seed;
        let s = run_scenario(quad_36n(), Scenario::RotorFailure, &options, &mut []).expect("run");
        let failure = s.rotor_failure.as_ref().expect("a rotor failed");
        println!("seed {seed}: {} {failure:?}", s.outcome);
        assert_eq!(failure.rotor, 2);
        assert_eq!(s.rotors_out, vec![2], "seed {seed}");
        let delay = failure.detection_delay.expect("detected");
        assert!((0.0..=0.3).contains(&delay), "seed {seed}: {delay} s");
        assert!(s.diverged.is_none(), "seed {seed}: {}", s.outcome);
        assert!(failure.three_rotor_form_thrust.is_some_and(|t| t < 36.0));
        assert!(failure.altitude_loss <= 0.3, "seed {seed}: {failure:?}");
        assert!(
            failure.rms_e_r_after_3s.is_some_and(|r| r <= 0.1),
            "seed {seed}: {failure:?}"
        );
        assert!(s.gimbal_integral && s.integrator_hold);
    }
}

/// The gimbal integral (default on in the rotor-failure scenarios) against the same hover
/// without it: in the three-rotor form the gimbal servos settle off their commands under load
/// (rotor 4's roll 0.028 rad), and the pose controller's slow integrators leave that as a lasting
/// offset (RMS 0.122 m); with the integral the encoders read the allocation's angles and the
/// RMS from 3 s after the failure is 0.020 m (2026-12-18, seed 0).
#[test]
fn the_gimbal_integral_removes_the_offset_after_a_rotor_failure() {
    let run = |on: Option<bool>| {
        let options = ScenarioOptions {
            gimbal_integral: on,
            ..ScenarioOptions::default()
        };
        run_scenario(quad_36n(), Scenario::RotorFailure, &options, &mut []).expect("run")
    };
    let (with, without) = (run(None), run(Some(false)));
    let rms = rms_after_3s;
    println!("with {} m, without {} m", rms(&with), rms(&without));
    assert!(with.gimbal_integral && !without.gimbal_integral);
    assert!(with.diverged.is_none() && without.diverged.is_none());
    assert!(
        rms(&with) < 0.5 * rms(&without),
        "{} {}",
        rms(&with),
        rms(&without)
    );
}

/// The integrator hold (default on in the rotor-failure scenarios) against the same run without
/// it, with the paper's 30 N rotors: they run at their limits for about 2 s after the failure,
/// the held integrators do not wind up, and the RMS position error from 3 s after the failure
/// is smaller (2026-12-18: 0.078 against 0.189 m, seed 0). (With the 36 N rotors the command is
/// clamped for 0.05 s only and the hold changes nothing measurable.)
#[test]
fn holding_the_integrators_at_the_limits_lowers_the_error_after_a_rotor_failure() {
    let run = |hold: Option<bool>| {
        let options = ScenarioOptions {
            integrator_hold: hold,
            ..ScenarioOptions::default()
        };
        let quad = RobotModel::new(DRAGON_QUAD).expect("quad");
        run_scenario(quad, Scenario::RotorFailure, &options, &mut []).expect("run")
    };
    let held = run(None);
    let free = run(Some(false));
    let rms = rms_after_3s;
    println!("held {} m, not held {} m", rms(&held), rms(&free));
    assert!(held.diverged.is_none() && free.diverged.is_none());
    assert!(
        rms(&held) < 0.9 * rms(&free),
        "{} {}",
        rms(&held),
        rms(&free)
    );
}

/// Seeds 0–3 of a rotor-failure scenario with the 36 N rotors: detected within 0.3 s, no
/// divergence, altitude loss ≤ 0.3 m and RMS ‖e_r‖ ≤ 0.1 m from 3 s after the failure.
fn survived_within_the_acceptance(scenario: Scenario) {
    for seed in 0..4 {
        let mut options = ScenarioOptions::default();
        options.config.seed = seed;
        let s = run_scenario(quad_36n(), scenario, &options, &mut []).expect("run");
        let failure = s.rotor_failure.as_ref().expect("a rotor failed");
        println!("{scenario:?} seed {seed}: {} {failure:?}", s.outcome);
        assert_eq!(s.rotors_out, vec![2], "seed {seed}");
        assert!(
            failure
                .detection_delay
                .is_some_and(|d| (0.0..=0.3).contains(&d)),
            "seed {seed}: {failure:?}"
        );
        assert!(s.diverged.is_none(), "seed {seed}: {}", s.outcome);
        assert!(failure.altitude_loss <= 0.3, "seed {seed}: {failure:?}");
        assert!(
            failure.rms_e_r_after_3s.is_some_and(|r| r <= 0.1),
            "seed {seed}: {failure:?}"
        );
    }
}

#[test]
fn a_failure_in_the_middle_of_the_transformation_is_survived_with_the_2026_rotors() {
    survived_within_the_acceptance(Scenario::RotorFailureTransform);
}

#[test]
fn a_failure_in_the_fig6c_pose_is_survived_with_the_2026_rotors() {
    survived_within_the_acceptance(Scenario::RotorFailureRhombus);
}

#[test]
fn without_the_detection_the_same_failure_diverges() {
    let options = ScenarioOptions {
        rotor_monitor: Some(false),
        duration: Some(10.0),
        ..ScenarioOptions::default()
    };
    let s = run_scenario(quad_36n(), Scenario::RotorFailure, &options, &mut []).expect("run");
    println!("{} {:?}", s.outcome, s.rotor_failure);
    assert!(s.rotors_out.is_empty());
    assert!(s.diverged.is_some(), "{}", s.outcome);
}

#[test]
fn half_a_second_without_motion_capture_keeps_the_hover() {
    let options = ScenarioOptions {
        duration: Some(8.0),
        faults: vec!["mocap-loss@5:0.5".parse().expect("fault")],
        ..ScenarioOptions::default()
    };
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    let s = run_scenario(model, Scenario::Hover, &options, &mut []).expect("run");
    println!("{} max e_r {} m", s.outcome, s.max_position_error);
    assert!(s.diverged.is_none(), "{}", s.outcome);
    assert!(s.max_position_error < 0.05, "{} m", s.max_position_error);
    assert_eq!(s.faults.len(), 1);
}

#[test]
fn a_push_is_not_a_rotor_failure() {
    let options = ScenarioOptions {
        rotor_monitor: Some(true),
        ..ScenarioOptions::default()
    };
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    let s = run_scenario(model, Scenario::Disturbance, &options, &mut []).expect("run");
    assert!(s.diverged.is_none(), "{}", s.outcome);
    assert!(s.rotors_out.is_empty(), "{:?}", s.rotors_out);
}

/// The flight metrics' saturation time counts a rotor at its maximum, at its minimum λ_min or
/// at its fault cap (weak), not a rotor that is out (cap 0, e.g. a `rotor-out` fault). Samples
/// every 5 ms (1 ms physics steps, every fifth), each worth 5 ms.
#[test]
fn a_rotor_that_is_out_is_not_counted_as_saturated() {
    use aerolink_scenarios::flight::{FlightMetrics, MetricsSample};
    use nalgebra::{Matrix3, Vector3};
    let limits = [[2.0, 36.0]; 4];
    let phi_rate = [0.0; 4];
    let mut metrics = FlightMetrics::new(0.0, Vector3::zeros(), Matrix3::identity());
    let out = [f64::INFINITY, 0.0, f64::INFINITY, f64::INFINITY];
    let healthy = [f64::INFINITY; 4];
    let weak = [f64::INFINITY, f64::INFINITY, f64::INFINITY, 12.0];
    let thrusts = [
        ([20.0, 0.0, 20.0, 20.0], out),      // rotor 2 out: not saturated
        ([20.0, 0.0, 36.0, 20.0], out),      // a rotor at its maximum
        ([2.0, 0.0, 20.0, 20.0], out),       // a rotor at its minimum
        ([20.0, 20.0, 20.0, 12.0], weak),    // a weak rotor at its cap
        ([20.0, 20.0, 20.0, 11.0], weak),    // below its cap
        ([20.0, 20.0, 20.0, 20.0], healthy), // all within
    ];
    for (k, (thrust, cap)) in thrusts.iter().enumerate() {
        metrics.sample(&MetricsSample {
            time: 0.005 * (k + 1) as f64,
            steps: 5 * (k as u64 + 1),
            physics_dt: 0.001,
            cog: Vector3::zeros(),
            root_attitude: Matrix3::identity(),
            root_angular_velocity: Vector3::zeros(),
            phi_rate: &phi_rate,
            thrust,
            thrust_limits: &limits,
            thrust_cap: cap,
        });
    }
    assert_eq!(metrics.samples(), 6);
    assert!(
        (metrics.saturation_time - 0.015).abs() < 1e-12,
        "{}",
        metrics.saturation_time
    );
}

#[test]
fn the_form_search_takes_narrow_joint_ranges_and_a_negative_reach() {
    // `three_rotor_form` keeps its targets `FORM_JOINT_MARGIN` inside the joint limits; a
    // joint whose range is narrower than twice that (here 5 mrad) keeps its own limits and
    // must not stop the search (`f64::clamp` panics on an empty interval), and a negative
    // reach means no change.
    use aerolink_core::multilink::quad::NORMAL_FORM;
    use aerolink_core::multilink::JointAngles;
    use aerolink_scenarios::flight::fault_tolerance::{three_rotor_form, FORM_JOINT_MARGIN};
    let mut params = DRAGON_QUAD;
    params.links[0].joint.pitch_limits = [0.0, 0.005];
    let model = RobotModel::new(params).expect("quad with a narrow joint");
    let start = JointAngles::<4>::from_slice(&NORMAL_FORM).expect("normal form");
    let level = nalgebra::Matrix3::identity();
    let (q, _) = three_rotor_form(&model, &start, &level, 1, 1.0);
    assert!((0.0..=0.005).contains(&q.pitch[0]), "{q:?}");
    for k in 0..3 {
        let j = &model.params().links[k].joint;
        if k > 0 {
            let inside = j.pitch_limits[0] + FORM_JOINT_MARGIN - 1e-12
                ..=j.pitch_limits[1] - FORM_JOINT_MARGIN + 1e-12;
            assert!(
                inside.contains(&q.pitch[k]) || q.pitch[k] == start.pitch[k],
                "{q:?}"
            );
        }
        assert!(
            q.yaw[k] <= j.yaw_limits[1] - FORM_JOINT_MARGIN + 1e-12 || q.yaw[k] == start.yaw[k]
        );
    }
    let (unchanged, _) = three_rotor_form(&model, &start, &level, 1, -1.0);
    assert_eq!(unchanged, start);
}
