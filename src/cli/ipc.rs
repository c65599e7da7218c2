//! `aerolink serve | send | watch`: a simulated robot and its controller behind iceoryx2
//! services, a setpoint publisher and a state monitor, each its own process.
//!
//! Services of robot `R`: `aerolink/R/setpoint` (setpoints in) and `aerolink/R/state` (state
//! out, one sample per control period), see `aerolink_ipc`; for `serve rvm-…` (module `rvm`)
//! `aerolink/R/rvm-setpoint` and `aerolink/R/rvm-state`.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use aerolink::core::messages::GateConfig;
use aerolink::core::messages::{MessageHeader, MessageKind, PoseSetpointMsg, StateSample};
use aerolink::core::multilink::JointAngles;
use aerolink::ipc::{self, monotonic_ns, Delivery, IpcNode, SetpointPublisher, StateSubscriber};
use aerolink::scenarios::flight::ScenarioSummary;
use aerolink::scenarios::flight::{Scenario, ScenarioOptions};
use aerolink::scenarios::serve::{self, state_to_json, Pacing, ServeConfig};
use clap::Args;
use serde::Serialize;

use super::sim_args::ControllerArg;
use super::{parse_list, CliError};

mod rvm;

/// Default robot name of the services.
const DEFAULT_ROBOT: &str = "dragon";

fn quiet_iceoryx() {
    ipc::quiet_logs();
}

fn robot_name(name: &str) -> Result<(), CliError> {
    ipc::check_robot_name(name).map_err(|e| CliError::input(format!("--name: {e}")))
}

fn positive(arg: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "--{arg}: must be a positive number, got {v}"
        )))
    }
}

/// `v` seconds as a `Duration` for `--arg`: finite, ≥ 0 (> 0 unless `allow_zero`) and
/// representable (`Duration::from_secs_f64` panics on about 1.8e19 s and more).
fn seconds(arg: &str, v: f64, allow_zero: bool) -> Result<Duration, CliError> {
    let ok = v.is_finite() && (v > 0.0 || (allow_zero && v == 0.0));
    let bound = if allow_zero { "≥ 0" } else { "> 0" };
    ok.then(|| Duration::try_from_secs_f64(v).ok())
        .flatten()
        .ok_or_else(|| CliError::input(format!("--{arg}: must be a number {bound} [s], got {v}")))
}

