//! `aerolink sim push-plate-…`: graspless manipulation of the hatch plate of the DRAGON paper
//! (Sec. 5.3, App. E) in the rapier simulator — end-effector feedback (eq. 169–172), the
//! whole-body planner (eq. 173–176) and the reaction-force feed-forward (eq. 177).

use aerolink::scenarios::plate::{run_plate_scenario, PlateOptions, PlateScenario};

use super::grasp_sim::{manipulation_config, manipulation_duration, mcap_logger};
use super::sim_args::SimArgs;
use super::{print_json, CliError};

/// Builds the run options from the shared `aerolink sim` arguments (`--duration`, `--seed`).
pub fn options(args: &SimArgs) -> Result<PlateOptions, CliError> {
    super::sim_args::reject_unused(
        "push-plate-*",
        &[("object-mass", args.object_mass.is_some())],
    )?;
    let mut options = PlateOptions {
        duration: manipulation_duration("push-plate-*", args)?,
        ..PlateOptions::default()
    };
    manipulation_config(args, &mut options.config)?;
    Ok(options)
}

/// Runs one plate scenario (with an MCAP log if `--mcap`) and prints its summary.
pub fn run(scenario: PlateScenario, args: &SimArgs) -> Result<(), CliError> {
    let mut options = options(args)?;
    options.stop_flag = Some(super::stop_flag());
    let model = super::quad_model(args.robot.as_ref())?;
    let mut logger = mcap_logger(args)?;
    let summary = run_plate_scenario(model, scenario, &options, logger.as_mut())
        .map_err(|e| CliError::from_error("simulation failed", e))?;
    if args.json {
        print_json(&summary)?;
    } else {
        outln!(
            "{}: plate moved {:.3} m along n1 (goal {:.3} m), final errors {:.3} m along n1 / {:.3} m planar / {:.3} rad yaw (max {:.3} rad), push force {:.2} N, slipped {}, {}",
            summary.scenario,
            summary.displacement_along_n1,
            aerolink::scenarios::plate::TRAVEL,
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
