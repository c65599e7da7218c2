//! The grasping scenarios of the DRAGON paper (Sec. 5.4.2, Fig. 21–24) in the rapier simulator:
//! `grasp-box` (0.32 kg, 0.2 m) and `grasp-cylinder` (1.0 kg, Ø 0.125 m). Each object, handed
//! over between the two sponge balls (the hand's support falls to zero over 0.5 s), is held
//! through the hand-over and the transport (up/down, along x; the cylinder also turns 0.5 rad in
//! yaw), Alg. 2 estimates its mass within 10 % of the truth (known only to the world), the
//! attitude is back within 0.05 rad less than 1.5 s after the start of the hand-over, the contact
//! forces rapier reports are near ‖f_c^ref‖ = 10 N, and the vectored thrust lowers the yaw joint
//! torques against a joint-torque-only grasp of the same object.
//!
//! Measured 2026-12-13 (default sensors, seed 0): box 0.322 kg, recovery 1.20 s (peak ‖e_R‖
//! 0.099 rad), contact forces 9.5/9.4 N, yaw torques [4.69, 6.31, 2.38] N m with the thrust grasp
//! vs [4.63, 7.00 (at τ_max), 3.48] N m joint-only; cylinder 0.975 kg, recovery 1.375 s (peak
//! 0.249 rad), contact forces 9.1/9.4 N, 1.7 cm relative motion, yaw torques [4.66, 5.14, 0.90]
//! vs [4.83, 5.84, 1.44] N m. The cylinder is marginal in the yaw turn for other seeds (README,
//! "Grasping in the simulator", Limits).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_sim::core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_sim::grasp_scenarios::{
    run_grasp_scenario, GraspOptions, GraspScenario, GraspSummary,
};

fn run(scenario: GraspScenario, thrust_grasping: bool, duration: f64) -> GraspSummary {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let options = GraspOptions {
        duration: Some(duration),
        thrust_grasping,
        ..GraspOptions::default()
    };
    let summary = run_grasp_scenario(model, scenario, &options, None).unwrap();
    println!("{}", serde_json::to_string(&summary.to_json()).unwrap());
    summary
}

fn check_acceptance(s: &GraspSummary) {
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    let t_c = s.contact_time.expect("no contact detected");
    let t_r = s.release_time.expect("the hand never let go");
    assert!(t_r > t_c, "released {t_r} before the contact {t_c}");
    assert!(!s.object_slipped, "object slipped ({} m)", s.object_drift);
    let rel = (s.mass_estimate - s.object_mass).abs() / s.object_mass;
    assert!(
        rel < 0.1,
        "mass estimate {} kg vs {} kg",
        s.mass_estimate,
        s.object_mass
    );
    assert!(
        s.recovery_time < 1.5,
        "attitude recovered after {} s",
        s.recovery_time
    );
}

#[test]
fn box_is_held_weighed_within_ten_percent_and_attitude_recovers_within_1_5_s() {
    // 22 s: hand-over, hold, up 0.3 m and down, 0.4 m along x.
    let s = run(GraspScenario::Box, true, 22.0);
    check_acceptance(&s);
    // rapier's contact forces: the squeeze the planner asked for, within the sponge's give.
    for f in s.contact_force_mean {
        assert!((7.0..13.0).contains(&f), "contact force {f} N");
    }
    // The transport ended where it was sent, level.
    assert!(s.final_position_error < 0.05, "{}", s.final_position_error);
    assert!(
        s.final_orientation_error < 0.05,
        "{}",
        s.final_orientation_error
    );
}

#[test]
fn thrust_grasp_needs_less_yaw_joint_torque_than_joint_torque_alone() {
    // Up to 3.5 s after the release (no manoeuvres needed for the comparison).
    let thrust = run(GraspScenario::Box, true, 11.0);
    let joints = run(GraspScenario::Box, false, 11.0);
    for s in [&thrust, &joints] {
        assert_eq!(s.outcome, "completed");
        assert!(s.contact_time.is_some() && s.release_time.is_some());
    }
    // The plans of eq. 93 (thrust) and eq. 95 (τ_q = −b): thrust helps on every yaw joint.
    let (with, without) = thrust.planned_joint_torque;
    for k in 0..3 {
        assert!(
            with[k].abs() < without[k].abs(),
            "planned joint {k}: {} vs {}",
            with[k],
            without[k]
        );
    }
    // What the servos delivered while holding the box.
    let sum = |t: [f64; 3]| t.iter().sum::<f64>();
    assert!(
        sum(thrust.joint_torque_mean) < sum(joints.joint_torque_mean) - 0.5,
        "{:?} vs {:?}",
        thrust.joint_torque_mean,
        joints.joint_torque_mean
    );
    // q2 yaw and q3 yaw: the joints the lateral thrust relieves most.
    for k in [1, 2] {
        assert!(
            thrust.joint_torque_mean[k] < joints.joint_torque_mean[k],
            "joint {k}: {:?} vs {:?}",
            thrust.joint_torque_mean,
            joints.joint_torque_mean
        );
    }
}

#[test]
fn cylinder_is_held_weighed_within_ten_percent_and_attitude_recovers_within_1_5_s() {
    // 28 s: hand-over, hold, up 0.3 m and down, 0.4 m along x, 0.5 rad yaw turn.
    let s = run(GraspScenario::Cylinder, true, 28.0);
    check_acceptance(&s);
    for f in s.contact_force_mean {
        assert!((7.0..13.0).contains(&f), "contact force {f} N");
    }
    assert!(s.final_position_error < 0.05, "{}", s.final_position_error);
    assert!(
        s.final_orientation_error < 0.05,
        "{}",
        s.final_orientation_error
    );
}

#[test]
fn cylinder_thrust_grasp_needs_less_yaw_joint_torque_than_joint_torque_alone() {
    // Up to 3.5 s after the hand-over (no manoeuvres needed for the comparison).
    let thrust = run(GraspScenario::Cylinder, true, 12.0);
    let joints = run(GraspScenario::Cylinder, false, 12.0);
    for s in [&thrust, &joints] {
        assert_eq!(s.outcome, "completed");
        assert!(s.contact_time.is_some() && s.release_time.is_some());
    }
    let (with, without) = thrust.planned_joint_torque;
    for k in 0..3 {
        assert!(
            with[k].abs() < without[k].abs(),
            "planned joint {k}: {} vs {}",
            with[k],
            without[k]
        );
    }
    let sum = |t: [f64; 3]| t.iter().sum::<f64>();
    assert!(
        sum(thrust.joint_torque_mean) < sum(joints.joint_torque_mean) - 0.5,
        "{:?} vs {:?}",
        thrust.joint_torque_mean,
        joints.joint_torque_mean
    );
}
