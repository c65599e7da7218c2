//! A rotor out: the allocation over the remaining rotors and the rotor monitor.
//!
//! * Allocation with rotor k marked out (each k of the quad, normal form and random poses,
//!   rotors without the 30 N limit):
//!   λ_k = 0, the wrench met (residual recomputed from the command's kinematics), and for the
//!   single-stage minimum (conventional method) the KKT conditions of
//!   `min Σλ² s.t. Q(θ, φ) λ = w` over the three remaining rotors, checked with a
//!   finite-difference Jacobian.
//! * The monitor (DRAGON (103)–(104) residual) on a rigid body integrated here (Newton–Euler
//!   with the true thrusts): a rotor that stops is found within 0.2 s and only that rotor; a
//!   sideways push, a 30 % weak rotor and sensor noise mark nothing out.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core,
    clippy::needless_range_loop
)]

use crate::common::{random_joints, Rng};

use aerolink_core::control::allocation::{
    AllocationMethod, AllocationReport, AllocationRequest, AllocationStatus, Allocator,
    AllocatorConfig, Command,
};
use aerolink_core::control::pose::{PoseSetpoint, RigidState};
use aerolink_core::control::rotor_health::{RotorHealth, RotorMonitor, RotorMonitorConfig};
use aerolink_core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::wrench::achieved_wrench;
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, DRAGON_QUAD};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3, Vector6};

/// The quad with rotors that give up to 200 N: the allocation's own behaviour, apart from the
/// thrust limits of the real rotors (see the 30 N test below).
fn unlimited_quad() -> RobotModel<4> {
    let mut params = DRAGON_QUAD;
    for l in params.links.iter_mut() {
        l.gimbal.thrust_max = 200.0;
    }
    RobotModel::new(params).unwrap()
}

fn hover_request(model: &RobotModel<4>, torque: Vector3<f64>) -> AllocationRequest<4> {
    let w = model.gravity_wrench(&Matrix3::identity());
    AllocationRequest::wrench(Vector6::new(w[0], w[1], w[2], torque.x, torque.y, torque.z))
}

fn allocate_without(
    model: &RobotModel<4>,
    kin: &Kinematics<4>,
    request: &AllocationRequest<4>,
    method: AllocationMethod,
    out: usize,
) -> (Command<4>, AllocationReport) {
    let mut allocator = Allocator::new(AllocatorConfig {
        method,
        ..AllocatorConfig::default()
    });
    let mut mask = [false; 4];
    mask[out] = true;
    allocator.set_rotors_out(mask);
    let mut cmd = Command::default();
    let report = allocator.allocate(model, kin, request, &mut cmd).unwrap();
    (cmd, report)
}

/// The wrench of (λ, φ, θ) recomputed from the model's kinematics.
fn wrench_of(model: &RobotModel<4>, q: &JointAngles<4>, x: &[f64; 12]) -> Vector6<f64> {
    let lambda = [x[0], x[3], x[6], x[9]];
    let phi = [x[1], x[4], x[7], x[10]];
    let theta = [x[2], x[5], x[8], x[11]];
    let kin = model.kinematics(q, &phi, &theta).unwrap();
    achieved_wrench(&kin, &lambda)
}

#[test]
fn each_rotor_out_gets_no_thrust_and_the_others_meet_the_wrench() {
    let model = unlimited_quad();
    let mut rng = Rng(7);
    let mut poses = vec![JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap()];
    for _ in 0..20 {
        poses.push(random_joints(&mut rng, model.params(), 0.0));
    }
    let mut met = 0;
    for q in &poses {
        let kin = model.kinematics(q, &[0.0; 4], &[0.0; 4]).unwrap();
        let torque = Vector3::new(
            rng.uniform(-0.3, 0.3),
            rng.uniform(-0.3, 0.3),
            rng.uniform(-0.2, 0.2),
        );
        let request = hover_request(&model, torque);
        for out in 0..4 {
            for method in [
                AllocationMethod::TwoStage,
                AllocationMethod::Paper,
                AllocationMethod::Conventional,
            ] {
                let (cmd, report) = allocate_without(&model, &kin, &request, method, out);
                let status = report.status;
                assert_eq!(cmd.lambda[out], 0.0, "rotor {out} out, {method:?}");
                if status != AllocationStatus::Converged {
                    continue;
                }
                met += 1;
                let mut x = [0.0; 12];
                for i in 0..4 {
                    x[3 * i] = cmd.lambda[i];
                    x[3 * i + 1] = cmd.phi[i];
                    x[3 * i + 2] = cmd.theta[i];
                }
                let residual = (wrench_of(&model, q, &x) - request.full).norm();
                assert!(
                    residual <= 1e-5,
                    "rotor {out} out, {method:?}: residual {residual:e}"
                );
            }
        }
    }
    // The normal form and most random poses are reachable with three rotors.
    assert!(
        met >= poses.len() * 4 * 3 * 3 / 4,
        "only {met} of {} converged",
        poses.len() * 12
    );
}

