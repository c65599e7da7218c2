//! Property-based tests of the core's inputs (issue 18 item 1): the control step and the
//! allocator over random inputs within and beyond their ranges, with NaN, ±∞, subnormals, ±0,
//! 1e±300 mixed in, and the setpoint message's `validate` over messages as they may arrive
//! (any bit pattern in any field) against an oracle written from its documentation. Each
//! property: no panic (proptest reports one as a failure), and either a result that is finite
//! and within its limits, or an `Err` whose message names something; a non-finite input is
//! never accepted, a valid one never refused. The control step runs with and without the rotor
//! monitor, the allocator with and without a rotor out (which must then get λ = 0).
//!
//! The case count is proptest's `PROPTEST_CASES` (default here 256 per property, a few seconds
//! in the test profile); `scripts/fuzz` runs the same properties with 10⁶ cases each.

#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use aerolink_core::control::allocation::{AllocationRequest, Allocator, AllocatorConfig, Command};
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use proptest::prelude::*;
use proptest::test_runner::Config;

const N: usize = 4;

/// The case count: `PROPTEST_CASES` when set (`scripts/fuzz`), else 256.
pub(crate) fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// Values no sane input has: NaN, ±∞, ±0, the smallest subnormal, the smallest normal, ±1e300.
pub(crate) fn special() -> BoxedStrategy<f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(5e-324),
        Just(f64::MIN_POSITIVE),
        Just(1e300),
        Just(-1e300),
    ]
    .boxed()
}

/// Mostly values in `[-range, range]`, sometimes far outside it, sometimes special.
pub(crate) fn number(range: f64) -> BoxedStrategy<f64> {
    prop_oneof![
        8 => -range..range,
        1 => -1e6..1e6,
        1 => special(),
    ]
    .boxed()
}

pub(crate) fn vector3(range: f64) -> BoxedStrategy<Vector3<f64>> {
    [number(range), number(range), number(range)]
        .prop_map(|[x, y, z]| Vector3::new(x, y, z))
        .boxed()
}

fn array4(range: f64) -> BoxedStrategy<[f64; N]> {
    [number(range), number(range), number(range), number(range)].boxed()
}

/// A rotation (from a random rotation vector), or sometimes an arbitrary, possibly
/// non-finite matrix.
pub(crate) fn attitude() -> BoxedStrategy<Matrix3<f64>> {
    prop_oneof![
        9 => [-3.0..3.0, -3.0..3.0, -3.0..3.0f64].prop_map(|[x, y, z]| {
            Rotation3::from_scaled_axis(Vector3::new(x, y, z)).into_inner()
        }),
        1 => [vector3(2.0), vector3(2.0), vector3(2.0)]
            .prop_map(|[a, b, c]| Matrix3::from_columns(&[a, b, c])),
    ]
    .boxed()
}

fn estimate() -> BoxedStrategy<RobotEstimate<N>> {
    (
        vector3(5.0),
        vector3(2.0),
        attitude(),
        vector3(3.0),
        array4(2.0),
        array4(2.0),
        array4(3.5),
        array4(2.0),
    )
        .prop_map(|(p, v, r, w, pitch, yaw, phi, theta)| RobotEstimate {
            root_position: p,
            root_velocity: v,
            root_attitude: r,
            root_angular_velocity: w,
            q: JointAngles { pitch, yaw },
            phi,
            theta,
        })
        .boxed()
}

fn setpoint() -> BoxedStrategy<PoseSetpoint> {
    (
        vector3(5.0),
        vector3(2.0),
        attitude(),
        vector3(2.0),
        vector3(5.0),
        vector3(2.0),
    )
        .prop_map(|(p, v, r, w, f, t)| PoseSetpoint {
            position: p,
            velocity: v,
            attitude: r,
            angular_velocity: w,
            external_force_world: f,
            external_torque_cog: t,
        })
        .boxed()
}

pub(crate) fn dt() -> BoxedStrategy<f64> {
    prop_oneof![
        6 => Just(0.025),
        2 => 1e-4..0.1f64,
        1 => -1.0..1.0f64,
        1 => special(),
    ]
    .boxed()
}

fn method() -> BoxedStrategy<ControlMethod> {
    prop_oneof![
        Just(ControlMethod::Proposed),
        Just(ControlMethod::PaperLiteral),
        Just(ControlMethod::Conventional),
    ]
    .boxed()
}

pub(crate) fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

pub(crate) fn matrix_finite(m: &Matrix3<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
}