/// `aerolink serve`.
#[derive(Debug, Args)]
#[command(
    after_help = "Run a simulated robot (rapier3d) with the core's controller. At the start of \
every control period (no wake-up per setpoint: serve polls) the setpoints that arrived on the \
iceoryx2 service aerolink/<name>/setpoint go through the gate \
(rejected and counted if they fail validation, are older than --max-age or do not advance the \
sequence number); the last accepted one is tracked. If no setpoint is accepted for --timeout \
seconds, the robot holds the last valid pose (hover) and the state says `hover_timeout`. A \
StateSample is published on aerolink/<name>/state after every control update. Before the first \
setpoint the scenario's own hover pose is held. One server per robot name: a second `serve` \
of a name in use exits 2. Ctrl-C / SIGTERM end the run (exit 130 / 143).\n\n\
RVM bar: `serve rvm-disturbance|rvm-arm-motion|rvm-sag` runs that RVM scenario (the flexible \
bar with two modules at 1.15 and 1.95 m) behind aerolink/<name>/rvm-setpoint (RvmSetpoint: \
thrust feed-forward per module [N], modal targets, gain scale in [0, 1]) and \
aerolink/<name>/rvm-state (RvmState after every control update, `watch --rvm`). Setpoints \
pass the same gate (plus: module count of the bar, at most its 2 modes, |feed-forward| at most \
what a module produces, 24 N) and replace the scenario's feed-forward and scale its LQR; \
after --timeout without one the last feed-forward is kept with the full LQR. --robot and \
--controller do not apply; --control-rate defaults to 100 Hz.\n\nExample:\n  aerolink serve hover --name r1 \
--realtime &\n  aerolink send --name r1 --position 0,0,1.2\n  aerolink watch --name r1 --count 5\n  \
aerolink serve rvm-disturbance --name bar --realtime &\n  aerolink watch --name bar --rvm --count 5"
)]
pub struct ServeArgs {
    /// Scenario: hover, transform, vertical-rhombus, disturbance, rotor-failure,
    /// rotor-failure-transform, rotor-failure-rhombus (DRAGON), or rvm-disturbance,
    /// rvm-arm-motion, rvm-sag (the RVM bar).
    pub scenario: String,
    /// Robot name of the services (letters, digits, '-', '_').
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub name: String,
    /// Pace the simulation at real time (1 simulated second per wall second).
    #[arg(long, conflicts_with = "rate")]
    pub realtime: bool,
    /// Pace the simulation at X simulated seconds per wall second, in [0.001, 1e6] (default: as
    /// fast as it runs).
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub rate: Option<f64>,
    /// Simulated duration \[s\] (default: the scenario's; > 0, at most 1e8 physics steps).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Hold the last valid pose when no setpoint was accepted for this long [s, wall clock].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub timeout: f64,
    /// Reject setpoints older than this at receipt [s, monotonic clock].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub max_age: f64,
    /// Before starting the simulation, wait up to this long \[s\] for a first valid setpoint
    /// (publishing `waiting` states meanwhile).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub wait_for_setpoint: Option<f64>,
    /// Write one JSON line per received setpoint (sequence, decision, reason) to FILE.
    #[arg(long, value_name = "FILE")]
    pub journal: Option<std::path::PathBuf>,
    /// The robot, a 4-link TOML or URDF file (default the built-in quad).
    #[arg(long, value_name = "FILE")]
    pub robot: Option<std::path::PathBuf>,
    /// Controller (DRAGON scenarios; default proposed).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub seed: u64,
    /// Control rate \[Hz\] (default 40; RVM bar 100).
    #[arg(long, allow_hyphen_values = true)]
    pub control_rate: Option<f64>,
}

/// Runs `aerolink serve`.
pub fn run_serve(args: ServeArgs) -> Result<(), CliError> {
    quiet_iceoryx();
    robot_name(&args.name)?;
    let pacing = match (args.realtime, args.rate) {
        (true, _) => Pacing::RealTimeFactor(1.0),
        (false, Some(x)) => Pacing::RealTimeFactor(
            super::sim_args::bounded("rate", Some(x), 1e-3, 1e6, "simulated s per wall s")?
                .unwrap_or(1.0),
        ),
        (false, None) => Pacing::Unpaced,
    };
    if let Some(rvm) = aerolink::scenarios::rvm::RvmScenario::from_name(&args.scenario) {
        return rvm::run_serve_rvm(rvm, &args, pacing);
    }
    let scenario = Scenario::from_name(&args.scenario).ok_or_else(|| {
        CliError::input(format!(
            "serve: unknown scenario {:?}; one of hover, transform, vertical-rhombus, disturbance, rvm-disturbance, rvm-arm-motion, rvm-sag",
            args.scenario
        ))
    })?;
    // The options of `aerolink sim` (singularity avoidance on), so both fly alike.
    let mut options = ScenarioOptions {
        method: args.controller.unwrap_or(ControllerArg::Proposed).into(),
        ..ScenarioOptions::default()
    };
    options.duration = super::sim_args::duration_arg(args.duration, options.config.physics_dt)?;
    options.config.seed = args.seed;
    if let Some(rate) = args.control_rate {
        options.config.control_rate = positive("control-rate", rate)?;
    }
    options.allocator.singularity_avoidance = true;
    options
        .config
        .validate()
        .map_err(|e| CliError::input(format!("simulator settings: {e}")))?;
    let gate = GateConfig {
        max_age: positive("max-age", args.max_age)?,
        timeout: positive("timeout", args.timeout)?,
        ..GateConfig::default()
    };
    let wait_for_setpoint = match args.wait_for_setpoint {
        Some(w) => Some(positive("wait-for-setpoint", w)?),
        None => None,
    };
    let config = ServeConfig {
        robot: args.name.clone(),
        pacing,
        gate,
        wait_for_setpoint,
        journal: args.journal.clone(),
    };
    let model = super::quad_model(args.robot.as_ref())?;
    let stop = super::stop_flag();
    let report = serve::serve(model, scenario, &options, config, Some(stop))
        .map_err(|e| CliError::from_error("serve", e))?;
    let output = ServeOutput {
        summary: &report.summary,
        robot: &args.name,
        status: report.status.as_str(),
        setpoints: SetpointCountersOutput::from(&report.counters),
    };
    outln!("{}", json_line(&output)?);
    Ok(())
}

