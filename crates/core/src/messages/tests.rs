//! Compiled only under #[cfg(test)] (declared `#[cfg(test)] mod tests;` in the parent module).
//! Each check of `validate()` is triggered by exactly the field it names, and the
//! conversions to and from the core's setpoint agree with an independent rotation.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use super::*;
use crate::multilink::quad::{DRAGON_QUAD, NORMAL_FORM};

fn valid() -> PoseSetpointMsg {
    PoseSetpointMsg {
        link_count: 4,
        position: [0.1, -0.2, 1.0],
        ..PoseSetpointMsg::default()
    }
}

#[test]
fn default_messages_are_valid() {
    assert_eq!(valid().validate(), Ok(()));
    assert_eq!(StateSample::default().validate(), Ok(()));
    assert_eq!(RvmSetpoint::default().validate(), Ok(()));
    assert_eq!(RvmState::default().validate(), Ok(()));
}

#[test]
fn non_finite_fields_are_named() {
    let mut m = valid();
    m.position[1] = f64::NAN;
    assert_eq!(
        m.validate(),
        Err(Error::NonFinite {
            what: "setpoint position",
            index: 1
        })
    );
    let mut m = valid();
    m.angular_velocity[2] = f64::INFINITY;
    assert!(matches!(
        m.validate(),
        Err(Error::NonFinite {
            what: "setpoint angular velocity",
            index: 2
        })
    ));
    let mut m = valid();
    m.flags = FLAG_JOINT_TARGETS;
    m.joint_yaw[1] = f64::NAN;
    assert!(matches!(
        m.validate(),
        Err(Error::NonFinite {
            what: "setpoint joint yaw target",
            index: 1
        })
    ));
    // Unused entries (beyond link_count − 1 joints) are not looked at.
    let mut m = valid();
    m.flags = FLAG_JOINT_TARGETS;
    m.joint_yaw[5] = f64::NAN;
    assert_eq!(m.validate(), Ok(()));
}

#[test]
fn ranges_and_limits_are_checked() {
    let mut m = valid();
    m.attitude = [1.1, 0.0, 0.0, 0.0];
    assert!(matches!(
        m.validate(),
        Err(Error::OutOfLimits {
            what: "setpoint attitude quaternion norm",
            ..
        })
    ));
    let mut m = valid();
    m.link_count = 9;
    assert!(matches!(
        m.validate(),
        Err(Error::OutOfLimits {
            what: "setpoint link_count",
            ..
        })
    ));
    let mut m = valid();
    m.velocity = [8.0, 8.0, 0.0]; // ‖v‖ = 11.3 > 10
    assert!(matches!(
        m.validate(),
        Err(Error::OutOfLimits {
            what: "setpoint velocity norm",
            ..
        })
    ));
    let mut m = valid();
    m.header.version = 7;
    assert!(matches!(m.validate(), Err(Error::InvalidParameter { .. })));
    let mut m = valid();
    m.header.kind = MessageKind::StateSample as u32;
    assert!(matches!(m.validate(), Err(Error::InvalidParameter { .. })));
    let mut m = valid();
    m.flags = 1 << 7;
    assert!(m.validate().is_err());
}

#[test]
fn joint_targets_are_checked_against_the_robot() {
    let params = DRAGON_QUAD;
    let mut m = valid();
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    m.set_joint_targets(&q).unwrap();
    assert_eq!(m.validate_for(&params, &SetpointLimits::default()), Ok(()));
    assert_eq!(m.joint_targets::<4>().unwrap(), Some(q));
    // Beyond the yaw limit of joint 2 (independent of the code: the model's own numbers).
    let limit = params.links[1].joint.yaw_limits[1];
    m.joint_yaw[1] = limit + 0.1;
    assert!(matches!(
        m.validate_for(&params, &SetpointLimits::default()),
        Err(Error::OutOfLimits {
            what: "joint yaw angle",
            index: 1,
            ..
        })
    ));
    let m3 = PoseSetpointMsg {
        link_count: 3,
        ..valid()
    };
    assert!(matches!(
        m3.validate_for(&params, &SetpointLimits::default()),
        Err(Error::WrongLength { .. })
    ));
}