/// The command is finite and inside every thrust and gimbal limit of the quad, except that
/// the rotors `out` are allocated no thrust (λ = 0, below λ_min).
fn check_command_without(command: &Command<N>, out: &[bool; N]) -> Result<(), TestCaseError> {
    let model = RobotModel::new(DRAGON_QUAD).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for (i, link) in model.params().links.iter().enumerate() {
        let g = &link.gimbal;
        let (l, p, t) = (command.lambda[i], command.phi[i], command.theta[i]);
        prop_assert!(
            l.is_finite() && p.is_finite() && t.is_finite(),
            "{command:?}"
        );
        if out[i] {
            prop_assert!(l == 0.0, "rotor {i} is out but λ = {l}");
        } else {
            prop_assert!((g.thrust_min..=g.thrust_max).contains(&l), "λ{i} = {l}");
        }
        prop_assert!(
            (g.roll_limits[0]..=g.roll_limits[1]).contains(&p),
            "φ{i} = {p}"
        );
        prop_assert!(
            (g.pitch_limits[0]..=g.pitch_limits[1]).contains(&t),
            "θ{i} = {t}"
        );
    }
    Ok(())
}

/// Whether every input of one control step is finite (a step with a non-finite input must be
/// refused).
fn step_inputs_finite(
    e: &RobotEstimate<N>,
    s: &PoseSetpoint,
    internal: &[Vector3<f64>; N],
    dt: f64,
) -> bool {
    all_finite(e.root_position.as_slice())
        && all_finite(e.root_velocity.as_slice())
        && matrix_finite(&e.root_attitude)
        && all_finite(e.root_angular_velocity.as_slice())
        && all_finite(&e.q.pitch)
        && all_finite(&e.q.yaw)
        && all_finite(&e.phi)
        && all_finite(&e.theta)
        && all_finite(s.position.as_slice())
        && all_finite(s.velocity.as_slice())
        && matrix_finite(&s.attitude)
        && all_finite(s.angular_velocity.as_slice())
        && all_finite(s.external_force_world.as_slice())
        && all_finite(s.external_torque_cog.as_slice())
        && internal.iter().all(|f| all_finite(f.as_slice()))
        && dt.is_finite()
}

/// Inputs a flight controller must accept: all finite, rotations for attitudes, joint and
/// gimbal angles within their limits, forces and distances of a flying robot, dt in (0, 1] s.
fn sane(
    model: &RobotModel<N>,
    e: &RobotEstimate<N>,
    s: &PoseSetpoint,
    internal: &[Vector3<f64>; N],
    dt: f64,
) -> bool {
    let rotation = |m: &Matrix3<f64>| {
        matrix_finite(m)
            && (m.transpose() * m - Matrix3::identity()).norm() < 1e-9
            && m.determinant() > 0.0
    };
    let within = |v: f64, l: [f64; 2]| v >= l[0] && v <= l[1];
    let params = model.params();
    let joints_ok = params.links.iter().enumerate().all(|(i, link)| {
        let g = &link.gimbal;
        let j = &link.joint;
        within(e.phi[i], g.roll_limits)
            && within(e.theta[i], g.pitch_limits)
            && (i + 1 == N
                || (within(e.q.pitch[i], j.pitch_limits) && within(e.q.yaw[i], j.yaw_limits)))
    });
    let small = |v: &Vector3<f64>, r: f64| all_finite(v.as_slice()) && v.norm() <= r;
    step_inputs_finite(e, s, internal, dt)
        && rotation(&e.root_attitude)
        && rotation(&s.attitude)
        && joints_ok
        && small(&e.root_position, 10.0)
        && small(&s.position, 10.0)
        && small(&e.root_velocity, 5.0)
        && small(&s.velocity, 5.0)
        && small(&e.root_angular_velocity, 6.0)
        && small(&s.angular_velocity, 6.0)
        && small(&s.external_force_world, 10.0)
        && small(&s.external_torque_cog, 3.0)
        && internal.iter().all(|f| small(f, 5.0))
        && dt > 0.0
        && dt <= 1.0
}