#[test]
fn conventional_minimum_without_a_rotor_meets_the_kkt_conditions() {
    // min Σ λ_j² over the three remaining rotors subject to Q(θ, φ) λ = w: at the minimum the
    // gradient (2λ_j, 0, 0 per rotor) lies in the row space of the constraint Jacobian (here by
    // central differences of the recomputed wrench).
    let model = unlimited_quad();
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let request = hover_request(&model, Vector3::new(0.2, -0.1, 0.05));
    for out in 0..4 {
        let (cmd, report) =
            allocate_without(&model, &kin, &request, AllocationMethod::Conventional, out);
        assert_eq!(
            report.status,
            AllocationStatus::Converged,
            "rotor {out} out: {cmd:?} {report:?}"
        );
        let mut x = [0.0; 12];
        for i in 0..4 {
            x[3 * i] = cmd.lambda[i];
            x[3 * i + 1] = cmd.phi[i];
            x[3 * i + 2] = cmd.theta[i];
        }
        let active: Vec<usize> = (0..12).filter(|k| k / 3 != out).collect();
        let h = 1e-6;
        let mut jac = DMatrix::zeros(6, active.len());
        for (c, &k) in active.iter().enumerate() {
            let (mut plus, mut minus) = (x, x);
            plus[k] += h;
            minus[k] -= h;
            let d = (wrench_of(&model, &q, &plus) - wrench_of(&model, &q, &minus)) / (2.0 * h);
            for r in 0..6 {
                jac[(r, c)] = d[r];
            }
        }
        let grad = DVector::from_iterator(
            active.len(),
            active
                .iter()
                .map(|&k| if k % 3 == 0 { 2.0 * x[k] } else { 0.0 }),
        );
        let jjt = &jac * jac.transpose();
        let mu = jjt.lu().solve(&(&jac * &grad)).unwrap();
        let stationarity = (&grad - jac.transpose() * mu).norm() / grad.norm();
        assert!(
            stationarity < 1e-5,
            "rotor {out} out: KKT stationarity {stationarity:e}"
        );
    }
}

#[test]
fn with_a_rotor_out_every_method_allocates_the_full_wrench_in_one_stage() {
    // `Allocator::set_rotors_out`: the two-stage and paper methods run the single stage of the
    // full wrench (stage 2 with φ fixed would have exactly six coordinates for three rotors).
    // With a truncated wrench that differs from the full one, their commands must equal the
    // conventional method's (whose single-stage minimum the KKT test above checks), bit for
    // bit, and meet the full wrench, not the truncated one. With all four rotors the two-stage
    // command differs (stage 1 allocates the truncated wrench).
    let model = unlimited_quad();
    let mut rng = Rng(18);
    let mut checked = 0;
    for k in 0..10 {
        let q = if k == 0 {
            JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap()
        } else {
            random_joints(&mut rng, model.params(), 0.2)
        };
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let mut request = hover_request(&model, Vector3::new(0.2, -0.1, 0.05));
        request.truncated = request.full;
        request.truncated[3] += 0.3;
        request.truncated[5] -= 0.2;
        for out in 0..4 {
            let (conventional, c_report) =
                allocate_without(&model, &kin, &request, AllocationMethod::Conventional, out);
            if c_report.status != AllocationStatus::Converged {
                continue;
            }
            for method in [AllocationMethod::TwoStage, AllocationMethod::Paper] {
                let (cmd, report) = allocate_without(&model, &kin, &request, method, out);
                assert_eq!(cmd, conventional, "pose {k}, rotor {out} out, {method:?}");
                assert_eq!(report.iterations, report.stage1.iterations);
                assert!(report.residual <= 1e-6, "{report:?}");
                checked += 1;
            }
        }
        let mut all = Allocator::new(AllocatorConfig::default());
        let mut both = Command::default();
        all.allocate(&model, &kin, &request, &mut both).unwrap();
        let mut conventional_all = Allocator::new(AllocatorConfig {
            method: AllocationMethod::Conventional,
            ..AllocatorConfig::default()
        });
        let mut one = Command::default();
        conventional_all
            .allocate(&model, &kin, &request, &mut one)
            .unwrap();
        assert_ne!(both, one, "pose {k}: four rotors, two stages");
    }
    // Most of the 10 poses × 4 rotors × 2 methods converge with three rotors.
    assert!(checked >= 60, "only {checked} of 80 compared");
}

