//! `aerolink sim rvm-…`: the RVM paper's vibration experiments (Sec. V) in the rapier
//! simulator — the flexible bar on the ground arm with the RVMs on or off.

use aerolink::scenarios::rvm::{run_rvm_scenario, RvmOptions, RvmScenario};

use super::sim_args::{reject_unused, RvmSwitch, SimArgs};
use super::{parse_list, print_json, CliError};

/// Builds the run options from the shared `aerolink sim` arguments.
pub fn options(args: &SimArgs) -> Result<RvmOptions, CliError> {
    reject_unused(
        "rvm-*",
        &[
            ("controller", args.controller.is_some()),
            ("object-mass", args.object_mass.is_some()),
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
            ("large-thrust-avoidance", args.large_thrust_avoidance),
            ("robot", args.robot.is_some()),
        ],
    )?;
    let mut options = RvmOptions {
        rvm: args.rvm != Some(RvmSwitch::Off),
        seed: args.seed,
        mcap: args.mcap.clone(),
        ..RvmOptions::default()
    };
    if let Some(text) = args.modules.as_deref() {
        let positions = parse_list("modules", text)?;
        if !(1..=4).contains(&positions.len()) {
            return Err(CliError::input(format!(
                "--modules: give 1 to 4 positions, got {}",
                positions.len()
            )));
        }
        let length = options.spec.bar.length;
        for (i, x) in positions.iter().enumerate() {
            if !(*x > 0.0 && *x <= length) {
                return Err(CliError::input(format!(
                    "--modules: element {i} ({x} m) must be in (0, {length}] m"
                )));
            }
        }
        options.modules = positions;
    }
    use aerolink::sim::config::{MAX_PHYSICS_DT, MIN_PHYSICS_DT};
    if let Some(dt) = super::sim_args::bounded("dt", args.dt, MIN_PHYSICS_DT, MAX_PHYSICS_DT, "s")?
    {
        options.dt = dt;
    }
    options.duration = super::sim_args::duration_arg(args.duration, options.dt)?;
    if let Some(rate) = args.rate {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(CliError::input(format!(
                "--rate: must be > 0 Hz, got {rate}"
            )));
        }
        options.control_rate = rate;
    }
    if let Some(n) = args.segments {
        if !(2..=400).contains(&n) {
            return Err(CliError::input(format!(
                "--segments: must be 2..=400, got {n}"
            )));
        }
        options.segments = n;
    }
    Ok(options)
}

/// Runs one RVM scenario and prints its summary.
pub fn run(scenario: RvmScenario, args: &SimArgs) -> Result<(), CliError> {
    let mut options = options(args)?;
    options.stop_flag = Some(super::stop_flag());
    if let Some(path) = options.mcap.as_ref() {
        // Fail on an unwritable path before the run, naming the argument (the run creates the
        // log itself after its set-up).
        std::fs::File::create(path)
            .map_err(|e| CliError::input(format!("--mcap {}: {e}", path.display())))?;
    }
    let summary = run_rvm_scenario(scenario, &options)
        .map_err(|e| CliError::from_error("simulation failed", e))?;
    if args.json {
        print_json(&summary)?;
    } else {
        let fmt = |v: f64| {
            if v.is_finite() {
                format!("{v:.2} s")
            } else {
                "n/a".to_string()
            }
        };
        outln!(
            "{} (RVM {}, modules {:?} m): settling {}, tip RMS {:.4} m, tip before/after {:.4}/{:.4} m, thrust RMS {:.2} N, real-time ×{:.2}",
            summary.scenario,
            if summary.rvm { "on" } else { "off" },
            summary.modules,
            fmt(summary.settling_time),
            summary.tip_rms,
            summary.tip_deflection_before,
            summary.tip_deflection_after,
            summary.thrust_rms,
            summary.sim_time / summary.wall_time.max(1e-9)
        );
    }
    Ok(())
}
