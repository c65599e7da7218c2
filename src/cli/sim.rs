//! `aerolink sim …`: the flight scenarios in the rapier simulator with the core's controller.

use std::io::IsTerminal;
use std::path::PathBuf;

use aerolink::scenarios::flight::{run_scenario, Scenario, ScenarioOptions, ScenarioSummary};
use aerolink::scenarios::registry::ScenarioFamily;
use aerolink::scenarios::SCENARIOS;
use aerolink::sim::simulation::{SimObserver, Simulation};
use aerolink::sim::SimError;

use super::sim_args::{
    bounded, duration_arg, faults_arg, reject_unused, ControllerArg, GimbalServoArg, OnOff, SimArgs,
};
use super::{print_json, CliError};
use aerolink::sim::config::{GimbalServoModel, PositionServoConfig};

/// Shows a progress bar on a terminal.
struct Progress {
    bar: indicatif::ProgressBar,
}

impl<const N: usize> SimObserver<N> for Progress {
    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        if sim.steps() % 100 == 0 {
            self.bar.set_position((sim.time() * 1000.0) as u64);
        }
        Ok(())
    }
}

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>, CliError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(CliError::input(format!(
            "--{name}: must be a positive number, got {}",
            super::output::num(x)
        ))),
        other => Ok(other),
    }
}

/// Builds the options of a run from the arguments.
pub fn options(args: &SimArgs, scenario: Scenario) -> Result<ScenarioOptions, CliError> {
    reject_unused(
        "flight",
        &[
            ("rvm", args.rvm.is_some()),
            ("modules", args.modules.is_some()),
            ("segments", args.segments.is_some()),
            ("object-mass", args.object_mass.is_some()),
        ],
    )?;
    let mut options = ScenarioOptions {
        method: args.controller.unwrap_or(ControllerArg::Proposed).into(),
        ..ScenarioOptions::default()
    };
    options.config.seed = args.seed;
    let servo = args.gimbal_servo.unwrap_or(GimbalServoArg::Pd);
    if servo != GimbalServoArg::Pd {
        for (flag, given) in [
            ("servo-kp", args.servo_kp.is_some()),
            ("servo-kd", args.servo_kd.is_some()),
        ] {
            if given {
                return Err(CliError::input(format!(
                    "--{flag}: only with --gimbal-servo pd"
                )));
            }
        }
    }
    if servo != GimbalServoArg::Position && args.servo_delay.is_some() {
        return Err(CliError::input(
            "--servo-delay: only with --gimbal-servo position",
        ));
    }
    options.config.gimbal_servo_model = match servo {
        GimbalServoArg::Pd => GimbalServoModel::Pd,
        GimbalServoArg::SourcePid => GimbalServoModel::source_pid(),
        GimbalServoArg::Position => {
            let mut p = PositionServoConfig::default();
            if let Some(d) = args.servo_delay {
                if !(d.is_finite() && d >= 0.0) {
                    return Err(CliError::input(format!(
                        "--servo-delay: must be a number >= 0, got {d}"
                    )));
                }
                p.command_delay = d;
            }
            GimbalServoModel::Position(p)
        }
    };
    use aerolink::sim::config::{MAX_PHYSICS_DT, MAX_SERVO_KD, MAX_SERVO_KP, MIN_PHYSICS_DT};
    if let Some(kp) = bounded("servo-kp", args.servo_kp, 0.0, MAX_SERVO_KP, "1/s²")? {
        options.config.gimbal_servo.roll_kp = kp;
    }
    if let Some(kd) = bounded("servo-kd", args.servo_kd, 0.0, MAX_SERVO_KD, "1/s")? {
        options.config.gimbal_servo.roll_kd = kd;
    }
    if let Some(dt) = bounded("dt", args.dt, MIN_PHYSICS_DT, MAX_PHYSICS_DT, "s")? {
        options.config.physics_dt = dt;
    }
    if let Some(rate) = positive("rate", args.rate)? {
        if rate * options.config.physics_dt > 1.0 + 1e-9 {
            return Err(CliError::input(format!(
                "--rate: at most 1 / --dt = {} Hz (one control update per physics step), got {rate}",
                1.0 / options.config.physics_dt
            )));
        }
        options.config.control_rate = rate;
    }
    options.duration = duration_arg(args.duration, options.config.physics_dt)?;
    options.allocator.large_thrust_avoidance = args.large_thrust_avoidance;
    options.allocator.singularity_avoidance = true;
    options.faults = faults_arg(args)?;
    // Checked against the quad's rotors here, before any file is touched.
    aerolink::sim::faults::FaultSchedule::new(options.faults.clone(), 4)
        .map_err(|e| CliError::input(format!("--fault {e}")))?;
    options.rotor_monitor = args.rotor_monitor.map(|s| s == OnOff::On);
    options.reconfigure_on_failure = !args.no_reconfigure;
    options.integrator_hold = args.integrator_hold.map(|s| s == OnOff::On);
    options.gimbal_integral = args.gimbal_integral.map(|s| s == OnOff::On);
    // Its range depends on the robot: checked against it in `flight_model`.
    options.roll_inertia = args.roll_inertia;
    let _ = scenario;
    options
        .config
        .validate()
        .map_err(|e| CliError::input(format!("simulator settings: {e}")))?;
    Ok(options)
}

