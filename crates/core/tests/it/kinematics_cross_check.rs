//! Forward kinematics against independent computations: a homogeneous-transform chain written
//! here from the robot description's frame definitions, and the figures of
//! `shared/data/dragon_quad.json` (`paper_era_2021.derived_by_us`, computed by an independent
//! script from the same description).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core,
    clippy::needless_range_loop,
    clippy::approx_constant
)]

use crate::common;

use aerolink_core::multilink::kinematics::Kinematics;
use aerolink_core::multilink::{JointAngles, RobotModel, RobotParams, DRAGON_QUAD};
use common::{random_angles, random_joints, Rng};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

fn hom(r: Matrix3<f64>, p: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
    m
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    hom(Matrix3::identity(), Vector3::new(x, y, z))
}

fn rot(axis: [f64; 3], angle: f64) -> Matrix4<f64> {
    let a = nalgebra::Unit::new_normalize(Vector3::new(axis[0], axis[1], axis[2]));
    hom(
        *nalgebra::Rotation3::from_axis_angle(&a, angle).matrix(),
        Vector3::zeros(),
    )
}

/// (mass, CoG, inertia about CoG) of every segment, in the root frame, by 4×4 transforms.
fn segments<const N: usize>(
    p: &RobotParams<N>,
    q: &JointAngles<N>,
    phi: &[f64; N],
    theta: &[f64; N],
) -> Vec<(f64, Vector3<f64>, Matrix3<f64>)> {
    let mut out = Vec::new();
    let mut t = Matrix4::identity();
    let push =
        |out: &mut Vec<_>, t: &Matrix4<f64>, b: &aerolink_core::multilink::RigidBodyParams| {
            let c = t * Vector4::new(b.cog[0], b.cog[1], b.cog[2], 1.0);
            let r = t.fixed_view::<3, 3>(0, 0).into_owned();
            out.push((b.mass, c.xyz(), r * b.inertia_matrix() * r.transpose()));
        };
    for i in 0..N {
        let l = &p.links[i];
        push(&mut out, &t, &l.body);
        let g = &l.gimbal;
        let tg = t
            * trans(g.roll_origin[0], g.roll_origin[1], g.roll_origin[2])
            * rot([1.0, 0.0, 0.0], phi[i]);
        push(&mut out, &tg, &g.roll_module);
        let tf = tg * trans(0.0, 0.0, g.pitch_offset) * rot([0.0, 1.0, 0.0], theta[i]);
        push(&mut out, &tf, &g.pitch_module);
        if i + 1 < N {
            let j = &l.joint;
            let ti = t
                * trans(j.pitch_origin[0], j.pitch_origin[1], j.pitch_origin[2])
                * rot(j.pitch_axis, q.pitch[i]);
            push(&mut out, &ti, &j.inter_joint);
            t = ti
                * trans(j.yaw_origin[0], j.yaw_origin[1], j.yaw_origin[2])
                * rot(j.yaw_axis, q.yaw[i]);
        }
    }
    out
}

#[test]
fn cog_and_inertia_match_a_homogeneous_transform_chain() {
    let params = RobotParams::<6>::dragon_like();
    let mut rng = Rng(11);
    for _ in 0..50 {
        let q = random_joints(&mut rng, &params, 0.0);
        let phi: [f64; 6] = random_angles(&mut rng, 3.0);
        let theta: [f64; 6] = random_angles(&mut rng, 3.0);
        let kin = Kinematics::compute(&params, &q, &phi, &theta).unwrap();
        let segs = segments(&params, &q, &phi, &theta);
        let m: f64 = segs.iter().map(|s| s.0).sum();
        let c = segs.iter().map(|s| s.1 * s.0).sum::<Vector3<f64>>() / m;
        let mut inertia = Matrix3::zeros();
        for (mi, ci, ii) in &segs {
            let d = ci - c;
            inertia += ii + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *mi;
        }
        assert!((kin.total_mass - m).abs() < 1e-12);
        assert!((kin.cog_in_root - c).norm() < 1e-12);
        assert!((kin.inertia - inertia).norm() < 1e-12 * inertia.norm());
    }
}

#[test]
fn quad_normal_form_matches_the_data_files_independent_figures() {
    // derived_by_us."square_yaw1.57" of paper_era_2021: mass 7.3547 kg, CoG in link 1
    // [0.2577, 0.2513, 0.0022] m, I_Σ in link-2 axes.
    let mut params = DRAGON_QUAD;
    params.base_link = 1;
    let model = RobotModel::new(params).unwrap();
    let q = JointAngles::from_slice(&[0.0, 1.57, 0.0, 1.57, 0.0, 1.57]).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    assert!((kin.total_mass - 7.3547).abs() < 1e-4);
    let expected_cog = Vector3::new(0.2577, 0.2513, 0.0022);
    assert!(
        (kin.cog_in_root - expected_cog).norm() < 1e-4,
        "{:?}",
        kin.cog_in_root
    );
    let expected = Matrix3::new(
        0.27787, -0.01501, -0.00133, -0.01501, 0.27676, -0.00152, -0.00133, -0.00152, 0.53649,
    );
    let err = (kin.inertia - expected).abs().max();
    assert!(err < 2e-5, "I_Σ differs by {err:e}:\n{}", kin.inertia);
}

