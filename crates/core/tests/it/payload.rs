//! The object model of Sec. 4.3 / Alg. 2 in the control step ([`FlightController::set_payload`]):
//! hovering level at rest, the desired wrench carries the object's weight (m_Σ + m_o) g and the
//! opposite of its weight moment p × (−m_o g e_z) (eq. 25, 29), both written out by hand; with an
//! attitude error the attitude P term grows by the point-mass inertia m_o (|p|² E − p pᵀ)
//! (eq. 20, 26); bad payloads are refused and leave the controller unchanged.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::pose::PoseGains;
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{ControlMethod, FlightController, Payload, RobotEstimate};
use aerolink_core::math::rot_x;
use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::{Matrix3, Vector3, Vector6};

const OBJECT_MASS: f64 = 1.0;

fn object_position() -> Vector3<f64> {
    Vector3::new(-0.36, -0.2, 0.01)
}

/// Controller with P-only attitude and position gains (no I, no limits), the estimate with the
/// CoG frame at `{W}R_{CoG} = cog_attitude`, at rest, and the setpoint at the CoG, level.
fn setup(cog_attitude: Matrix3<f64>) -> (FlightController<4>, RobotEstimate<4>, PoseSetpoint, f64) {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let gains = PoseGains {
        kf_i: Vector3::zeros(),
        ktau_i: Vector3::zeros(),
        ..PoseGains::unlimited()
    };
    let controller = FlightController::new(
        model,
        ControlMethod::Proposed,
        gains,
        AllocatorConfig::default(),
    )
    .unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let root_attitude = cog_attitude * kin.cog_rotation_in_root.transpose();
    let root_position = Vector3::new(0.1, -0.2, 1.0);
    let estimate = RobotEstimate {
        root_position,
        root_velocity: Vector3::zeros(),
        root_attitude,
        root_angular_velocity: Vector3::zeros(),
        q,
        phi: [0.0; 4],
        theta: [0.0; 4],
    };
    let setpoint = PoseSetpoint {
        position: root_position + root_attitude * kin.cog_in_root,
        ..PoseSetpoint::default()
    };
    (controller, estimate, setpoint, kin.total_mass)
}

fn full_wrench(
    controller: &mut FlightController<4>,
    estimate: &RobotEstimate<4>,
    sp: &PoseSetpoint,
) -> Vector6<f64> {
    controller
        .step(estimate, sp, &[Vector3::zeros(); 4], 0.025)
        .unwrap()
        .desired
        .full
}

#[test]
fn a_payload_adds_its_weight_and_the_opposite_of_its_weight_moment_in_hover() {
    let (mut controller, estimate, setpoint, mass) = setup(Matrix3::identity());
    let g = controller.model().gravity();
    controller
        .set_payload(Some(Payload {
            mass: OBJECT_MASS,
            position: object_position(),
        }))
        .unwrap();
    let w = full_wrench(&mut controller, &estimate, &setpoint);
    // By hand: force (0, 0, (m + m_o) g); torque −p × (0, 0, −m_o g) = m_o g (p_y, −p_x, 0).
    let p = object_position();
    let expected = Vector6::new(
        0.0,
        0.0,
        (mass + OBJECT_MASS) * g,
        OBJECT_MASS * g * p.y,
        -OBJECT_MASS * g * p.x,
        0.0,
    );
    assert!((w - expected).norm() < 1e-9, "{w} vs {expected}");
    // Removing it on release gives the robot's own hover wrench again.
    controller.set_payload(None).unwrap();
    let w = full_wrench(&mut controller, &estimate, &setpoint);
    let hover = Vector6::new(0.0, 0.0, mass * g, 0.0, 0.0, 0.0);
    assert!((w - hover).norm() < 1e-9, "{w}");
}

#[test]
fn a_payload_raises_the_attitude_p_term_by_its_point_inertia() {
    let alpha = 0.1;
    let r = rot_x(alpha);
    let (mut with, estimate, setpoint, _) = setup(r);
    let (mut without, _, _, _) = setup(r);
    let g = with.model().gravity();
    let p = object_position();
    with.set_payload(Some(Payload {
        mass: OBJECT_MASS,
        position: p,
    }))
    .unwrap();
    let dw = full_wrench(&mut with, &estimate, &setpoint)
        - full_wrench(&mut without, &estimate, &setpoint);
    // The P term acts on −e_R = −sin(α) e_x (Lee's e_R of a roll α about x) with K_τ,p,x, so
    // the added inertia contributes its first column times −K_τ,p,x sin α. Written out by hand
    // for p = (−0.36, −0.2, 0.01) m, m_o = 1 kg: m_o (|p|² E − p pᵀ) e_x = (0.0401, −0.072,
    // 0.0036) kg m². Plus the compensated weight moment −p × w with the weight in the tilted
    // CoG frame w = Rx(α)ᵀ (0, 0, −m_o g) = (0, −m_o g sin α, −m_o g cos α):
    // p × w = m_o g (0.2 cos α + 0.01 sin α, −0.36 cos α, 0.36 sin α).
    assert_eq!(p, Vector3::new(-0.36, -0.2, 0.01));
    let kp = PoseGains::default().ktau_p.x;
    let (s, c) = alpha.sin_cos();
    let mg = OBJECT_MASS * g;
    let expected_torque = Vector3::new(
        -0.0401 * kp * s - mg * (0.2 * c + 0.01 * s),
        0.072 * kp * s + 0.36 * mg * c,
        -0.0036 * kp * s - 0.36 * mg * s,
    );
    let torque = Vector3::new(dw[3], dw[4], dw[5]);
    assert!(
        (torque - expected_torque).norm() < 1e-9,
        "{torque} vs {expected_torque}"
    );
}

#[test]
fn bad_payloads_are_refused_and_leave_the_model_unchanged() {
    let (mut controller, _, _, _) = setup(Matrix3::identity());
    let good = Payload {
        mass: OBJECT_MASS,
        position: object_position(),
    };
    controller.set_payload(Some(good)).unwrap();
    for bad in [
        Payload {
            mass: f64::NAN,
            ..good
        },
        Payload { mass: 0.0, ..good },
        Payload { mass: -1.0, ..good },
        Payload {
            position: Vector3::new(0.0, f64::INFINITY, 0.0),
            ..good
        },
    ] {
        assert!(controller.set_payload(Some(bad)).is_err());
        assert_eq!(controller.payload(), Some(good));
    }
}
