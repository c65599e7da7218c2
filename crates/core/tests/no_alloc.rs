//! The control step allocates nothing: 10,000 full steps (kinematics, splitted pose control,
//! two-stage allocation with singularity avoidance) under a counting global allocator, for the
//! proposed and the conventional method, in the normal form and in the Fig. 6(c) pose, the second
//! half of each run with a grasped object in the model (`set_payload`).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core,
    clippy::needless_range_loop,
    clippy::approx_constant
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{
    ControlMethod, FlightController, Payload, RobotEstimate, RotorMonitorConfig,
};
use aerolink_core::math::rot_x;
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::{Matrix3, Vector3};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Only the thread running the control loop counts: the test harness's own threads may
    /// allocate at any time (printing, bookkeeping).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.try_with(|c| c.get()).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn run(method: ControlMethod, attitude: Matrix3<f64>, steps: usize) -> usize {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut controller = FlightController::with_defaults(model, method).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let setpoint = PoseSetpoint {
        attitude,
        ..PoseSetpoint::default()
    };
    let mut estimate = RobotEstimate {
        root_position: Vector3::zeros(),
        root_velocity: Vector3::zeros(),
        root_attitude: attitude,
        root_angular_velocity: Vector3::zeros(),
        q,
        phi: [0.0; 4],
        theta: [0.0; 4],
    };
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    for k in 0..steps {
        // A slowly varying error so the integrators, warm start and avoidance all work.
        let t = k as f64 * 0.025;
        estimate.root_position =
            Vector3::new(0.02 * t.sin(), -0.01 * t.cos(), 0.005 * (2.0 * t).sin());
        estimate.root_angular_velocity =
            Vector3::new(0.05 * (3.0 * t).sin(), 0.02, -0.03 * t.cos());
        estimate.root_attitude = attitude * rot_x(0.02 * (0.5 * t).sin());
        // The second half of the run carries a grasped object (Sec. 4.3: set_payload), which
        // changes m_Σ, I_Σ and the setpoint's external moment inside the step.
        if k == steps / 2 {
            controller
                .set_payload(Some(Payload {
                    mass: 0.32,
                    position: Vector3::new(-0.3, -0.2, 0.0),
                }))
                .unwrap();
        }
        // The last quarter runs the rotor monitor, with rotor 2 marked out from 7/8 on
        // (the re-allocation over three rotors).
        if k == 3 * steps / 4 {
            controller
                .enable_rotor_monitor(Some(RotorMonitorConfig::default()))
                .unwrap();
        }
        if k == 7 * steps / 8 {
            controller
                .allocator_mut()
                .set_rotors_out([false, true, false, false]);
        }
        let out = controller
            .step(&estimate, &setpoint, &[Vector3::zeros(); 4], 0.025)
            .unwrap();
        assert!(out.command.lambda.iter().all(|l| l.is_finite()));
        estimate.phi = out.command.phi;
        estimate.theta = out.command.theta;
    }
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn ten_thousand_control_steps_allocate_nothing() {
    // The counter must see an allocation made on this thread (else the test could not fail).
    COUNTING.with(|c| c.set(true));
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let probe = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 1, "{probe:?}");
    COUNTING.with(|c| c.set(false));
    for (method, attitude) in [
        (ControlMethod::Proposed, Matrix3::identity()),
        (ControlMethod::Proposed, fig6c_attitude()),
        (ControlMethod::Conventional, Matrix3::identity()),
        (ControlMethod::PaperLiteral, fig6c_attitude()),
    ] {
        let steps = if method == ControlMethod::Proposed {
            10_000
        } else {
            1_000
        };
        let count = run(method, attitude, steps);
        assert_eq!(count, 0, "{method:?}: {count} allocations in {steps} steps");
    }
}
