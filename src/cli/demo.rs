//! `aerolink demo`: the README's main job.
//!
//! 1. The hover allocation of the quad DRAGON in its normal form and in the Fig. 6(c) pose (the
//!    square turned into a vertical plane, every link tilted 45°) with the two-stage, the
//!    paper-literal and the conventional method, and the feasibility measures with φ free and
//!    fixed, with and without the singularity avoidance of Sec. 3.6.2.
//! 2. The flight experiments of Sec. 5.2 in the simulator: `transform` and `vertical-rhombus`
//!    with the proposed and the conventional controller, at the default (well-damped) gimbal
//!    servo and at a fast, lightly damped servo inside the region where App. C–D predict that the
//!    conventional method's actuator loop G(s) (eq. 38) is unstable; an MCAP file per run.

use aerolink::analysis::model_file::dragon_quad;
use aerolink::core::control::allocation::{AllocationMethod, AllocationRequest, AllocatorConfig};
use aerolink::core::multilink::feasibility::{f_min, tau_min, tau_min_fixed_phi};
use aerolink::core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink::core::multilink::JointAngles;
use aerolink::scenarios::flight::ScenarioSummary;
use clap::Args;
use serde::Serialize;

use super::dragon::run_allocation;
use super::{print_json, CliError};

/// Arguments of the demo.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Print the results as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Folder for the MCAP files of the simulated runs (each written as NAME.partial.mcap and
    /// renamed to NAME.mcap when its flight ends: an interrupted or failed demo never replaces
    /// an earlier log; SIGINT/SIGTERM stop it with exit code 130/143).
    #[arg(long, default_value = "out")]
    pub out: std::path::PathBuf,
    /// Skip the simulated flights (allocation tables only).
    #[arg(long)]
    pub no_sim: bool,
    /// Simulated duration of each flight \[s\] (default: each scenario's own; > 0, at most 10⁸
    /// physics steps). Checked before anything is computed or written.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
}

/// The fast, lightly damped gimbal servo of the demo's "inside the region" runs
/// (k_φ,p [1/s²], k_φ,d [1/s]): ω_n = 50 rad/s, ζ = 0.05.
pub const FAST_SERVO: (f64, f64) = (2500.0, 5.0);

/// One allocation of the demo's hover table (DRAGON (45)–(60), (77)–(81)).
#[derive(Serialize)]
struct DemoAllocation {
    method: &'static str,
    lambda: Vec<f64>,
    lambda_norm: f64,
    phi: Vec<f64>,
    theta: Vec<f64>,
    residual: f64,
    status: &'static str,
    iterations: usize,
    f_min: f64,
    tau_min: f64,
    tau_min_fixed_phi: f64,
    singularity_avoidance: bool,
}

/// One pose of the demo's hover table.
#[derive(Serialize)]
struct DemoPose {
    pose: &'static str,
    joints: Vec<f64>,
    allocations: Vec<DemoAllocation>,
}

/// One simulated flight of the demo: the scenario's summary, the servo and the MCAP file.
#[derive(Serialize)]
struct DemoFlight {
    #[serde(flatten)]
    summary: ScenarioSummary,
    servo: String,
    mcap: String,
}

/// `demo --json`.
#[derive(Serialize)]
struct DemoOutput<'a> {
    hover: &'a [DemoPose],
    flights: &'a [DemoFlight],
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:7.3}")).collect();
    format!("[{}]", items.join(","))
}