/// A rigid body (the quad, fixed pose) hovering on its commanded thrusts, integrated here;
/// `true_thrust` turns the commanded thrusts into what the rotors give at time t, `push` is an
/// external force (world) at a point of the body (CoG frame). The monitor sees the state at
/// 100 Hz, with optional noise.
struct Flight {
    kin: Kinematics<4>,
    commanded: [f64; 4],
    monitor: RotorMonitor<4>,
    state: RigidState,
    time: f64,
}

impl Flight {
    fn new(config: RotorMonitorConfig) -> Self {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
        let kin0 = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let mut cmd = Command::default();
        Allocator::new(AllocatorConfig::default())
            .allocate(
                &model,
                &kin0,
                &hover_request(&model, Vector3::zeros()),
                &mut cmd,
            )
            .unwrap();
        let kin = model.kinematics(&q, &cmd.phi, &cmd.theta).unwrap();
        Self {
            kin,
            commanded: cmd.lambda,
            monitor: RotorMonitor::new(config).unwrap(),
            state: RigidState::default(),
            time: 0.0,
        }
    }

    /// Flies `duration` seconds; returns the time at which a rotor was first marked out.
    fn fly(
        &mut self,
        duration: f64,
        true_thrust: &dyn Fn(f64, [f64; 4]) -> [f64; 4],
        push: &dyn Fn(f64) -> (Vector3<f64>, Vector3<f64>),
        noise: Option<&mut Rng>,
    ) -> Option<(f64, usize)> {
        let g = 9.80665;
        let (m, inertia) = (self.kin.total_mass, self.kin.inertia);
        let inertia_inv = inertia.try_inverse().unwrap();
        let substeps = 10;
        let h = 0.01 / substeps as f64;
        let mut noise = noise;
        let mut first = None;
        let steps = (duration / 0.01).round() as usize;
        for _ in 0..steps {
            for _ in 0..substeps {
                let thrust = true_thrust(self.time, self.commanded);
                let w = achieved_wrench(&self.kin, &thrust);
                let (f_world, point) = push(self.time);
                let s = &mut self.state;
                let r = s.attitude;
                let f_rotor = w.fixed_rows::<3>(0).into_owned();
                let mut tau = w.fixed_rows::<3>(3).into_owned();
                tau += point.cross(&(r.transpose() * f_world));
                let acc = (r * f_rotor + f_world) / m - Vector3::new(0.0, 0.0, g);
                let omega_dot =
                    inertia_inv * (tau - s.angular_velocity.cross(&(inertia * s.angular_velocity)));
                s.velocity += acc * h;
                s.angular_velocity += omega_dot * h;
                s.attitude = r * Rotation3::new(s.angular_velocity * h).into_inner();
                self.time += h;
            }
            let mut seen = self.state;
            if let Some(rng) = noise.as_deref_mut() {
                for v in seen.velocity.iter_mut() {
                    *v += 0.005 * rng.normal();
                }
                for v in seen.angular_velocity.iter_mut() {
                    *v += 0.01 * rng.normal();
                }
            }
            let out = self
                .monitor
                .update(&self.kin, &seen, m, &inertia, &self.commanded, g, 0.01)
                .unwrap();
            if first.is_none() {
                if let Some(i) = out.iter().position(|&o| o) {
                    first = Some((self.time, i));
                }
            }
        }
        first
    }
}

fn no_push(_: f64) -> (Vector3<f64>, Vector3<f64>) {
    (Vector3::zeros(), Vector3::zeros())
}

