//! `aerolink sim grasp-…`: the grasping scenarios of the DRAGON paper (Sec. 5.4.2) in the
//! rapier simulator — hand-over, thrust grasp, Alg. 2, transport.

use aerolink::scenarios::grasp::{
    run_grasp_scenario, valid_object_mass, GraspOptions, GraspScenario, MAX_OBJECT_MASS,
};

use aerolink::sim::{McapLogger, McapLoggerConfig, SimConfig};

use super::sim_args::{reject_unused, ControllerArg, SimArgs};
use super::{print_json, CliError};

/// Checks the shared `aerolink sim` arguments of a manipulation run (grasp or plate scenarios,
/// named `family` in errors): only `--duration`, `--seed`, `--mcap` and `--json` apply (and
/// `--object-mass` to the grasp scenarios, checked by their callers).
/// Returns the duration if given.
pub fn manipulation_duration(family: &str, args: &SimArgs) -> Result<Option<f64>, CliError> {
    reject_unused(
        family,
        &[
            (
                "controller",
                args.controller
                    .is_some_and(|c| c != ControllerArg::Proposed),
            ),
            ("fault", !args.fault.is_empty()),
            ("rotor-monitor", args.rotor_monitor.is_some()),
            ("no-reconfigure", args.no_reconfigure),
            ("integrator-hold", args.integrator_hold.is_some()),
            ("gimbal-integral", args.gimbal_integral.is_some()),
            ("servo-kp", args.servo_kp.is_some()),
            ("servo-kd", args.servo_kd.is_some()),
            ("gimbal-servo", args.gimbal_servo.is_some()),
            ("servo-delay", args.servo_delay.is_some()),
            ("roll-inertia", args.roll_inertia.is_some()),
            ("rate", args.rate.is_some()),
            ("dt", args.dt.is_some()),
            ("large-thrust-avoidance", args.large_thrust_avoidance),
            ("rvm", args.rvm.is_some()),
            ("modules", args.modules.is_some()),
            ("segments", args.segments.is_some()),
        ],
    )?;
    super::sim_args::duration_arg(args.duration, SimConfig::default().physics_dt)
}

/// Sets the seed and checks the simulator settings of a manipulation run.
pub fn manipulation_config(args: &SimArgs, config: &mut SimConfig) -> Result<(), CliError> {
    config.seed = args.seed;
    config
        .validate()
        .map_err(|e| CliError::input(format!("simulator settings: {e}")))
}

/// The MCAP logger of `--mcap`, if given.
pub fn mcap_logger(args: &SimArgs) -> Result<Option<McapLogger>, CliError> {
    args.mcap
        .as_ref()
        .map(|path| {
            McapLogger::create(path, McapLoggerConfig::default())
                .map_err(|e| CliError::input(format!("--mcap {}: {e}", path.display())))
        })
        .transpose()
}

/// Builds the run options from the shared `aerolink sim` arguments (`--duration`, `--seed`;
/// `--joint-torque-only` is not a flag: the comparison lives in the tests and README).
pub fn options(args: &SimArgs) -> Result<GraspOptions, CliError> {
    if let Some(m) = args.object_mass {
        if !valid_object_mass(m) {
            return Err(CliError::input(format!(
                "--object-mass: must be a mass in (0, {MAX_OBJECT_MASS}] kg, got {}",
                super::output::num(m)
            )));
        }
    }
    let mut options = GraspOptions {
        duration: manipulation_duration("grasp-*", args)?,
        object_mass: args.object_mass,
        ..GraspOptions::default()
    };
    manipulation_config(args, &mut options.config)?;
    Ok(options)
}

/// Runs one grasp scenario (with an MCAP log if `--mcap`) and prints its summary.
pub fn run(scenario: GraspScenario, args: &SimArgs) -> Result<(), CliError> {
    let mut options = options(args)?;
    options.stop_flag = Some(super::stop_flag());
    let model = super::quad_model(args.robot.as_ref())?;
    let mut logger = mcap_logger(args)?;
    let summary = run_grasp_scenario(model, scenario, &options, logger.as_mut())
        .map_err(|e| CliError::from_error("simulation failed", e))?;
    if args.json {
        print_json(&summary)?;
    } else {
        outln!(
            "{}: mass estimate {:.3} kg (true {:.2}), recovery {:.2} s, yaw joint torques {:.2?} N m, contact forces {:.1?} N, slipped {}, final errors {:.3} m / {:.3} rad, {}",
            summary.scenario,
            summary.mass_estimate,
            summary.object_mass,
            summary.recovery_time,
            summary.joint_torque_mean,
            summary.contact_force_mean,
            summary.object_slipped,
            summary.final_position_error,
            summary.final_orientation_error,
            summary.outcome
        );
    }
    Ok(())
}