/// `aerolink send`.
#[derive(Debug, Args)]
#[command(
    after_help = "Publish a setpoint (CoG position, yaw, optional velocity and joint targets) on \
the iceoryx2 service aerolink/<name>/setpoint. Waits (up to --wait seconds) for a subscriber, \
publishes, then reads aerolink/<name>/state until the robot reports the setpoint accepted or \
rejected, and prints one JSON line. Exit code 0 = accepted, 1 = rejected or no answer, 2 = bad \
input. With --repeat it streams setpoints every --interval seconds (--repeat 0: until killed).\n\n\
Example:\n  aerolink send --name r1 --position 0.2,0,1.1 --yaw 0.3 \
--joints 0,1.5708,0,1.5708,0,1.5708"
)]
pub struct SendArgs {
    /// Robot name of the services.
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub name: String,
    /// Desired CoG position x,y,z in the world frame \[m\].
    #[arg(long, allow_hyphen_values = true)]
    pub position: String,
    /// Desired yaw of the CoG frame about world z \[rad\] (roll = pitch = 0).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw: f64,
    /// Desired CoG velocity x,y,z [m/s].
    #[arg(long, allow_hyphen_values = true)]
    pub velocity: Option<String>,
    /// Joint targets pitch_1,yaw_1,…,pitch_3,yaw_3 \[rad\] (6 values for the quad), checked
    /// against the joint limits of --robot before sending.
    #[arg(long, allow_hyphen_values = true)]
    pub joints: Option<String>,
    /// The robot whose joint limits --joints must respect, a 4-link TOML or URDF file (default
    /// the built-in quad; the served robot refuses targets beyond its own limits anyway).
    #[arg(long, value_name = "FILE")]
    pub robot: Option<std::path::PathBuf>,
    /// Sequence number (default: the monotonic clock in ns, which always increases).
    #[arg(long, allow_hyphen_values = true)]
    pub seq: Option<u64>,
    /// Stamp the setpoint this many seconds in the past (to try the max-age rule) \[s\].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub age: f64,
    /// Number of setpoints to send (0 = until killed).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub repeat: u64,
    /// Interval between repeated setpoints \[s\].
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    pub interval: f64,
    /// Seconds to wait for the robot (subscriber, then verdict); 0 = send without waiting.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub wait: f64,
}

/// Builds the setpoint message of `aerolink send` (without header).
fn setpoint_message(args: &SendArgs) -> Result<PoseSetpointMsg, CliError> {
    let p = parse_list("position", &args.position)?;
    let [x, y, z] = p[..] else {
        return Err(CliError::input(format!(
            "--position: expected 3 values x,y,z, got {}",
            p.len()
        )));
    };
    if !args.yaw.is_finite() {
        return Err(CliError::input("--yaw: not a finite number"));
    }
    let mut msg = PoseSetpointMsg {
        link_count: 4,
        position: [x, y, z],
        attitude: [(args.yaw / 2.0).cos(), 0.0, 0.0, (args.yaw / 2.0).sin()],
        ..PoseSetpointMsg::default()
    };
    if let Some(v) = &args.velocity {
        let v = parse_list("velocity", v)?;
        let [a, b, c] = v[..] else {
            return Err(CliError::input(format!(
                "--velocity: expected 3 values, got {}",
                v.len()
            )));
        };
        msg.velocity = [a, b, c];
    }
    if let Some(j) = &args.joints {
        let q = JointAngles::<4>::from_slice(&parse_list("joints", j)?)
            .map_err(|e| CliError::input(format!("--joints: {e}")))?;
        let model = super::quad_model(args.robot.as_ref())?;
        q.check_limits(model.params())
            .map_err(|e| CliError::input(format!("--joints: {e}")))?;
        msg.set_joint_targets(&q)
            .map_err(|e| CliError::input(format!("--joints: {e}")))?;
    }
    msg.validate()
        .map_err(|e| CliError::input(format!("setpoint rejected before sending: {e}")))?;
    Ok(msg)
}

