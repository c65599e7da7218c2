//! `aerolink demo`: the README's main job.
//!
//! Prints, for the quad DRAGON in its normal form and in the Fig. 6(c) pose (the square turned
//! into a vertical plane, every link tilted 45°), the hover allocation of the two-stage method
//! and of the conventional method, and the feasibility measures with φ free and fixed, with and
//! without the singularity avoidance of Sec. 3.6.2.

use aerolink::analysis::model_file::dragon_quad;
use aerolink::core::control::allocation::{AllocationRequest, AllocatorConfig, AllocationMethod};
use aerolink::core::multilink::feasibility::{f_min, tau_min, tau_min_fixed_phi};
use aerolink::core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink::core::multilink::JointAngles;
use clap::Args;
use serde_json::{json, Value};

use super::dragon::{gravity_wrench, run_allocation};
use super::{print_json, CliError};

/// Arguments of the demo.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Print the results as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:7.3}")).collect();
    format!("[{}]", items.join(","))
}

/// Runs the demo.
pub fn run(args: DemoArgs) -> Result<(), CliError> {
    let model = dragon_quad().map_err(CliError::failure)?;
    let q = JointAngles::from_slice(&NORMAL_FORM).map_err(|e| CliError::failure(e.to_string()))?;
    let poses = [
        ("normal form (level)", nalgebra::Matrix3::identity()),
        ("Fig. 6(c) vertical rhombus", fig6c_attitude()),
    ];
    let mut results = Vec::new();
    for (name, attitude) in poses {
        let request = AllocationRequest::wrench(gravity_wrench(&model, &attitude));
        let mut rows = Vec::new();
        for (label, method, avoid) in [
            ("two-stage", AllocationMethod::TwoStage, true),
            ("two-stage, no singularity avoidance", AllocationMethod::TwoStage, false),
            ("paper-literal", AllocationMethod::Paper, true),
            ("conventional", AllocationMethod::Conventional, false),
        ] {
            let config = AllocatorConfig {
                method,
                singularity_avoidance: avoid,
                ..AllocatorConfig::default()
            };
            let (command, report, kin) = run_allocation(&model, &q, &request, config)?;
            let norm = command.lambda.iter().map(|l| l * l).sum::<f64>().sqrt();
            rows.push(json!({
                "method": label,
                "lambda": command.lambda.to_vec(),
                "lambda_norm": norm,
                "phi": command.phi.to_vec(),
                "theta": command.theta.to_vec(),
                "residual": report.residual,
                "status": report.status.as_str(),
                "iterations": report.iterations,
                "f_min": f_min(&kin),
                "tau_min": tau_min(&kin),
                "tau_min_fixed_phi": tau_min_fixed_phi(&kin),
                "singularity_avoidance": report.singularity_avoidance,
            }));
        }
        results.push(json!({ "pose": name, "joints": NORMAL_FORM.to_vec(), "allocations": rows }));
    }
    let out = Value::Array(results);
    if args.json {
        print_json(&out);
        return Ok(());
    }
    println!("aerolink demo: hover allocation of the quad DRAGON (7.355 kg, models/dragon_quad.toml)");
    println!("joints q = [0, π/2, 0, π/2, 0, π/2]; τ_min in N m per N of thrust (eq. 8–10, 78)\n");
    for pose in out.as_array().into_iter().flatten() {
        println!("== {} ==", pose["pose"].as_str().unwrap_or(""));
        for row in pose["allocations"].as_array().into_iter().flatten() {
            let list = |k: &str| -> Vec<f64> {
                row[k]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default()
            };
            println!(
                "  {:<36} status {:<22} ‖λ‖ {:7.3} N  residual {:.1e}",
                row["method"].as_str().unwrap_or(""),
                row["status"].as_str().unwrap_or(""),
                row["lambda_norm"].as_f64().unwrap_or(f64::NAN),
                row["residual"].as_f64().unwrap_or(f64::NAN),
            );
            println!("      λ {}  φ {}  θ {}", fmt_list(&list("lambda")), fmt_list(&list("phi")), fmt_list(&list("theta")));
            println!(
                "      f_min {:.3}  τ_min {:.3}  τ'_min (φ fixed) {:.3}",
                row["f_min"].as_f64().unwrap_or(f64::NAN),
                row["tau_min"].as_f64().unwrap_or(f64::NAN),
                row["tau_min_fixed_phi"].as_f64().unwrap_or(f64::NAN),
            );
        }
        println!();
    }
    Ok(())
}