#[test]
fn a_rotor_that_stops_is_found_within_0_2_s_and_only_that_one() {
    for out in 0..4 {
        let mut flight = Flight::new(RotorMonitorConfig::default());
        let fail_at = 1.0;
        let thrust = move |t: f64, mut l: [f64; 4]| {
            if t >= fail_at {
                l[out] = 0.0;
            }
            l
        };
        let found = flight.fly(1.4, &thrust, &no_push, None);
        let (at, rotor) = found.unwrap_or_else(|| panic!("rotor {out}: not detected"));
        assert_eq!(rotor, out);
        let delay = at - fail_at;
        assert!(
            (0.0..=0.2).contains(&delay),
            "rotor {out}: detected {delay} s after the failure"
        );
        assert_eq!(flight.monitor.health()[out], RotorHealth::Failed);
        let others = (0..4).filter(|&i| i != out);
        assert!(others
            .clone()
            .all(|i| flight.monitor.health()[i] != RotorHealth::Failed));
    }
}

#[test]
fn a_push_a_weak_rotor_and_noise_mark_nothing_out() {
    // 20 N sideways for 0.1 s at the end of a link (the disturbance scenario's push).
    let mut flight = Flight::new(RotorMonitorConfig::default());
    let push = |t: f64| {
        if (1.0..1.1).contains(&t) {
            (Vector3::new(0.0, 20.0, 0.0), Vector3::new(0.3, 0.3, 0.0))
        } else {
            (Vector3::zeros(), Vector3::zeros())
        }
    };
    let keep = |_: f64, l: [f64; 4]| l;
    assert_eq!(flight.fly(2.0, &keep, &push, None), None, "push");

    // Rotor 1 gives 70 % of its command: weak, not failed.
    let mut flight = Flight::new(RotorMonitorConfig::default());
    let weak = |t: f64, mut l: [f64; 4]| {
        if t >= 0.5 {
            l[1] *= 0.7;
        }
        l
    };
    assert_eq!(flight.fly(1.0, &weak, &no_push, None), None, "weak rotor");
    assert_eq!(flight.monitor.health()[1], RotorHealth::Weak);
    let loss = flight.monitor.loss()[1];
    assert!(
        (loss - 0.3).abs() < 0.05,
        "weak rotor's loss estimate {loss}"
    );

    // 20 s of hover with the simulator's velocity and gyro noise.
    let mut flight = Flight::new(RotorMonitorConfig::default());
    let mut rng = Rng(3);
    assert_eq!(
        flight.fly(20.0, &keep, &no_push, Some(&mut rng)),
        None,
        "noise"
    );
}

#[test]
fn monitor_settings_are_validated() {
    let bad = [
        RotorMonitorConfig {
            fail_fraction: 1.5,
            ..RotorMonitorConfig::default()
        },
        RotorMonitorConfig {
            weak_fraction: 0.8,
            fail_fraction: 0.5,
            ..RotorMonitorConfig::default()
        },
        RotorMonitorConfig {
            confirm_time: f64::NAN,
            ..RotorMonitorConfig::default()
        },
        RotorMonitorConfig {
            observer_gain: Vector6::repeat(-1.0),
            ..RotorMonitorConfig::default()
        },
    ];
    for config in bad {
        assert!(RotorMonitor::<4>::new(config).is_err(), "{config:?}");
    }
    assert!(RotorMonitor::<8>::new(RotorMonitorConfig::default()).is_err());
}

#[test]
fn three_rotors_cannot_hold_the_normal_form_within_the_paper_rotors_30_n() {
    // With vertical thrusts the three remaining rotors must carry m g in the proportions of
    // the CoG's barycentric coordinates in their triangle (force and roll/pitch balance: three
    // equations, three unknowns); tilting a thrust only adds to it. In the normal form the
    // CoG lies near (rotors 1, 4 lost) or beyond (rotors 2, 3 lost: one rotor must push
    // down) the line between the two rotors next to the lost one, which then carry more than
    // the 30 N of the paper's rotors (dragon_quad.json, `rotor.thrust_max_N`).
    let unlimited = unlimited_quad();
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let kin = unlimited.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let weight = unlimited.total_mass() * unlimited.gravity();
    for out in 0..4 {
        let rest: Vec<usize> = (0..4).filter(|&i| i != out).collect();
        // Force and roll/pitch balance with vertical thrusts: Σ λ_i = m g, Σ λ_i (p_i × e_z) = 0,
        // with p_i × e_z the rotor's moment per newton about the CoG (CoG frame, gimbals at 0).
        let a = nalgebra::Matrix3::from_fn(|r, c| match r {
            0 => kin.thrust_directions[rest[c]].z,
            1 => kin.thrust_torques[rest[c]].x,
            _ => kin.thrust_torques[rest[c]].y,
        });
        let barycentric = a.lu().solve(&Vector3::new(weight, 0.0, 0.0)).unwrap();
        let (cmd, report) = allocate_without(
            &unlimited,
            &kin,
            &hover_request(&unlimited, Vector3::zeros()),
            AllocationMethod::TwoStage,
            out,
        );
        assert_eq!(
            report.status,
            AllocationStatus::Converged,
            "rotor {out} out"
        );
        for (k, &i) in rest.iter().enumerate() {
            // A negative weight (the CoG outside the triangle) is a thrust turned downwards
            // (φ ≈ ±π), which the allocation finds: compare magnitudes.
            let rel = (cmd.lambda[i] - barycentric[k].abs()).abs() / weight;
            assert!(
                rel < 0.02,
                "rotor {out} out, rotor {i}: allocation {} N, barycentric {} N",
                cmd.lambda[i],
                barycentric[k]
            );
        }
        let most = rest.iter().map(|&i| cmd.lambda[i]).fold(0.0, f64::max);
        assert!(most > 30.0, "rotor {out} out: {most} N");
    }
}

