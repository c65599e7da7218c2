//! Criterion benches of the hot path (DESIGN.md): one full control step (kinematics + splitted
//! control + two-stage allocation), the allocation alone, conventional vs two-stage, and the
//! growth with the number of links N = 2, 4, 6, 8. Inputs are fixed poses with a slowly varying
//! error, so every iteration does the same kind of work as in flight; the controller is reset
//! every 120 steps (the firmware's 20 warm-up and 100 timed steps), so that its integrators
//! do not wind up over criterion's iterations. The unit of cost is
//! `min_norm_cholesky_6x12`: one minimum-norm solve `x = Aᵀ (A Aᵀ)⁻¹ b` of the quad's 6×12
//! vectored-force map A = Q̃ (DRAGON (49)–(50)) by a Cholesky factorisation of the 6×6 normal
//! matrix; docs/src/firmware.md reports every step as a multiple of it.

use std::hint::black_box;

use aerolink::core::control::allocation::{
    AllocationMethod, AllocationRequest, Allocator, AllocatorConfig, Command,
};
use aerolink::core::control::pose::PoseSetpoint;
use aerolink::core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink::core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink::core::multilink::wrench::vectored_force_block;
use aerolink::core::multilink::{JointAngles, RobotModel, RobotParams, DRAGON_QUAD};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Cholesky, Matrix3, SMatrix, Vector3, Vector6};

fn estimate<const N: usize>(q: JointAngles<N>, attitude: Matrix3<f64>) -> RobotEstimate<N> {
    RobotEstimate {
        root_position: Vector3::new(0.01, -0.02, 0.005),
        root_velocity: Vector3::new(0.01, 0.0, -0.01),
        root_attitude: attitude,
        root_angular_velocity: Vector3::new(0.02, -0.01, 0.03),
        q,
        phi: [0.0; N],
        theta: [0.0; N],
    }
}

/// A planar spiral: every yaw joint at min(2π/N, 1.5) rad, pitch 0.
fn spiral<const N: usize>() -> JointAngles<N> {
    let mut q = JointAngles::<N>::default();
    let yaw = (2.0 * std::f64::consts::PI / N as f64).min(1.5);
    for k in 0..N - 1 {
        q.yaw[k] = yaw;
    }
    q
}

fn step_bench<const N: usize>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    model: RobotModel<N>,
    method: ControlMethod,
    q: JointAngles<N>,
    attitude: Matrix3<f64>,
) {
    let mut controller = FlightController::with_defaults(model, method).expect("controller");
    let mut est = estimate(q, attitude);
    let setpoint = PoseSetpoint {
        attitude,
        ..PoseSetpoint::default()
    };
    let mut k = 0u64;
    c.bench_function(id, |b| {
        b.iter(|| {
            k += 1;
            // A cycle of 120 steps from a reset, as the firmware runs (20 warm-up + 100 timed):
            // without it the integrators of the constant position error wind up over the
            // millions of iterations criterion runs, and the bench measures the saturated
            // wrench of a wound-up controller (N = 8: 97 µs instead of 14 µs, 2026-12-18).
            if k % 120 == 0 {
                controller.reset();
            }
            est.root_position.x = 0.01 * ((k % 100) as f64 / 100.0);
            let out = controller
                .step(black_box(&est), &setpoint, &[Vector3::zeros(); N], 0.025)
                .expect("step");
            est.phi = out.command.phi;
            est.theta = out.command.theta;
            black_box(out.command)
        })
    });
}

fn control_step(c: &mut Criterion) {
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    let q = JointAngles::from_slice(&NORMAL_FORM).expect("q");
    let mut group = c.benchmark_group("control_step_quad");
    for (name, method) in [
        ("proposed", ControlMethod::Proposed),
        ("paper_literal", ControlMethod::PaperLiteral),
        ("conventional", ControlMethod::Conventional),
    ] {
        step_bench(
            &mut group,
            BenchmarkId::new(name, "normal_form"),
            model,
            method,
            q,
            Matrix3::identity(),
        );
        step_bench(
            &mut group,
            BenchmarkId::new(name, "fig6c"),
            model,
            method,
            q,
            fig6c_attitude(),
        );
    }
    group.finish();
}

fn allocation(c: &mut Criterion) {
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    let q = JointAngles::from_slice(&NORMAL_FORM).expect("q");
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).expect("kin");
    let hover = model.gravity_wrench(&Matrix3::identity());
    let mut request =
        AllocationRequest::wrench(hover + Vector6::new(0.3, -0.2, 0.5, 0.05, -0.04, 0.02));
    request.truncated = hover;
    let mut group = c.benchmark_group("allocation_quad");
    for (name, method) in [
        ("two_stage", AllocationMethod::TwoStage),
        ("paper_literal", AllocationMethod::Paper),
        ("conventional", AllocationMethod::Conventional),
    ] {
        let mut allocator = Allocator::new(AllocatorConfig {
            method,
            ..AllocatorConfig::default()
        });
        let mut command = Command::default();
        group.bench_function(name, |b| {
            b.iter(|| {
                let report = allocator
                    .allocate(&model, black_box(&kin), black_box(&request), &mut command)
                    .expect("allocate");
                black_box(report.residual)
            })
        });
    }
    group.finish();
}

/// One 6×12 minimum-norm solve by Cholesky of the 6×6 normal matrix (the unit of cost).
fn min_norm_cholesky(c: &mut Criterion) {
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    let q = JointAngles::from_slice(&NORMAL_FORM).expect("q");
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).expect("kin");
    let mut a = SMatrix::<f64, 6, 12>::zeros();
    for i in 0..4 {
        let block = vectored_force_block(&kin, i).expect("block");
        a.fixed_view_mut::<6, 3>(0, 3 * i).copy_from(&block);
    }
    let b = model.gravity_wrench(&Matrix3::identity())
        + Vector6::new(0.3, -0.2, 0.5, 0.05, -0.04, 0.02);
    c.bench_function("min_norm_cholesky_6x12", |bench| {
        bench.iter(|| {
            let a = black_box(&a);
            let chol = Cholesky::new(a * a.transpose()).expect("positive definite");
            let x = a.transpose() * chol.solve(black_box(&b));
            black_box(x)
        })
    });
}

fn links(c: &mut Criterion) {
    let mut group = c.benchmark_group("control_step_links");
    macro_rules! n {
        ($n:literal) => {{
            let model = RobotModel::new(RobotParams::<$n>::dragon_like()).expect("model");
            step_bench(
                &mut group,
                BenchmarkId::new("proposed", $n),
                model,
                ControlMethod::Proposed,
                spiral::<$n>(),
                Matrix3::identity(),
            );
        }};
    }
    n!(2);
    n!(4);
    n!(6);
    n!(8);
    group.finish();
}

criterion_group!(benches, min_norm_cholesky, control_step, allocation, links);
criterion_main!(benches);
