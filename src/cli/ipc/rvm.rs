//! `aerolink serve rvm-…` and `aerolink watch --rvm`: the RVM bar (an RVM scenario in real
//! time) behind the iceoryx2 services `aerolink/<name>/rvm-setpoint` (`RvmSetpoint` in) and
//! `aerolink/<name>/rvm-state` (`RvmState` out, one per control update).

use std::time::Duration;

use aerolink::core::messages::{RvmGateConfig, RvmState};
use aerolink::ipc::{self, IpcNode, RvmStateSubscriber};
use aerolink::scenarios::rvm::{RvmOptions, RvmScenario, RvmSummary};
use aerolink::scenarios::serve::{rvm_state_to_json, serve_rvm, Pacing, RvmServeConfig};
use serde::Serialize;

use super::{positive, ServeArgs, SetpointCountersOutput};
use crate::cli::CliError;

/// Runs `aerolink serve rvm-…` (the `ServeArgs` of `serve`; the DRAGON-only `--robot` and
/// `--controller` are refused).
pub fn run_serve_rvm(
    scenario: RvmScenario,
    args: &ServeArgs,
    pacing: Pacing,
) -> Result<(), CliError> {
    crate::cli::sim_args::reject_unused(
        "serve rvm-*",
        &[
            ("robot", args.robot.is_some()),
            ("controller", args.controller.is_some()),
        ],
    )?;
    let mut options = RvmOptions {
        seed: args.seed,
        ..RvmOptions::default()
    };
    options.duration = crate::cli::sim_args::duration_arg(args.duration, options.dt)?;
    if let Some(rate) = args.control_rate {
        options.control_rate = positive("control-rate", rate)?;
    }
    let gate = RvmGateConfig {
        max_age: positive("max-age", args.max_age)?,
        timeout: positive("timeout", args.timeout)?,
        // What a module can produce: both rotors at their limit.
        max_thrust: 2.0 * options.rotor.f_max.abs().max(options.rotor.f_min.abs()),
    };
    let wait_for_setpoint = match args.wait_for_setpoint {
        Some(w) => Some(positive("wait-for-setpoint", w)?),
        None => None,
    };
    let config = RvmServeConfig {
        robot: args.name.clone(),
        pacing,
        gate,
        wait_for_setpoint,
        journal: args.journal.clone(),
    };
    let report = serve_rvm(scenario, &options, config, Some(crate::cli::stop_flag()))
        .map_err(|e| CliError::from_error("serve", e))?;
    let output = RvmServeOutput {
        summary: &report.summary,
        robot: &args.name,
        status: report.status.as_str(),
        setpoints: SetpointCountersOutput::from(&report.counters),
    };
    let line = serde_json::to_string(&output)
        .map_err(|e| CliError::failure(format!("JSON output: {e}")))?;
    outln!("{line}");
    Ok(())
}

/// `serve rvm-…`'s last line: the run's summary, the robot's name, the status and the gate's
/// counters.
#[derive(Serialize)]
struct RvmServeOutput<'a> {
    #[serde(flatten)]
    summary: &'a RvmSummary,
    robot: &'a str,
    status: &'static str,
    setpoints: SetpointCountersOutput,
}

/// The next `RvmState` of `state` within 200 ms, as a JSON line.
pub fn next_rvm_line(state: &RvmStateSubscriber) -> Result<Option<String>, CliError> {
    let fail = |e: ipc::IpcError| CliError::from_error("iceoryx2", e);
    Ok(state
        .receive_timeout(Duration::from_millis(200))
        .map_err(fail)?
        .map(|s: RvmState| rvm_state_to_json(&s).to_string()))
}

/// The subscriber of `aerolink watch --rvm`.
pub fn rvm_state_subscriber(node: &IpcNode, name: &str) -> Result<RvmStateSubscriber, CliError> {
    RvmStateSubscriber::new(node, name).map_err(|e| CliError::from_error("iceoryx2", e))
}