#[test]
fn rotor_geometry_is_consistent() {
    // u_i is the thrust frame's z, v_i = p_Fi × u_i; the roll axis is the link's x axis, the
    // pitch axis is normal to it and to u_i. For both CoG axes (root link and link 2) and after
    // a gimbal-only update (which keeps the q-only roll axes of `compute`).
    for base_link in [0, 1] {
        let mut params = DRAGON_QUAD;
        params.base_link = base_link;
        let model = RobotModel::new(params).unwrap();
        let mut rng = Rng(5);
        for _ in 0..20 {
            let q = random_joints(&mut rng, model.params(), 0.0);
            let phi: [f64; 4] = random_angles(&mut rng, 3.0);
            let theta: [f64; 4] = random_angles(&mut rng, 3.0);
            let fresh = model.kinematics(&q, &phi, &theta).unwrap();
            let mut updated = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
            updated
                .update_gimbal_geometry(model.params(), &phi, &theta)
                .unwrap();
            // The gimbal-only update (which keeps I_Σ) must give the fresh pose, bit for bit.
            let mut same_inertia = updated;
            same_inertia.inertia = fresh.inertia;
            assert_eq!(same_inertia, fresh, "base {base_link}");
            for kin in [fresh, updated] {
                for i in 0..4 {
                    assert!((kin.thrust_directions[i].norm() - 1.0).abs() < 1e-12);
                    let v = kin.rotor_positions[i].cross(&kin.thrust_directions[i]);
                    assert!((v - kin.thrust_torques[i]).norm() < 1e-12);
                    let link_x = kin.link_rotations[i].column(0).into_owned();
                    assert!(
                        (kin.roll_axes[i] - link_x).norm() < 1e-12,
                        "base {base_link}"
                    );
                    assert!(kin.roll_axes[i].dot(&kin.pitch_axes[i]).abs() < 1e-12);
                    assert!(kin.pitch_axes[i].dot(&kin.thrust_directions[i]).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn bad_input_is_refused_with_a_named_error() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    assert!(JointAngles::<4>::from_slice(&[0.0; 5]).is_err());
    assert!(JointAngles::<4>::from_slice(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).is_err());
    let beyond = JointAngles::<4>::from_slice(&[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let err = model.kinematics(&beyond, &[0.0; 4], &[0.0; 4]).unwrap_err();
    assert!(format!("{err}").contains("joint yaw angle"), "{err}");
    let q = JointAngles::<4>::default();
    assert!(model
        .kinematics(&q, &[f64::NAN, 0.0, 0.0, 0.0], &[0.0; 4])
        .is_err());
    let mut zero_mass = DRAGON_QUAD;
    zero_mass.links[2].body.mass = 0.0;
    let err = RobotModel::new(zero_mass).unwrap_err();
    assert!(format!("{err}").contains("mass"), "{err}");
    let mut negative = DRAGON_QUAD;
    negative.links[1].gimbal.pitch_module.mass = -1.0;
    assert!(RobotModel::new(negative).is_err());
}

/// `RobotModel::update_kinematics` (the per-step kinematics of `FlightController`, which keeps
/// the q-dependent part while the encoders read the same q) gives exactly what a fresh
/// `RobotModel::kinematics` gives, after a gimbal-only change, after a q change, and from a
/// pose whose geometry the allocation moved (`update_gimbal_geometry`, I_Σ stale). The
/// comparison is with the fresh computation, bit for bit, and with the transform chain.
#[test]
fn reused_joint_part_gives_the_fresh_kinematics_exactly() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let params = *model.params();
    let mut rng = Rng(29);
    let q0 = random_joints(&mut rng, &params, 0.1);
    let mut kin = model.kinematics(&q0, &[0.0; 4], &[0.0; 4]).unwrap();
    for k in 0..40 {
        let q = if k % 3 == 2 {
            random_joints(&mut rng, &params, 0.1)
        } else {
            kin.q
        };
        let phi: [f64; 4] = random_angles(&mut rng, 1.0);
        let theta: [f64; 4] = random_angles(&mut rng, 1.0);
        if k % 2 == 1 {
            // As after an allocation: the geometry moved, I_Σ not.
            let p2: [f64; 4] = random_angles(&mut rng, 1.0);
            kin.update_gimbal_geometry(&params, &p2, &theta).unwrap();
        }
        model.update_kinematics(&mut kin, &q, &phi, &theta).unwrap();
        let fresh = model.kinematics(&q, &phi, &theta).unwrap();
        assert_eq!(kin, fresh, "step {k}");
        let segs = segments(&params, &q, &phi, &theta);
        let m: f64 = segs.iter().map(|s| s.0).sum();
        let c = segs.iter().map(|s| s.1 * s.0).sum::<Vector3<f64>>() / m;
        assert!((kin.cog_in_root - c).norm() < 1e-12);
    }
}