/// Runs `aerolink send`.
pub fn run_send(args: SendArgs) -> Result<(), CliError> {
    quiet_iceoryx();
    robot_name(&args.name)?;
    let template = setpoint_message(&args)?;
    let wait = seconds("wait", args.wait, true)?;
    let interval = seconds("interval", args.interval, true)?;
    if !(args.age.is_finite() && args.age >= 0.0) {
        return Err(CliError::input("--age: must be ≥ 0"));
    }
    let fail = |e: ipc::IpcError| CliError::from_error("iceoryx2", e);
    let node = IpcNode::new("send").map_err(fail)?;
    let state = StateSubscriber::new(&node, &args.name).map_err(fail)?;
    let publisher = SetpointPublisher::new(&node, &args.name, Delivery::Latest).map_err(fail)?;
    if args.wait > 0.0 {
        let start = Instant::now();
        while publisher.subscribers() == 0 {
            if start.elapsed() > wait {
                return Err(CliError::failure(format!(
                    "send: no robot subscribed to aerolink/{}/setpoint within {} s (is `aerolink serve --name {}` running?)",
                    args.name, args.wait, args.name
                )));
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    let mut sent = 0u64;
    let mut last_seq = 0u64;
    while args.repeat == 0 || sent < args.repeat {
        if sent > 0 {
            std::thread::sleep(interval);
        }
        let now = monotonic_ns();
        let seq = match args.seq {
            Some(s) => s.saturating_add(sent),
            None => now,
        };
        let mut msg = template;
        msg.header = MessageHeader::new(
            MessageKind::PoseSetpoint,
            seq,
            now.saturating_sub((args.age * 1e9) as u64),
        );
        publisher.publish(&msg).map_err(fail)?;
        last_seq = seq;
        sent += 1;
    }
    if args.wait == 0.0 {
        let line = SendOutput {
            sequence: last_seq,
            sent,
            accepted: None,
            status: None,
            setpoints: None,
        };
        outln!("{}", json_line(&line)?);
        return Ok(());
    }
    let start = Instant::now();
    while start.elapsed() < wait {
        let Some(s) = state
            .receive_timeout(wait.saturating_sub(start.elapsed()))
            .map_err(fail)?
        else {
            break;
        };
        let c = s.counters;
        let verdict = if c.last_accepted_sequence == last_seq {
            Some(true)
        } else if c.last_rejected_sequence == last_seq {
            Some(false)
        } else {
            None
        };
        if let Some(accepted) = verdict {
            let status = s.controller_status().map(|x| x.as_str()).unwrap_or("?");
            let line = SendOutput {
                sequence: last_seq,
                sent,
                accepted: Some(accepted),
                status: Some(status),
                setpoints: Some(state_to_json(&s)["setpoints"].take()),
            };
            outln!("{}", json_line(&line)?);
            return if accepted {
                Ok(())
            } else {
                Err(CliError::failure(format!(
                    "send: setpoint {last_seq} rejected by the robot (see the counters above)"
                )))
            };
        }
    }
    Err(CliError::failure(format!(
        "send: no verdict on setpoint {last_seq} from aerolink/{}/state within {} s",
        args.name, args.wait
    )))
}

/// `aerolink watch`.
#[derive(Debug, Args)]
#[command(
    after_help = "Subscribe to aerolink/<name>/state and print each StateSample as one JSON line \
(time, status, root pose and twist, CoG, q, φ, θ, λ, setpoint in use, setpoint counters); with \
--rvm the RVM bar's RvmState from aerolink/<name>/rvm-state (time, status, estimated modal \
coordinates and rates, module thrusts, tip deflection). Sleeps \
on the iceoryx2 event between samples (no busy polling). Stops quietly (exit 141) when its \
output pipe closes (`watch | head -n 1`), with 130 / 143 on Ctrl-C / SIGTERM.\n\nExample:\n  aerolink watch --name r1 \
--count 10"
)]
pub struct WatchArgs {
    /// Robot name of the services.
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub name: String,
    /// Stop after K samples (0 = until Ctrl-C or --timeout).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub count: u64,
    /// Give up when no sample arrives for this long \[s\] (exit code 1).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub timeout: f64,
    /// Watch the RVM bar's state (aerolink/<name>/rvm-state of `serve rvm-…`) instead.
    #[arg(long)]
    pub rvm: bool,
}

/// Runs `aerolink watch`.
pub fn run_watch(args: WatchArgs) -> Result<(), CliError> {
    quiet_iceoryx();
    robot_name(&args.name)?;
    let timeout = seconds("timeout", args.timeout, false)?;
    let fail = |e: ipc::IpcError| CliError::from_error("iceoryx2", e);
    let stop = super::stop_flag();
    let node = IpcNode::new("watch").map_err(fail)?;
    if args.rvm {
        let state = rvm::rvm_state_subscriber(&node, &args.name)?;
        let mut printed = 0u64;
        let mut last = Instant::now();
        while !stop.load(Ordering::Relaxed)
            && !super::output::output_failed()
            && (args.count == 0 || printed < args.count)
        {
            match rvm::next_rvm_line(&state)? {
                Some(line) => {
                    outln!("{line}");
                    printed += 1;
                    last = Instant::now();
                }
                None if last.elapsed() > timeout => {
                    return Err(CliError::failure(format!(
                        "watch: no state on aerolink/{}/rvm-state for {} s",
                        args.name, args.timeout
                    )));
                }
                None => {}
            }
        }
        return Ok(());
    }
    let state = StateSubscriber::new(&node, &args.name).map_err(fail)?;
    let mut printed = 0u64;
    let mut last = Instant::now();
    // Stops on Ctrl-C / SIGTERM, after --count samples, or when standard output is gone (e.g.
    // `watch | head -n 1`: the closed pipe ends the program quietly, see `output`).
    while !stop.load(Ordering::Relaxed)
        && !super::output::output_failed()
        && (args.count == 0 || printed < args.count)
    {
        match state
            .receive_timeout(Duration::from_millis(200))
            .map_err(fail)?
        {
            Some(s) => {
                let s: StateSample = s;
                outln!("{}", state_to_json(&s));
                printed += 1;
                last = Instant::now();
            }
            None if last.elapsed() > timeout => {
                return Err(CliError::failure(format!(
                    "watch: no state on aerolink/{}/state for {} s",
                    args.name, args.timeout
                )));
            }
            None => {}
        }
    }
    Ok(())
}

/// `serve`'s last line: the run's summary, the robot's name, the controller status and the
/// setpoint gate's counters.
#[derive(Serialize)]
struct ServeOutput<'a> {
    #[serde(flatten)]
    summary: &'a ScenarioSummary,
    robot: &'a str,
    status: &'static str,
    setpoints: SetpointCountersOutput,
}