/// [`FlightController::set_integrator_hold_on_saturation`]: with rotors of 22 N (hover needs
/// about 18–21 N each), 1 m below the setpoint the z P term asks for m (g + 2.8) ≈ 101 N > 88 N,
/// so the command is clamped. The first step integrates the error (no clamped command before
/// it): ∫e_z = 1 m · dt. With the hold off the second step integrates again (2 dt); with it on
/// the integral stays at dt. A step whose command is not clamped integrates as usual.
#[test]
fn a_clamped_command_holds_the_pose_integrators_when_asked() {
    let mut params = DRAGON_QUAD;
    for l in params.links.iter_mut() {
        l.gimbal.thrust_max = 22.0;
    }
    let model = RobotModel::new(params).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let estimate = RobotEstimate {
        root_position: Vector3::zeros(),
        root_velocity: Vector3::zeros(),
        root_attitude: Matrix3::identity(),
        root_angular_velocity: Vector3::zeros(),
        q,
        phi: [0.0; 4],
        theta: [0.0; 4],
    };
    let below = PoseSetpoint {
        position: kin.cog_in_root + Vector3::new(0.0, 0.0, 1.0),
        ..PoseSetpoint::default()
    };
    let at = PoseSetpoint {
        position: kin.cog_in_root + Vector3::new(0.0, 0.0, 0.01),
        ..PoseSetpoint::default()
    };
    let dt = 0.025;
    for hold in [false, true] {
        let mut c = FlightController::with_defaults(model, ControlMethod::Proposed).unwrap();
        assert!(!c.integrator_hold_on_saturation());
        c.set_integrator_hold_on_saturation(hold);
        let first = c
            .step(&estimate, &below, &[Vector3::zeros(); 4], dt)
            .unwrap();
        assert!(first.report.thrust_clamped, "{:?}", first.command.lambda);
        let z1 = c.pose().position_integral().z;
        assert!((z1 - dt).abs() < 1e-12, "{z1}");
        let second = c
            .step(&estimate, &below, &[Vector3::zeros(); 4], dt)
            .unwrap();
        assert!(second.report.thrust_clamped);
        let z2 = c.pose().position_integral().z;
        if hold {
            assert_eq!(z2, z1);
        } else {
            assert!((z2 - 2.0 * dt).abs() < 1e-12, "{z2}");
        }
        // 1 cm below: not clamped; the step after it integrates again (+0.01 m · dt), held or not.
        let third = c.step(&estimate, &at, &[Vector3::zeros(); 4], dt).unwrap();
        assert!(!third.report.thrust_clamped, "{:?}", third.command.lambda);
        let z3 = c.pose().position_integral().z;
        c.step(&estimate, &at, &[Vector3::zeros(); 4], dt).unwrap();
        let z4 = c.pose().position_integral().z;
        assert!((z4 - (z3 + 0.01 * dt)).abs() < 1e-12, "{z3} {z4}");
        // `reset` forgets the clamped command: the next step integrates from zero.
        let clamped = c
            .step(&estimate, &below, &[Vector3::zeros(); 4], dt)
            .unwrap();
        assert!(clamped.report.thrust_clamped);
        c.reset();
        c.step(&estimate, &at, &[Vector3::zeros(); 4], dt).unwrap();
        let z5 = c.pose().position_integral().z;
        assert!((z5 - 0.01 * dt).abs() < 1e-12, "{z5}");
    }
}