/// Runs the demo. Every option is checked first; each flight's MCAP log is written as
/// `NAME.partial.mcap` in `--out` and renamed to `NAME.mcap` when the flight ends, so a run
/// that fails or is interrupted never replaces an earlier log (an interrupted flight's partial
/// log is kept, readable, under its `.partial.mcap` name).
pub fn run(args: DemoArgs) -> Result<(), CliError> {
    let physics_dt = aerolink::sim::SimConfig::default().physics_dt;
    let duration = super::sim_args::duration_arg(args.duration, physics_dt)?;
    if !args.no_sim && args.out.exists() && !args.out.is_dir() {
        return Err(CliError::input(format!(
            "--out {}: not a folder",
            args.out.display()
        )));
    }
    let model = dragon_quad().map_err(|e| CliError::failure(e.to_string()))?;
    let q = JointAngles::from_slice(&NORMAL_FORM).map_err(|e| CliError::failure(e.to_string()))?;
    let poses = [
        ("normal form (level)", nalgebra::Matrix3::identity()),
        ("Fig. 6(c) vertical rhombus", fig6c_attitude()),
    ];
    let mut results = Vec::new();
    for (name, attitude) in poses {
        let request = AllocationRequest::wrench(model.gravity_wrench(&attitude));
        let mut rows = Vec::new();
        for (label, method, avoid) in [
            ("two-stage", AllocationMethod::TwoStage, true),
            (
                "two-stage, no singularity avoidance",
                AllocationMethod::TwoStage,
                false,
            ),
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
            rows.push(DemoAllocation {
                method: label,
                lambda: command.lambda.to_vec(),
                lambda_norm: norm,
                phi: command.phi.to_vec(),
                theta: command.theta.to_vec(),
                residual: report.residual,
                status: report.status.as_str(),
                iterations: report.iterations,
                f_min: f_min(&kin),
                tau_min: tau_min(&kin),
                tau_min_fixed_phi: tau_min_fixed_phi(&kin),
                singularity_avoidance: report.singularity_avoidance,
            });
        }
        results.push(DemoPose {
            pose: name,
            joints: NORMAL_FORM.to_vec(),
            allocations: rows,
        });
    }
    let flights = if args.no_sim {
        Vec::new()
    } else {
        flights(&args, duration)?
    };
    if args.json {
        print_json(&DemoOutput {
            hover: &results,
            flights: &flights,
        })?;
        return Ok(());
    }
    outln!(
        "aerolink demo: hover allocation of the quad DRAGON (7.355 kg, models/dragon_quad.toml)"
    );
    outln!("joints q = [0, π/2, 0, π/2, 0, π/2]; τ_min in N m per N of thrust (eq. 8–10, 78)\n");
    for pose in &results {
        outln!("== {} ==", pose.pose);
        for row in &pose.allocations {
            outln!(
                "  {:<36} status {:<22} ‖λ‖ {:7.3} N  residual {:.1e}",
                row.method,
                row.status,
                row.lambda_norm,
                row.residual,
            );
            outln!(
                "      λ {}  φ {}  θ {}",
                fmt_list(&row.lambda),
                fmt_list(&row.phi),
                fmt_list(&row.theta)
            );
            outln!(
                "      f_min {:.3}  τ_min {:.3}  τ'_min (φ fixed) {:.3}",
                row.f_min,
                row.tau_min,
                row.tau_min_fixed_phi,
            );
        }
        outln!();
    }
    if !flights.is_empty() {
        outln!("== simulated flights (rapier3d, 1 ms physics, 40 Hz control, sensor noise) ==");
        outln!(
            "  {:<17} {:<12} {:<22} {:>27} {:>27} {:>9} {:>7}  outcome",
            "scenario",
            "controller",
            "gimbal servo",
            "RMS e_r [m]",
            "RMS e_R [rad]",
            "φ̇ RMS",
            "max λ"
        );
        for f in &flights {
            let fmt3 = |v: &[f64; 3]| {
                let a: Vec<String> = v.iter().map(|x| format!("{x:.3}")).collect();
                format!("[{}]", a.join(","))
            };
            let s = &f.summary;
            // No metrics for a flight shorter than the settle time (they start after it).
            let window = |text: String| {
                if s.metric_samples > 0 {
                    text
                } else {
                    "n/a".to_string()
                }
            };
            outln!(
                "  {:<17} {:<12} {:<22} {:>27} {:>27} {:>9} {:>7}  {}",
                s.scenario,
                s.controller,
                f.servo,
                window(fmt3(&s.rms_e_r)),
                window(fmt3(&s.rms_e_rot)),
                window(format!("{:.3}", s.gimbal_rate_rms)),
                window(format!("{:.1}", s.max_thrust)),
                s.outcome,
            );
        }
        outln!("\n  MCAP logs (open in Foxglove): {}", args.out.display());
    }
    Ok(())
}

/// The simulated flights of the demo, each `duration` long (`None`: the scenario's own); stops
/// after a flight interrupted by SIGINT / SIGTERM.
fn flights(args: &DemoArgs, duration: Option<f64>) -> Result<Vec<DemoFlight>, CliError> {
    use aerolink::core::control::ControlMethod;
    use aerolink::scenarios::flight::{method_name, Scenario, ScenarioOptions};
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::input(format!(
            "--out {}: cannot create the folder: {e}",
            args.out.display()
        ))
    })?;
    let stop = super::stop_flag();
    let mut rows = Vec::new();
    let runs = [
        (Scenario::Transform, None),
        (Scenario::VerticalRhombus, None),
        (Scenario::VerticalRhombus, Some(FAST_SERVO)),
    ];
    'runs: for (scenario, servo) in runs {
        for method in [ControlMethod::Proposed, ControlMethod::Conventional] {
            let mut options = ScenarioOptions {
                method,
                duration,
                stop_flag: Some(stop.clone()),
                ..ScenarioOptions::default()
            };
            let servo_name = match servo {
                Some((kp, kd)) => {
                    options.config.gimbal_servo.roll_kp = kp;
                    options.config.gimbal_servo.roll_kd = kd;
                    format!("fast kp {kp} kd {kd}")
                }
                None => format!(
                    "default kp {} kd {}",
                    options.config.gimbal_servo.roll_kp, options.config.gimbal_servo.roll_kd
                ),
            };
            let stem = format!(
                "{}-{}{}",
                scenario.name(),
                method_name(method),
                if servo.is_some() { "-fast-servo" } else { "" }
            );
            let file = args.out.join(format!("{stem}.mcap"));
            let partial = args.out.join(format!("{stem}.partial.mcap"));
            let summary = match super::sim::run_one(
                super::quad_model(None)?,
                scenario,
                &options,
                Some(&partial),
                false,
            ) {
                Ok(summary) => summary,
                Err(e) => {
                    let _ = std::fs::remove_file(&partial);
                    return Err(e);
                }
            };
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                errln!(
                    "demo: interrupted; the partial log of {stem} is {} (the earlier {}, if any, is kept)",
                    partial.display(),
                    file.display()
                );
                break 'runs;
            }
            std::fs::rename(&partial, &file).map_err(|e| {
                CliError::failure(format!(
                    "--out: cannot rename {} to {}: {e}",
                    partial.display(),
                    file.display()
                ))
            })?;
            rows.push(DemoFlight {
                summary,
                servo: servo_name,
                mcap: file.display().to_string(),
            });
        }
    }
    Ok(rows)
}
