//! What an allocation that fits the conventional budget would command
//! (docs/src/firmware.md, "What the goals leave for the allocation"): the closed form of
//! DRAGON (50) / (65) alone, with no Gauss–Newton correction of the CoG's and rotors' motion
//! with φ, θ. Every step of the firmware's default cases ([`aerolink_m7::CASES`] without the
//! warm start, 120 steps each) is computed twice from the same controller state: as
//! configured (iterated to ‖ε‖ ≤ 1e-6 and KKT ≤ 1e-6) and with the iteration cap at one (the
//! closed form, then only its residual measured). Printed per case: the largest wrench residual
//! ‖w − Q(θ, φ) λ‖ of the closed form in each stage [N, N m mixed] and the largest |Δλ| [N],
//! |Δφ|, |Δθ| [rad] of its command from the converged one.
//!
//! Usage (host): `cargo run --release --example closed_form_only --target x86_64-unknown-linux-gnu`
//! (from `firmware/m7`).
use std::process::ExitCode;

use aerolink_core::control::allocation::Command;
use aerolink_m7::{Runner, CASES, N, TIMED_STEPS, WARMUP_STEPS};

fn largest_gap(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b.iter())
        .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
}

#[derive(Default)]
struct Worst {
    stage1_residual: f64,
    stage2_residual: f64,
    converged_residual: f64,
    lambda: f64,
    phi: f64,
    theta: f64,
}

impl Worst {
    fn add_command(&mut self, a: &Command<N>, b: &Command<N>) {
        self.lambda = self.lambda.max(largest_gap(&a.lambda, &b.lambda));
        self.phi = self.phi.max(largest_gap(&a.phi, &b.phi));
        self.theta = self.theta.max(largest_gap(&a.theta, &b.theta));
    }
}

fn main() -> ExitCode {
    let mut failed = false;
    for case in CASES.iter().filter(|c| !c.warm_start) {
        let name = format!("{}/{}", case.method_name, case.pose_name);
        let Ok(mut runner) = Runner::new(case) else {
            eprintln!("{name}: could not build the controller");
            failed = true;
            continue;
        };
        let mut worst = Worst::default();
        for k in 1..=WARMUP_STEPS + TIMED_STEPS {
            let mut closed_form = runner;
            closed_form
                .controller_mut()
                .allocator_mut()
                .config
                .solve
                .max_iterations = 1;
            let (Ok(c), Ok(r)) = (
                closed_form.step_output(&mut |_| {}),
                runner.step_output(&mut |_| {}),
            ) else {
                eprintln!("{name} step {k}: a step failed");
                failed = true;
                break;
            };
            worst.stage1_residual = worst.stage1_residual.max(c.report.stage1.residual);
            worst.stage2_residual = worst.stage2_residual.max(c.report.stage2.residual);
            worst.converged_residual = worst.converged_residual.max(r.report.residual);
            worst.add_command(&c.command, &r.command);
        }
        println!(
            "{{\"case\":\"{name}\",\"steps\":{},\"closed_form_residual_max\":{{\"stage1\":{:.3e},\"stage2\":{:.3e}}},\"converged_residual_max\":{:.3e},\"max_abs_d_lambda\":{:.3e},\"max_abs_d_phi\":{:.3e},\"max_abs_d_theta\":{:.3e}}}",
            WARMUP_STEPS + TIMED_STEPS,
            worst.stage1_residual,
            worst.stage2_residual,
            worst.converged_residual,
            worst.lambda,
            worst.phi,
            worst.theta
        );
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