#[test]
fn conversion_round_trip_matches_an_independent_rotation() {
    // Rotation of 0.7 rad about the unit axis (1, 2, 2)/3, written out with Rodrigues.
    let (a, k) = (0.7_f64, [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0]);
    let kx = Matrix3::new(0.0, -k[2], k[1], k[2], 0.0, -k[0], -k[1], k[0], 0.0);
    let r = Matrix3::identity() + kx * a.sin() + kx * kx * (1.0 - a.cos());
    let sp = PoseSetpoint {
        position: Vector3::new(1.0, 2.0, 3.0),
        velocity: Vector3::new(0.1, 0.0, -0.1),
        attitude: r,
        angular_velocity: Vector3::new(0.0, 0.2, 0.0),
        external_force_world: Vector3::new(0.0, 0.0, -5.0),
        external_torque_cog: Vector3::zeros(),
    };
    let m = PoseSetpointMsg::from_pose_setpoint::<4>(&sp, 3, 4);
    // Quaternion of the same rotation: [cos(a/2), sin(a/2) k].
    let expected = [
        (a / 2.0).cos(),
        (a / 2.0).sin() * k[0],
        (a / 2.0).sin() * k[1],
        (a / 2.0).sin() * k[2],
    ];
    for (q, e) in m.attitude.iter().zip(expected.iter()) {
        assert!((q - e).abs() < 1e-12, "{:?}", m.attitude);
    }
    assert_eq!(m.flags & FLAG_EXTERNAL_WRENCH, FLAG_EXTERNAL_WRENCH);
    let back = m.to_pose_setpoint(&SetpointLimits::default()).unwrap();
    assert!((back.attitude - r).norm() < 1e-12);
    assert_eq!(back.position, sp.position);
    assert_eq!(back.external_force_world, sp.external_force_world);
    // The identity attitude survives exactly (no rounding).
    let hover = PoseSetpointMsg::from_pose_setpoint::<4>(&PoseSetpoint::default(), 1, 1);
    assert_eq!(hover.attitude, [1.0, 0.0, 0.0, 0.0]);
    let back = hover.to_pose_setpoint(&SetpointLimits::default()).unwrap();
    assert_eq!(back.attitude, Matrix3::identity());
}

#[test]
fn rvm_messages_are_checked() {
    let s = RvmSetpoint {
        gain_scale: 1.5,
        ..RvmSetpoint::default()
    };
    assert!(matches!(
        s.validate(),
        Err(Error::OutOfLimits {
            what: "RVM setpoint gain_scale",
            ..
        })
    ));
    let mut s = RvmSetpoint {
        module_count: 2,
        ..RvmSetpoint::default()
    };
    s.thrust_feedforward[1] = 60.0;
    assert!(matches!(
        s.validate(),
        Err(Error::OutOfLimits { index: 1, .. })
    ));
    let mut st = RvmState::default();
    st.modal_velocity[3] = f64::NAN;
    assert!(matches!(
        st.validate(),
        Err(Error::NonFinite { index: 3, .. })
    ));
    let st = StateSample {
        status: 9,
        ..StateSample::default()
    };
    assert!(st.validate().is_err());
    // Rotor bits only within link_count, the padding zero.
    let st = StateSample {
        link_count: 4,
        rotors_out: 0b0010,
        ..StateSample::default()
    };
    assert!(st.validate().is_ok());
    let mut listed = st.rotors_out_list();
    assert_eq!((listed.next(), listed.next()), (Some(2), None));
    for bad in [
        StateSample {
            link_count: 4,
            rotors_out: 0b1_0000,
            ..StateSample::default()
        },
        StateSample {
            reserved: 1,
            ..StateSample::default()
        },
    ] {
        assert!(bad.validate().is_err());
    }
}

#[test]
fn messages_have_no_padding_surprises() {
    // Sizes are sums of their fields (no implicit padding between u32 pairs and f64s).
    assert_eq!(core::mem::size_of::<MessageHeader>(), 24);
    assert_eq!(
        core::mem::size_of::<PoseSetpointMsg>(),
        24 + 8 + 8 * (3 + 3 + 4 + 3 + 8 + 8 + 3 + 3 + 24)
    );
}