/// The robot of a flight run: `--robot` (default the quad) with `--roll-inertia` applied, which
/// is refused here, naming it, when the robot cannot take it (exit 2).
pub fn flight_model(
    args: &SimArgs,
    options: &ScenarioOptions,
) -> Result<aerolink::core::multilink::RobotModel<4>, CliError> {
    let model = super::quad_model(args.robot.as_ref())?;
    // The run applies it again from the options; this checks it before anything is written.
    options
        .robot_model(model)
        .map_err(|e| CliError::input(format!("--roll-inertia: {e}")))?;
    Ok(model)
}

/// Runs one scenario with an optional MCAP log and a progress bar on a terminal.
pub fn run_one(
    model: aerolink::core::multilink::RobotModel<4>,
    scenario: Scenario,
    options: &ScenarioOptions,
    mcap: Option<&PathBuf>,
    show_progress: bool,
) -> Result<ScenarioSummary, CliError> {
    let duration = options.duration.unwrap_or(scenario.default_duration());
    let mut progress = Progress {
        bar: if show_progress {
            indicatif::ProgressBar::new((duration * 1000.0) as u64)
        } else {
            indicatif::ProgressBar::hidden()
        },
    };
    let mut extra: Vec<&mut dyn SimObserver<4>> = vec![&mut progress];
    let mut logger = match mcap {
        Some(path) => Some(
            aerolink::sim::McapLogger::create(path, aerolink::sim::McapLoggerConfig::default())
                .map_err(|e| CliError::input(format!("--mcap {}: {e}", path.display())))?,
        ),
        None => None,
    };
    if let Some(l) = logger.as_mut() {
        extra.push(l);
    }
    let summary = run_scenario(model, scenario, options, &mut extra)
        .map_err(|e| CliError::from_error("simulation failed", e))?;
    progress.bar.finish_and_clear();
    Ok(summary)
}

/// Runs `aerolink sim`.
pub fn run(args: SimArgs) -> Result<(), CliError> {
    if args.list {
        for s in &SCENARIOS {
            let extra = match s.id.family() {
                ScenarioFamily::Rvm => " (--rvm on|off, --modules X1,X2)",
                _ => "",
            };
            outln!("{:<18} {}{extra}", s.name, s.description);
        }
        return Ok(());
    }
    let Some(name) = args.scenario.as_deref() else {
        let names: Vec<&str> = SCENARIOS.iter().map(|s| s.name).collect();
        return Err(CliError::input(format!(
            "sim: give a scenario ({}) or --list",
            names.join(", ")
        )));
    };
    if let Some(rvm) = aerolink::scenarios::rvm::RvmScenario::from_name(name) {
        return super::rvm_sim::run(rvm, &args);
    }
    if let Some(grasp) = aerolink::scenarios::grasp::GraspScenario::from_name(name) {
        return super::grasp_sim::run(grasp, &args);
    }
    if let Some(plate) = aerolink::scenarios::plate::PlateScenario::from_name(name) {
        return super::plate_sim::run(plate, &args);
    }
    let scenario = Scenario::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = SCENARIOS.iter().map(|s| s.name).collect();
        CliError::input(format!(
            "sim: unknown scenario {name:?}; one of {}",
            names.join(", ")
        ))
    })?;
    let mut options = options(&args, scenario)?;
    let stop = super::stop_flag();
    options.stop_flag = Some(stop);
    let summary = run_one(
        flight_model(&args, &options)?,
        scenario,
        &options,
        args.mcap.as_ref(),
        std::io::stderr().is_terminal(),
    )?;
    if args.json {
        print_json(&summary)?;
    } else if summary.metric_samples == 0 {
        outln!(
            "{} / {}: {}, {} s simulated: shorter than the {} s settle time, no metrics (they start after it)",
            summary.scenario,
            summary.controller,
            summary.outcome,
            summary.sim_time,
            options.settle_time
        );
    } else {
        let j = summary.to_json();
        outln!(
            "{} / {}: RMS e_r {} m, RMS e_R {} rad, gimbal-φ rate RMS {:.4} rad/s, max λ {:.1} N, {}, real-time ×{:.1}",
            summary.scenario,
            summary.controller,
            j["rms_e_r"],
            j["rms_e_R"],
            summary.gimbal_rate_rms,
            summary.max_thrust,
            summary.outcome,
            summary.real_time_factor()
        );
    }
    Ok(())
}
