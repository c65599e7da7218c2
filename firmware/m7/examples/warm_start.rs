//! The warm start's tolerance (docs/src/firmware.md, "Warm start"): every step is computed
//! twice from the same controller state, once as configured (warm start of the allocation's
//! Gauss–Newton iterations from the previous cycle's forces, `AllocatorConfig::warm_start`)
//! and once with the warm start switched off for that step (the closed form of DRAGON (50) /
//! (65) as the starting point), and the largest |Δλ| [N], |Δφ|, |Δθ| [rad] is reported
//! 1. over the firmware's six cases ([`aerolink_m7::CASES`], 120 steps each) and
//! 2. over random poses: joints uniform within their limits (10 % margin), root attitude with
//!    roll, pitch, yaw uniform in ±0.6 rad, 60 steps of the firmware's slowly varying estimate
//!    each, all three methods.
//!
//! Usage (host): `cargo run --release --example warm_start --target x86_64-unknown-linux-gnu`.
use aerolink_core::control::allocation::Command;
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink_core::math::rpy_rotation;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_m7::{Runner, CASES, N, TIMED_STEPS, WARMUP_STEPS};
use nalgebra::Vector3;

#[derive(Default, Clone, Copy)]
struct Worst {
    lambda: f64,
    phi: f64,
    theta: f64,
    steps: usize,
    errors: usize,
}

impl Worst {
    fn add(&mut self, a: &Command<N>, b: &Command<N>) {
        let gap = |x: &[f64; N], y: &[f64; N]| {
            x.iter()
                .zip(y.iter())
                .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
        };
        self.lambda = self.lambda.max(gap(&a.lambda, &b.lambda));
        self.phi = self.phi.max(gap(&a.phi, &b.phi));
        self.theta = self.theta.max(gap(&a.theta, &b.theta));
        self.steps += 1;
    }

    fn print(&self, name: &str) {
        println!(
            "{{\"set\":\"{name}\",\"steps\":{},\"errors\":{},\"max_abs_d_lambda\":{:.3e},\"max_abs_d_phi\":{:.3e},\"max_abs_d_theta\":{:.3e}}}",
            self.steps, self.errors, self.lambda, self.phi, self.theta
        );
    }
}

fn cold_copy(c: &FlightController<N>) -> FlightController<N> {
    let mut cold = *c;
    cold.allocator_mut().config.warm_start = false;
    cold
}

struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn main() {
    let mut all = Worst::default();
    // The `…_warm` cases (warm start on) against the cold start from the same state.
    for case in CASES.iter().filter(|c| c.warm_start) {
        let mut runner = Runner::new(case).expect("runner");
        let mut worst = Worst::default();
        for _ in 0..WARMUP_STEPS + TIMED_STEPS {
            let mut cold = runner;
            *cold.controller_mut() = cold_copy(cold.controller_mut());
            let c = cold.step(&mut |_| {}).expect("cold step");
            let w = runner.step(&mut |_| {}).expect("warm step");
            worst.add(&w, &c);
        }
        worst.print(&format!("{}/{}", case.method_name, case.pose_name));
        all.lambda = all.lambda.max(worst.lambda);
        all.phi = all.phi.max(worst.phi);
        all.theta = all.theta.max(worst.theta);
        all.steps += worst.steps;
    }
    all.print("firmware_cases");

    let model = RobotModel::new(DRAGON_QUAD).expect("model");
    let params = *model.params();
    let mut rng = Lcg(20_261_217);
    for (method, name) in [
        (ControlMethod::Proposed, "random/proposed"),
        (ControlMethod::PaperLiteral, "random/paper_literal"),
        (ControlMethod::Conventional, "random/conventional"),
    ] {
        let mut worst = Worst::default();
        let mut near = Worst::default();
        for _ in 0..50 {
            let mut pose = Worst::default();
            let mut max_theta = 0.0_f64;
            let mut flat = [0.0; 2 * (N - 1)];
            for (k, slot) in flat.iter_mut().enumerate() {
                let j = &params.links[k / 2].joint;
                let lim = if k % 2 == 0 {
                    j.pitch_limits
                } else {
                    j.yaw_limits
                };
                let m = 0.1 * (lim[1] - lim[0]);
                *slot = rng.uniform(lim[0] + m, lim[1] - m);
            }
            let q = JointAngles::from_slice(&flat).expect("q");
            let attitude = rpy_rotation(
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
            );
            let mut controller = FlightController::with_defaults(model, method).expect("ctl");
            controller.allocator_mut().config.warm_start = true;
            let mut estimate = RobotEstimate {
                root_position: Vector3::new(0.01, -0.02, 0.005),
                root_velocity: Vector3::new(0.01, 0.0, -0.01),
                root_attitude: attitude,
                root_angular_velocity: Vector3::new(0.02, -0.01, 0.03),
                q,
                phi: [0.0; N],
                theta: [0.0; N],
            };
            let setpoint = PoseSetpoint {
                attitude,
                ..PoseSetpoint::default()
            };
            for k in 1..=60u64 {
                estimate.root_position.x = 0.01 * ((k % 100) as f64 / 100.0);
                let mut cold = cold_copy(&controller);
                let c = cold.step(&estimate, &setpoint, &[Vector3::zeros(); N], 0.025);
                let w = controller.step(&estimate, &setpoint, &[Vector3::zeros(); N], 0.025);
                match (w, c) {
                    (Ok(w), Ok(c)) => {
                        pose.add(&w.command, &c.command);
                        max_theta = c
                            .command
                            .theta
                            .iter()
                            .fold(max_theta, |m, t| m.max(t.abs()));
                        estimate.phi = w.command.phi;
                        estimate.theta = w.command.theta;
                    }
                    _ => {
                        pose.errors += 1;
                        break;
                    }
                }
            }
            // Poses where some |θ| of the cold start exceeds 1.2 rad lie near the singularity
            // of the spherical map (θ = ±π/2: φ undefined) and are reported apart.
            let set = if max_theta > 1.2 {
                &mut near
            } else {
                &mut worst
            };
            set.lambda = set.lambda.max(pose.lambda);
            set.phi = set.phi.max(pose.phi);
            set.theta = set.theta.max(pose.theta);
            set.steps += pose.steps;
            set.errors += pose.errors;
        }
        worst.print(name);
        near.print(&format!("{name}/near_theta_90deg"));
    }
}
