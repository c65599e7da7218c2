//! The world's reading of the state against rapier's own: the system CoG and its velocity
//! ([`RobotWorld::cog`], from the bodies' poses, the model's mass properties and the multibody
//! Jacobians) equal the mass-weighted `center_of_mass()` and `linvel()` rapier keeps for each
//! body.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use super::*;
use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::DRAGON_QUAD;

#[test]
fn the_cog_and_its_velocity_are_rapiers_own_while_the_robot_spins() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let mut world = RobotWorld::new(
        &model,
        &Isometry3::identity(),
        &q,
        &[0.0; 4],
        &[0.0; 4],
        &WorldSettings {
            gravity: 0.0,
            ..WorldSettings::default()
        },
    )
    .unwrap();
    world.set_root_velocity(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 1.0));
    let mut act = Actuation::<4>::default();
    let js = world.joint_state();
    for i in 0..4 {
        act.joint_reference[i][0].position = js.q.pitch[i];
        act.joint_reference[i][1].position = js.q.yaw[i];
    }
    let servo = crate::config::JointServoConfig::default();
    let sys = |w: &RobotWorld<4>| {
        let (mut m, mut c_r, mut v_r) = (0.0, Vector3::zeros(), Vector3::zeros());
        for (h, p) in w.bodies_with_params() {
            let b = w.physics.bodies.get(h).unwrap();
            let com = b.center_of_mass();
            let lv = b.linvel();
            c_r += Vector3::new(com.x as f64, com.y as f64, com.z as f64) * p.mass;
            v_r += Vector3::new(lv.x as f64, lv.y as f64, lv.z as f64) * p.mass;
            m += p.mass;
        }
        (c_r / m, v_r / m)
    };
    // rapier fills `linvel()` in its step; compare after each of 500 steps (0.5 rad of spin).
    for _ in 0..500 {
        world.step(&act, &servo);
        let (c_rapier, v_rapier) = sys(&world);
        let (c_ours, v_ours) = world.cog();
        assert!(
            (c_ours - c_rapier).norm() < 1e-6,
            "{c_ours:?} vs {c_rapier:?}"
        );
        assert!(
            (v_ours - v_rapier).norm() < 1e-5,
            "{v_ours:?} vs {v_rapier:?}"
        );
    }
}
