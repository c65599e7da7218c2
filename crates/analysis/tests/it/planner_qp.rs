//! The differential-kinematics planner QP (eq. 173–176): its end-effector Jacobian equals
//! central differences of the forward kinematics over the configuration step; with no
//! constraint active its step equals the weighted least-squares step
//! `(W1 + W2 JᵀJ)⁻¹ W2 Jᵀ Δr` solved here with J from finite differences; with a tight
//! joint-torque bound or a joint limit in the way, the step respects them (the linearised loads
//! exactly, the loads recomputed at the new configuration to the linearisation error) while the
//! unconstrained step would not; iterating it reaches a reachable end-effector target.

use aerolink_analysis::planner::{
    apply_step, end_effector_jacobian, plan_step, static_loads, EndEffector, PlannerConfig,
    RobotConfiguration,
};
use aerolink_core::math::rpy_rotation;
use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::common::quad_model as model;

fn hover_state(q: &[f64; 6]) -> RobotConfiguration<4> {
    RobotConfiguration {
        root_rotation: Matrix3::identity(),
        root_position: Vector3::new(0.0, 0.0, 1.0),
        q: JointAngles::<4>::from_slice(q).unwrap(),
    }
}

fn fd_jacobian(m: &RobotModel<4>, s: &RobotConfiguration<4>, ee: &EndEffector) -> DMatrix<f64> {
    let h = 1e-6;
    let mut j = DMatrix::zeros(3, 12);
    for k in 0..12 {
        let mut d = vec![0.0; 12];
        d[k] = h;
        let a = end_effector_jacobian(m, &apply_step(s, &d).unwrap(), ee)
            .unwrap()
            .0;
        d[k] = -h;
        let b = end_effector_jacobian(m, &apply_step(s, &d).unwrap(), ee)
            .unwrap()
            .0;
        j.set_column(k, &((a - b) / (2.0 * h)));
    }
    j
}

#[test]
fn end_effector_jacobian_equals_finite_differences() {
    let m = model();
    let ee = EndEffector::last_link_tip(&m, 0.03);
    let s = RobotConfiguration {
        root_rotation: rpy_rotation(0.3, -0.2, 1.1),
        root_position: Vector3::new(0.5, -0.2, 1.3),
        q: JointAngles::<4>::from_slice(&[0.2, 1.2, -0.3, 0.8, 0.4, 1.4]).unwrap(),
    };
    let (_, j) = end_effector_jacobian(&m, &s, &ee).unwrap();
    let fd = fd_jacobian(&m, &s, &ee);
    println!("max |J − J_fd| {:.2e}", (&j - &fd).amax());
    assert!((&j - &fd).amax() < 1e-8);
}

fn least_squares_step(j: &DMatrix<f64>, c: &PlannerConfig, dr: &Vector3<f64>) -> DVector<f64> {
    let h = DMatrix::<f64>::identity(12, 12) * c.step_weight + j.transpose() * j * c.task_weight;
    h.lu().solve(&(j.transpose() * dr * c.task_weight)).unwrap()
}

#[test]
fn with_no_active_constraint_the_step_is_the_least_squares_step() {
    let m = model();
    let ee = EndEffector::last_link_tip(&m, 0.03);
    let s = hover_state(&NORMAL_FORM);
    let c = PlannerConfig::default();
    let dr = Vector3::new(0.01, -0.005, 0.004);
    let step = plan_step(&m, &c, &s, &ee, &dr, &Vector3::zeros()).unwrap();
    let expected = least_squares_step(&fd_jacobian(&m, &s, &ee), &c, &dr);
    let dev = (&step.delta - &expected).amax();
    println!(
        "status {}, |δξ − δξ_LS| {dev:.2e}, |δξ| {:.3e}, loads τ {:?} λ {:?}",
        step.report.status,
        step.delta.amax(),
        step.loads_predicted.joint_torque.as_slice(),
        step.loads_predicted.thrust.as_slice()
    );
    // No constraint close to active (otherwise the comparison would not be the claim).
    assert!(step.delta.amax() < 0.5 * c.joint_step_max);
    assert!(step.loads_predicted.joint_torque.amax() < 6.0);
    assert!(step
        .loads_predicted
        .thrust
        .iter()
        .all(|l| *l > 3.0 && *l < 29.0));
    assert!(dev < 1e-5 * expected.amax(), "{dev}");
    // The predicted end-effector motion is close to Δr (W1 is small).
    assert!((step.end_effector_predicted - step.end_effector_before - dr).norm() < 1e-4);
    assert!((step.end_effector_after - step.end_effector_predicted).norm() < 1e-4);
}

