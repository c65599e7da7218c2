//! `aerolink sim push-plate-…`: graspless manipulation of the hatch plate of the DRAGON paper
//! (Sec. 5.3, App. E) in the rapier simulator — end-effector feedback (eq. 169–172), the
//! whole-body planner (eq. 173–176) and the reaction-force feed-forward (eq. 177).

use aerolink::analysis::model_file::dragon_quad;
use aerolink::sim::plate_scenarios::{run_plate_scenario, PlateOptions, PlateScenario};

use super::sim::{reject_unused, ControllerArg, SimArgs};
use super::{print_json, CliError};

/// The plate scenarios for `--list`: (name, description).
pub fn list() -> Vec<(&'static str, &'static str)> {
    PlateScenario::ALL
        .iter()
        .map(|(_, name, what)| (*name, *what))
        .collect()
}

/// Builds the run options from the shared `aerolink sim` arguments (`--duration`, `--seed`).
pub fn options(args: &SimArgs) -> Result<PlateOptions, CliError> {
    reject_unused(
        "push-plate-*",
        &[
            (
                "controller",
                args.controller
                    .is_some_and(|c| c != ControllerArg::Proposed),
            ),
            ("servo-kp", args.servo_kp.is_some()),
            ("servo-kd", args.servo_kd.is_some()),
            ("rate", args.rate.is_some()),
            ("dt", args.dt.is_some()),
            ("large-thrust-avoidance", args.large_thrust_avoidance),
            ("rvm", args.rvm.is_some()),
            ("modules", args.modules.is_some()),
            ("segments", args.segments.is_some()),
        ],
    )?;
    let mut options = PlateOptions::default();
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError::input(format!(
                "--duration: must be a positive number, got {d}"
            )));
        }
        options.duration = Some(d);
    }
    options.config.seed = args.seed;
    options
        .config
        .validate()
        .map_err(|e| CliError::input(format!("simulator settings: {e}")))?;
    Ok(options)
}

/// Runs one plate scenario (with an MCAP log if `--mcap`) and prints its summary.
pub fn run(scenario: PlateScenario, args: &SimArgs) -> Result<(), CliError> {
    let mut options = options(args)?;
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let handler_flag = stop.clone();
    // Ctrl-C ends the run with outcome "interrupted"; failure to install a handler is not fatal.
    let _ =
        ctrlc::set_handler(move || handler_flag.store(true, std::sync::atomic::Ordering::Relaxed));
    options.stop_flag = Some(stop);
    let model = dragon_quad().map_err(CliError::failure)?;
    let mut logger = match args.mcap.as_ref() {
        Some(path) => Some(
            aerolink::sim::McapLogger::create(path, aerolink::sim::McapLoggerConfig::default())
                .map_err(|e| CliError::input(format!("--mcap {}: {e}", path.display())))?,
        ),
        None => None,
    };
    let summary = run_plate_scenario(model, scenario, &options, logger.as_mut())
        .map_err(|e| CliError::failure(format!("simulation failed: {e}")))?;
    if args.json {
        print_json(&summary.to_json());
    } else {
        outln!(
            "{}: plate moved {:.3} m along n1 (goal {:.3} m), final errors {:.3} m along n1 / {:.3} m planar / {:.3} rad yaw (max {:.3} rad), push force {:.2} N, slipped {}, {}",
            summary.scenario,
            summary.displacement_along_n1,
            aerolink::sim::plate_scenarios::TRAVEL,
            summary.final_position_error,
            summary.final_planar_error,
            summary.final_orientation_error,
            summary.max_orientation_error,
            summary.push_force_mean.unwrap_or(f64::NAN),
            summary.object_slipped,
            summary.outcome
        );
    }
    Ok(())
}