/// The setpoint gate's counters (`aerolink_core::messages::SetpointCounters`).
#[derive(Serialize)]
struct SetpointCountersOutput {
    received: u64,
    accepted: u64,
    rejected_invalid: u64,
    rejected_stale: u64,
    rejected_sequence: u64,
    timeouts: u64,
    last_accepted_sequence: u64,
}

impl From<&aerolink::core::messages::SetpointCounters> for SetpointCountersOutput {
    fn from(c: &aerolink::core::messages::SetpointCounters) -> Self {
        Self {
            received: c.received,
            accepted: c.accepted,
            rejected_invalid: c.rejected_invalid,
            rejected_stale: c.rejected_stale,
            rejected_sequence: c.rejected_sequence,
            timeouts: c.timeouts,
            last_accepted_sequence: c.last_accepted_sequence,
        }
    }
}

/// `send`'s line: what was sent and, when it waited, the robot's verdict on the last setpoint.
#[derive(Serialize)]
struct SendOutput<'a> {
    sequence: u64,
    sent: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    accepted: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    status: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    setpoints: Option<serde_json::Value>,
}

/// One JSON line of an output struct.
fn json_line<T: Serialize>(value: &T) -> Result<String, CliError> {
    serde_json::to_string(value).map_err(|e| CliError::failure(format!("JSON output: {e}")))
}
