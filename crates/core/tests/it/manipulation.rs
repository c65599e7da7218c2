//! Graspless manipulation (App. E): the end-effector step of eq. 169–172 equals a separate
//! component-wise computation on random inputs (the n_1 part is the goal error along n_1 up to
//! ē_r, the n_2 part k_ψ times the wrapped yaw error up to ē_ψ); in a closed loop with a simple
//! pushed-object model the object reaches its goal along n_1 and its desired yaw while every
//! step respects the saturations; the reaction force of eq. 177 opposes the motion with exactly
//! f_fric; the feed-forward torque about the CoG equals the virtual work of the force under a
//! small rotation taken by finite differences.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core
)]

use crate::common;

use aerolink_core::control::manipulation::{
    end_effector_step, external_wrench_feedforward, reaction_force, EndEffectorFeedbackConfig,
    ManipulationDirections, ObjectPose,
};
use aerolink_core::math::{axis_rotation, rpy_rotation};
use common::Rng;
use nalgebra::Vector3;
use std::f64::consts::PI;

fn random_vector(rng: &mut Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(
        rng.uniform(-scale, scale),
        rng.uniform(-scale, scale),
        rng.uniform(-scale, scale),
    )
}

#[test]
fn step_equals_a_component_wise_computation() {
    let mut rng = Rng(7);
    let config = EndEffectorFeedbackConfig::default();
    for _ in 0..500 {
        let a = rng.uniform(-PI, PI);
        let n1 = Vector3::new(a.cos(), a.sin(), 0.0);
        let n2 = Vector3::new(-a.sin(), a.cos(), 0.0) * 2.0; // not unit: normalised inside
        let dirs = ManipulationDirections::new(&n1, &n2).unwrap();
        let r_ee = random_vector(&mut rng, 1.0);
        let object = ObjectPose {
            position: random_vector(&mut rng, 1.0),
            yaw: rng.uniform(-4.0, 4.0),
        };
        let goal = ObjectPose {
            position: random_vector(&mut rng, 1.0),
            yaw: rng.uniform(-4.0, 4.0),
        };
        let s = end_effector_step(&config, &dirs, &r_ee, &object, &goal).unwrap();
        // Independent: error along n1 (projected by hand), yaw error reduced modulo 2π by
        // repeated shifts.
        let d = goal.position - object.position;
        let e_r = d.x * a.cos() + d.y * a.sin();
        let mut e_psi = goal.yaw - object.yaw;
        while e_psi > PI {
            e_psi -= 2.0 * PI;
        }
        while e_psi <= -PI {
            e_psi += 2.0 * PI;
        }
        let along = e_r.clamp(-0.32, 0.32);
        let across = e_psi.clamp(-0.5, 0.5);
        let expected_delta = Vector3::new(
            along * a.cos() - across * a.sin(),
            along * a.sin() + across * a.cos(),
            0.0,
        );
        assert!((s.position_error - e_r).abs() < 1e-12);
        assert!((s.angle_error - e_psi).abs() < 1e-12);
        assert!((s.delta - expected_delta).norm() < 1e-12);
        assert!((s.next_position - (r_ee + expected_delta)).norm() < 1e-12);
    }
}

/// A pushed object: it advances with the end-effector's motion along n_1 and turns by κ per
/// metre of the end-effector's shift along n_2 (the lever of the push about its centre).
#[test]
fn closed_loop_reaches_the_goal_along_n1_and_the_desired_yaw_within_saturation() {
    let config = EndEffectorFeedbackConfig {
        max_position_error: 0.02,
        max_angle_error: 0.05,
        angle_gain: 0.1,
    };
    let dirs = ManipulationDirections::new(&Vector3::y(), &-Vector3::x()).unwrap();
    let kappa = 3.0; // rad per m of lateral shift
    let mut object = ObjectPose {
        position: Vector3::new(0.0, 0.0, 0.0),
        yaw: 0.15,
    };
    let goal = ObjectPose {
        position: Vector3::new(-0.04, 0.6, 0.0),
        yaw: 0.0,
    };
    let mut r_ee = Vector3::new(0.0, -0.05, 0.0);
    for _ in 0..200 {
        let s = end_effector_step(&config, &dirs, &r_ee, &object, &goal).unwrap();
        assert!(s.delta.dot(dirs.n1()).abs() <= config.max_position_error + 1e-15);
        assert!(s.delta.dot(dirs.n2()).abs() <= config.angle_gain * config.max_angle_error + 1e-15);
        object.position += dirs.n1() * s.delta.dot(dirs.n1());
        object.yaw += kappa * s.delta.dot(dirs.n2());
        r_ee = s.next_position;
    }
    let e_r = (goal.position - object.position).dot(dirs.n1());
    println!(
        "final e_r {e_r:.2e} m, e_ψ {:.2e} rad",
        goal.yaw - object.yaw
    );
    assert!(e_r.abs() < 1e-9);
    assert!((goal.yaw - object.yaw).abs() < 1e-9);
}

