//! The rapier world is the robot of the core's model: total mass, CoG, composite inertia I_Σ,
//! rotor positions p_Fi and thrust directions u_i of the rapier bodies match the core's
//! forward kinematics (`Kinematics::compute`, an independent implementation) at several poses,
//! with the root link at an arbitrary world pose.

use aerolink_core::multilink::{
    quad::NORMAL_FORM, JointAngles, Kinematics, RobotModel, DRAGON_QUAD,
};
use aerolink_sim::world::{RobotWorld, WorldSettings};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn check(q: [f64; 6], phi: [f64; 4], theta: [f64; 4]) {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::<4>::from_slice(&q).unwrap();
    let root = Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 1.5),
        UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7),
    );
    let world =
        RobotWorld::new(&model, &root, &q, &phi, &theta, &WorldSettings::default()).unwrap();
    let kin = Kinematics::compute(model.params(), &q, &phi, &theta).unwrap();
    // f32 physics: positions to ~1e-6 m, inertias to ~1e-6 relative.
    assert!(
        (world.total_mass() - kin.total_mass).abs() < 1e-5,
        "mass {} vs {}",
        world.total_mass(),
        kin.total_mass
    );
    let r = *world.root_pose().rotation.to_rotation_matrix().matrix();
    let cog_expected = root * nalgebra::Point3::from(kin.cog_in_root);
    let (cog, _) = world.cog();
    assert!(
        (cog - cog_expected.coords).norm() < 2e-6,
        "CoG {cog} vs {}",
        cog_expected.coords
    );
    let inertia_cog_axes = r.transpose() * world.composite_inertia() * r;
    let err = (inertia_cog_axes - kin.inertia).norm() / kin.inertia.norm();
    assert!(
        err < 2e-5,
        "I_Σ relative error {err}\n{inertia_cog_axes}\n{}",
        kin.inertia
    );
    let state = world.joint_state();
    for i in 0..4 {
        let rotor = world.rotor_pose(i);
        let p = r.transpose() * (rotor.translation.vector - cog);
        assert!((p - kin.rotor_positions[i]).norm() < 2e-6, "p_F{i}");
        let u = r.transpose() * (rotor.rotation * Vector3::z());
        assert!((u - kin.thrust_directions[i]).norm() < 2e-6, "u_{i}");
        assert!((state.phi[i] - phi[i]).abs() < 1e-5 && (state.theta[i] - theta[i]).abs() < 1e-5);
    }
    for k in 0..3 {
        assert!((state.q.pitch[k] - q.pitch[k]).abs() < 1e-5);
        assert!((state.q.yaw[k] - q.yaw[k]).abs() < 1e-5);
    }
}

#[test]
fn normal_form_at_zero_gimbal_angles() {
    check(NORMAL_FORM, [0.0; 4], [0.0; 4]);
}

#[test]
fn transformed_pose_with_tilted_gimbals() {
    // The transformation target of Sec. 5.2.1 and arbitrary gimbal angles.
    check(
        [
            -0.6,
            -std::f64::consts::FRAC_PI_2,
            -0.6,
            0.0,
            0.0,
            std::f64::consts::FRAC_PI_2,
        ],
        [0.3, -0.5, 1.1, -0.2],
        [-0.4, 0.25, 0.6, -0.9],
    );
}

fn check_n<const N: usize>(q: &[f64]) {
    let model = RobotModel::new(aerolink_core::multilink::RobotParams::<N>::dragon_like()).unwrap();
    let q = JointAngles::<N>::from_slice(q).unwrap();
    let phi: [f64; N] = core::array::from_fn(|i| 0.3 * (i as f64 + 1.0).sin());
    let theta: [f64; N] = core::array::from_fn(|i| -0.2 * (i as f64 + 2.0).cos());
    let root = Isometry3::identity();
    let world =
        RobotWorld::new(&model, &root, &q, &phi, &theta, &WorldSettings::default()).unwrap();
    let kin = Kinematics::compute(model.params(), &q, &phi, &theta).unwrap();
    let (cog, _) = world.cog();
    assert!((world.total_mass() - kin.total_mass).abs() < 1e-5);
    assert!((cog - kin.cog_in_root).norm() < 2e-6);
    let err = (world.composite_inertia() - kin.inertia).norm() / kin.inertia.norm();
    assert!(err < 2e-5, "N = {N}: I_Σ relative error {err}");
}

#[test]
fn two_and_eight_links() {
    check_n::<2>(&[0.3, -0.7]);
    let q8: Vec<f64> = (0..14).map(|k| 0.5 * ((k as f64) * 1.3).sin()).collect();
    check_n::<8>(&q8);
}