#[test]
fn a_tight_torque_bound_and_a_joint_limit_are_respected() {
    let m = model();
    let ee = EndEffector::last_link_tip(&m, 0.03);
    let s = hover_state(&NORMAL_FORM);
    let free = PlannerConfig::default();
    // A push on the end-effector (f_n = 8 N from above) and the step, among the six axis
    // directions, that raises the largest joint torque most without a tight bound.
    let f_ee = Vector3::new(0.0, 0.0, -8.0);
    let (dr, before, after) = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ]
    .into_iter()
    .map(|d| {
        let dr = d * 0.05;
        let loose = plan_step(&m, &free, &s, &ee, &dr, &f_ee).unwrap();
        (
            dr,
            loose.loads_before.joint_torque.amax(),
            loose.loads_predicted.joint_torque.amax(),
        )
    })
    .max_by(|a, b| (a.2 - a.1).total_cmp(&(b.2 - b.1)))
    .unwrap();
    println!("unconstrained: max |τ| {before:.4} → {after:.4} N m");
    assert!(
        after > before + 0.01,
        "the test needs a step that raises the torque"
    );
    let bound = before + 0.5 * (after - before);
    let tight = PlannerConfig {
        torque_max: Some(bound),
        ..PlannerConfig::default()
    };
    let step = plan_step(&m, &tight, &s, &ee, &dr, &f_ee).unwrap();
    let predicted = step.loads_predicted.joint_torque.amax();
    let actual = static_loads(&m, &step.next, &ee, &f_ee, 1e-6)
        .unwrap()
        .joint_torque
        .amax();
    println!(
        "bound {bound:.4}: predicted max |τ| {predicted:.6}, recomputed {actual:.6}, ee moved {:.4} of {:.4} m",
        (step.end_effector_after - step.end_effector_before).norm(),
        dr.norm()
    );
    assert!(predicted <= bound + 1e-6);
    assert!(actual <= bound + 0.05 * (after - before));
    // A joint at its upper limit cannot go further, whatever the task asks.
    let upper = DRAGON_QUAD.links[0].joint.yaw_limits[1];
    let mut q = NORMAL_FORM;
    q[5] = upper - 0.01;
    let s = hover_state(&q);
    for dr in [
        Vector3::new(0.05, 0.0, 0.0),
        Vector3::new(-0.05, 0.0, 0.0),
        Vector3::new(0.0, 0.05, 0.0),
        Vector3::new(0.0, -0.05, 0.0),
    ] {
        let step = plan_step(&m, &free, &s, &ee, &dr, &Vector3::zeros()).unwrap();
        assert!(step.next.q.yaw[2] <= upper + 1e-7, "{}", step.next.q.yaw[2]);
        assert!(step.delta.amax() <= free.joint_step_max + 1e-7);
    }
}

#[test]
fn iterating_reaches_a_reachable_target() {
    let m = model();
    let ee = EndEffector::last_link_tip(&m, 0.03);
    let c = PlannerConfig::default();
    let mut s = hover_state(&NORMAL_FORM);
    let start = end_effector_jacobian(&m, &s, &ee).unwrap().0;
    let target = start + Vector3::new(0.15, -0.1, 0.08);
    let mut error = f64::INFINITY;
    for _ in 0..80 {
        let r = end_effector_jacobian(&m, &s, &ee).unwrap().0;
        let e = target - r;
        error = e.norm();
        if error < 1e-5 {
            break;
        }
        let dr = if error > 0.03 { e * (0.03 / error) } else { e };
        let step = plan_step(&m, &c, &s, &ee, &dr, &Vector3::zeros()).unwrap();
        let l = &step.loads_predicted;
        assert!(l.joint_torque.amax() <= 7.0 + 1e-6);
        assert!(l
            .thrust
            .iter()
            .all(|t| *t >= 2.0 - 1e-6 && *t <= 30.0 + 1e-6));
        s = step.next;
    }
    println!("final end-effector error {error:.2e} m");
    assert!(error < 1e-4);
    s.q.check_limits(&DRAGON_QUAD).unwrap();
}

#[test]
fn bad_input_is_refused() {
    let m = model();
    let ee = EndEffector::last_link_tip(&m, 0.03);
    let s = hover_state(&NORMAL_FORM);
    let c = PlannerConfig::default();
    let z = Vector3::zeros();
    assert!(plan_step(&m, &c, &s, &ee, &Vector3::new(f64::NAN, 0.0, 0.0), &z).is_err());
    let bad_ee = EndEffector {
        link: 4,
        point: Vector3::zeros(),
    };
    assert!(plan_step(&m, &c, &s, &bad_ee, &Vector3::x(), &z)
        .unwrap_err()
        .bad_input());
    let mut far = s;
    far.q.yaw[0] = 3.0;
    assert!(plan_step(&m, &c, &far, &ee, &Vector3::x(), &z)
        .unwrap_err()
        .bad_input());
    let bad = PlannerConfig {
        step_weight: -1.0,
        ..PlannerConfig::default()
    };
    assert!(plan_step(&m, &bad, &s, &ee, &Vector3::x(), &z).is_err());
}
