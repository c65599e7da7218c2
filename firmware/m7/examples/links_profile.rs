//! Host profiling helper for the growth with the number of links: 200 proposed-method steps of
//! `RobotParams::<N>::dragon_like()` in the planar spiral of `benches/control_step.rs` (group
//! `control_step_links`), N from the first argument (2, 4, 6 or 8). Prints a hash of every
//! command's bits and the total allocation iterations, so that two versions of the core can be
//! compared for identical results; run under `valgrind --tool=callgrind` for a deterministic
//! instruction count. With `--dump` as the second argument it also prints every command value
//! (one line per step: λ, φ, θ), to measure how far two versions' results lie apart.
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink_core::multilink::{JointAngles, RobotModel, RobotParams};
use aerolink_core::Error;
use nalgebra::{Matrix3, Vector3};

fn run<const N: usize>(dump: bool) -> Result<(), Error> {
    let model = RobotModel::new(RobotParams::<N>::dragon_like())?;
    let mut q = JointAngles::<N>::default();
    let yaw = (2.0 * std::f64::consts::PI / N as f64).min(1.5);
    // Joints 1..N−1 (the last entry of the array has no joint), as in the bench.
    for y in q.yaw.iter_mut().take(N - 1) {
        *y = yaw;
    }
    let mut controller = FlightController::with_defaults(model, ControlMethod::Proposed)?;
    let mut estimate = RobotEstimate {
        root_position: Vector3::new(0.01, -0.02, 0.005),
        root_velocity: Vector3::new(0.01, 0.0, -0.01),
        root_attitude: Matrix3::identity(),
        root_angular_velocity: Vector3::new(0.02, -0.01, 0.03),
        q,
        phi: [0.0; N],
        theta: [0.0; N],
    };
    let setpoint = PoseSetpoint::default();
    let (mut hash, mut iterations) = (0u64, 0usize);
    for k in 1..=200u64 {
        estimate.root_position.x = 0.01 * ((k % 100) as f64 / 100.0);
        let out = controller.step(&estimate, &setpoint, &[Vector3::zeros(); N], 0.025)?;
        estimate.phi = out.command.phi;
        estimate.theta = out.command.theta;
        iterations += out.report.iterations;
        let c = &out.command;
        for v in c.lambda.iter().chain(c.phi.iter()).chain(c.theta.iter()) {
            hash = hash.rotate_left(5) ^ v.to_bits();
        }
        if dump {
            let values: Vec<String> = c
                .lambda
                .iter()
                .chain(c.phi.iter())
                .chain(c.theta.iter())
                .map(|v| format!("{v:e}"))
                .collect();
            println!("step {k} {}", values.join(" "));
        }
    }
    println!("N={N} hash={hash:016x} iterations={iterations}");
    Ok(())
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(4);
    let dump = std::env::args().nth(2).as_deref() == Some("--dump");
    let result = match n {
        2 => run::<2>(dump),
        4 => run::<4>(dump),
        6 => run::<6>(dump),
        8 => run::<8>(dump),
        _ => {
            eprintln!("N must be 2, 4, 6 or 8");
            std::process::exit(2);
        }
    };
    if let Err(e) = result {
        eprintln!("step failed: {e:?}");
        std::process::exit(1);
    }
}