proptest! {
    #![proptest_config(config())]

    /// A few consecutive steps (the controller keeps integrators and a warm start between
    /// them) with random, partly absurd inputs.
    #[test]
    fn the_control_step_returns_a_command_within_the_limits_or_an_error(
        method in method(),
        monitor in any::<bool>(),
        steps in prop::collection::vec(
            (estimate(), setpoint(), [vector3(3.0), vector3(3.0), vector3(3.0), vector3(3.0)], dt()),
            1..4,
        ),
    ) {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let mut controller = FlightController::with_defaults(model, method).unwrap();
        if monitor {
            controller
                .enable_rotor_monitor(Some(aerolink_core::control::RotorMonitorConfig::default()))
                .unwrap();
        }
        for (estimate, setpoint, internal, dt) in &steps {
            match controller.step(estimate, setpoint, internal, *dt) {
                Ok(out) => {
                    prop_assert!(
                        step_inputs_finite(estimate, setpoint, internal, *dt),
                        "a non-finite input was accepted: {estimate:?} {setpoint:?} {internal:?} dt {dt}"
                    );
                    prop_assert!(*dt > 0.0, "dt {dt} accepted");
                    check_command_without(&out.command, &out.rotors_out)?;
                    prop_assert!(out.report.residual.is_finite());
                }
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    // Valid inputs are never refused.
                    prop_assert!(
                        !sane(&model, estimate, setpoint, internal, *dt),
                        "valid inputs refused ({e}): {estimate:?} {setpoint:?} {internal:?} dt {dt}"
                    );
                }
            }
        }
    }

    /// One allocation at a random pose within the joint limits, with a random request.
    #[test]
    fn the_allocator_returns_a_command_within_the_limits_or_an_error(
        pitch in [-1.4..1.4f64, -1.4..1.4, -1.4..1.4, -1.4..1.4],
        yaw in [-1.5..1.5f64, -1.5..1.5, -1.5..1.5, -1.5..1.5],
        phi in [-1.5..1.5f64, -1.5..1.5, -1.5..1.5, -1.5..1.5],
        theta in [-1.5..1.5f64, -1.5..1.5, -1.5..1.5, -1.5..1.5],
        full in [number(60.0), number(60.0), number(60.0), number(5.0), number(5.0), number(5.0)],
        truncated in [number(60.0), number(60.0), number(60.0), number(5.0), number(5.0), number(5.0)],
        external in vector3(10.0),
        internal in [vector3(3.0), vector3(3.0), vector3(3.0), vector3(3.0)],
        method_index in 0..3usize,
        warm in any::<bool>(),
        rotor_out in prop::option::of(0..N),
    ) {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let mut q = JointAngles { pitch, yaw };
        // The last link has no joint.
        q.pitch[N - 1] = 0.0;
        q.yaw[N - 1] = 0.0;
        let Ok(kin) = model.kinematics(&q, &phi, &theta) else {
            // Outside a limit: refused with an error, which is what is wanted.
            return Ok(());
        };
        let methods = [
            aerolink_core::control::allocation::AllocationMethod::TwoStage,
            aerolink_core::control::allocation::AllocationMethod::Paper,
            aerolink_core::control::allocation::AllocationMethod::Conventional,
        ];
        let mut allocator = Allocator::new(AllocatorConfig {
            method: methods[method_index],
            warm_start: warm,
            report_fixed_phi_feasibility: true,
            ..AllocatorConfig::default()
        });
        let mut out = [false; N];
        if let Some(i) = rotor_out {
            out[i] = true;
            allocator.set_rotors_out(out);
        }
        let request = AllocationRequest {
            full: Vector6::from_row_slice(&full),
            truncated: Vector6::from_row_slice(&truncated),
            external_force: external,
            internal_forces: internal,
        };
        let request_finite = all_finite(&full)
            && all_finite(&truncated)
            && all_finite(external.as_slice())
            && internal.iter().all(|f| all_finite(f.as_slice()));
        let mut command = Command::default();
        match allocator.allocate(&model, &kin, &request, &mut command) {
            Ok(report) => {
                prop_assert!(request_finite, "a non-finite request was accepted: {request:?}");
                check_command_without(&command, &out)?;
                prop_assert!(report.residual.is_finite());
                prop_assert!(report.tau_min_fixed_phi.is_some_and(f64::is_finite));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// An f64 field of a message: a plausible value, or any bit pattern (what random bytes on the
/// wire give), or a special value.
pub(crate) fn wire_f64(range: f64) -> BoxedStrategy<f64> {
    prop_oneof![
        17 => -range..range,
        2 => any::<u64>().prop_map(f64::from_bits),
        1 => special(),
    ]
    .boxed()
}

pub(crate) fn wire_array<const K: usize>(range: f64) -> BoxedStrategy<[f64; K]> {
    prop::collection::vec(wire_f64(range), K)
        .prop_map(|v| {
            let mut out = [0.0; K];
            for (o, x) in out.iter_mut().zip(v) {
                *o = x;
            }
            out
        })
        .boxed()
}

/// A setpoint message as it may arrive: header, counts and flags mostly right, sometimes any
/// value; numbers from [`wire_f64`]; the quaternion mostly a unit one.
fn setpoint_message() -> BoxedStrategy<aerolink_core::messages::PoseSetpointMsg> {
    use aerolink_core::messages::{MessageHeader, MessageKind, PoseSetpointMsg, MAX_LINKS};
    let header = prop_oneof![
        8 => (any::<u64>(), any::<u64>())
            .prop_map(|(s, t)| MessageHeader::new(MessageKind::PoseSetpoint, s, t)),
        1 => (any::<u32>(), any::<u32>(), any::<u64>()).prop_map(|(v, k, s)| MessageHeader {
            version: v,
            kind: k,
            sequence: s,
            timestamp_ns: 0,
        }),
        1 => Just(MessageHeader::new(MessageKind::StateSample, 1, 1)),
    ];
    let quaternion = prop_oneof![
        8 => [-1.0..1.0f64, -1.0..1.0, -1.0..1.0, -1.0..1.0].prop_map(|q| {
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-3);
            [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
        }),
        2 => wire_array::<4>(1.5),
    ];
    let forces = prop::collection::vec(wire_array::<3>(600.0), MAX_LINKS).prop_map(|v| {
        let mut out = [[0.0; 3]; MAX_LINKS];
        for (o, x) in out.iter_mut().zip(v) {
            *o = x;
        }
        out
    });
    (
        header,
        prop_oneof![8 => 1..=MAX_LINKS as u32, 1 => any::<u32>()],
        prop_oneof![8 => 0..8u32, 1 => any::<u32>()],
        (
            wire_array::<3>(1200.0),
            wire_array::<3>(12.0),
            quaternion,
            wire_array::<3>(12.0),
        ),
        (wire_array::<MAX_LINKS>(3.0), wire_array::<MAX_LINKS>(3.0)),
        (wire_array::<3>(600.0), wire_array::<3>(250.0), forces),
    )
        .prop_map(
            |(header, link_count, flags, (p, v, q, w), (jp, jy), (ef, et, fi))| PoseSetpointMsg {
                header,
                link_count,
                flags,
                position: p,
                velocity: v,
                attitude: q,
                angular_velocity: w,
                joint_pitch: jp,
                joint_yaw: jy,
                external_force_world: ef,
                external_torque_cog: et,
                internal_forces: fi,
            },
        )
        .boxed()
}

/// What `PoseSetpointMsg::validate` must accept, written from its documentation (the message
/// module's doc and `SetpointLimits::default`), independently of its code.
fn setpoint_message_is_valid(m: &aerolink_core::messages::PoseSetpointMsg) -> bool {
    use aerolink_core::messages::{
        FLAG_EXTERNAL_WRENCH, FLAG_INTERNAL_FORCES, FLAG_JOINT_TARGETS, MAX_LINKS, MESSAGE_VERSION,
        QUATERNION_NORM_TOLERANCE,
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let known = FLAG_JOINT_TARGETS | FLAG_EXTERNAL_WRENCH | FLAG_INTERNAL_FORCES;
    let links = m.link_count as usize;
    let header = m.header.version == MESSAGE_VERSION && m.header.kind == 1;
    let counts = (1..=MAX_LINKS).contains(&links) && m.flags & !known == 0;
    if !(header && counts) {
        return false;
    }
    let pose = finite(&m.position)
        && m.position.iter().all(|p| p.abs() <= 1000.0)
        && finite(&m.velocity)
        && norm(&m.velocity) <= 10.0
        && finite(&m.attitude)
        && (norm(&m.attitude) - 1.0).abs() <= QUATERNION_NORM_TOLERANCE
        && finite(&m.angular_velocity)
        && norm(&m.angular_velocity) <= 10.0;
    let joints = m.flags & FLAG_JOINT_TARGETS == 0
        || (finite(&m.joint_pitch[..links - 1]) && finite(&m.joint_yaw[..links - 1]));
    let external = m.flags & FLAG_EXTERNAL_WRENCH == 0
        || (finite(&m.external_force_world)
            && finite(&m.external_torque_cog)
            && norm(&m.external_force_world) <= 500.0
            && norm(&m.external_torque_cog) <= 200.0);
    let internal = m.flags & FLAG_INTERNAL_FORCES == 0
        || m.internal_forces[..links]
            .iter()
            .all(|f| finite(f) && norm(f) <= 500.0);
    pose && joints && external && internal
}

proptest! {
    #![proptest_config(config())]

    /// Setpoint messages as they may arrive: `validate` accepts exactly the valid ones (the
    /// oracle above), never panics, and an accepted message converts to a finite setpoint.
    #[test]
    fn setpoint_messages_are_accepted_exactly_when_valid(message in setpoint_message()) {
        let verdict = message.validate();
        let valid = setpoint_message_is_valid(&message);
        prop_assert_eq!(verdict.is_ok(), valid, "{:?}: {:?}", verdict, message);
        match verdict {
            Ok(()) => {
                let limits = aerolink_core::messages::SetpointLimits::default();
                let setpoint = message.to_pose_setpoint(&limits);
                prop_assert!(setpoint.is_ok(), "{setpoint:?}");
                let s = setpoint.unwrap();
                prop_assert!(matrix_finite(&s.attitude));
                prop_assert!((s.attitude.transpose() * s.attitude - Matrix3::identity()).norm() < 1e-9);
                prop_assert!(all_finite(s.position.as_slice()) && all_finite(s.velocity.as_slice()));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