#[test]
fn reaction_force_opposes_the_motion_with_the_friction_magnitude() {
    let mut rng = Rng(11);
    for _ in 0..200 {
        let delta = random_vector(&mut rng, 0.3);
        let f_fric = rng.uniform(0.0, 5.0);
        // f_n orthogonal to the motion.
        let f_n = delta.cross(&random_vector(&mut rng, 1.0)) * 3.0;
        let f = reaction_force(&delta, f_fric, &f_n).unwrap();
        let unit = delta / delta.norm();
        assert!((f.dot(&unit) + f_fric).abs() < 1e-9);
        assert!(((f - f_n).norm() - f_fric).abs() < 1e-9);
    }
    let f_n = Vector3::new(0.0, 0.0, 5.0);
    assert_eq!(reaction_force(&Vector3::zeros(), 3.5, &f_n).unwrap(), f_n);
    assert!(reaction_force(&Vector3::x(), -1.0, &f_n).is_err());
    assert!(reaction_force(&Vector3::new(f64::NAN, 0.0, 0.0), 1.0, &f_n).is_err());
}

#[test]
fn feed_forward_torque_is_the_virtual_work_of_the_force() {
    let mut rng = Rng(3);
    for _ in 0..100 {
        let f = random_vector(&mut rng, 5.0);
        let p = random_vector(&mut rng, 0.6);
        let r = rpy_rotation(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.0, 3.0),
        );
        let (fw, tau) = external_wrench_feedforward(&f, &p, &r).unwrap();
        assert_eq!(fw, f);
        // Turning the body by ε about CoG axis k moves the point by R(ε e_k) p − p; the work
        // of the force (in CoG axes) per ε is the torque component.
        let f_cog = r.transpose() * f;
        let h = 1e-6;
        for k in 0..3 {
            let axis = Vector3::ith(k, 1.0);
            let moved = |e: f64| axis_rotation(&axis, e) * p;
            let work = f_cog.dot(&(moved(h) - moved(-h))) / (2.0 * h);
            assert!((work - tau[k]).abs() < 1e-7, "{work} vs {}", tau[k]);
        }
    }
}

#[test]
fn bad_input_is_refused() {
    let config = EndEffectorFeedbackConfig::default();
    assert!(ManipulationDirections::new(&Vector3::x(), &Vector3::new(1.0, 1.0, 0.0)).is_err());
    assert!(ManipulationDirections::new(&Vector3::zeros(), &Vector3::y()).is_err());
    assert!(ManipulationDirections::new(&Vector3::x(), &Vector3::new(0.0, f64::NAN, 0.0)).is_err());
    let dirs = ManipulationDirections::new(&Vector3::x(), &Vector3::y()).unwrap();
    let pose = ObjectPose::default();
    let nan = ObjectPose {
        yaw: f64::NAN,
        ..pose
    };
    assert!(end_effector_step(&config, &dirs, &Vector3::zeros(), &nan, &pose).is_err());
    let bad = EndEffectorFeedbackConfig {
        max_angle_error: 0.0,
        ..config
    };
    assert!(end_effector_step(&bad, &dirs, &Vector3::zeros(), &pose, &pose).is_err());
    assert!(external_wrench_feedforward(
        &Vector3::x(),
        &Vector3::new(f64::INFINITY, 0.0, 0.0),
        &nalgebra::Matrix3::identity()
    )
    .is_err());
}
