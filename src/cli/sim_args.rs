//! The arguments of `aerolink sim` shared by every scenario family (flight, grasp, plate, RVM):
//! the parsed flags and the check that a family uses only its own.

use std::path::PathBuf;

use aerolink::core::control::ControlMethod;
use clap::{Args, ValueEnum};

use super::CliError;

/// `--rvm` on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RvmSwitch {
    /// Gravity feed-forward + LQR on the estimated modal state.
    On,
    /// The modules ride along as masses.
    Off,
}

/// Controllers on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// Splitted control + two-stage allocation (Sec. 3.2–3.3).
    Proposed,
    /// Conventional full-pose control + single-stage allocation (Sec. 3.1, Zhao et al. 2021).
    Conventional,
    /// Splitted control + the paper's literal allocation iterations.
    Paper,
}

impl From<ControllerArg> for ControlMethod {
    fn from(c: ControllerArg) -> Self {
        match c {
            ControllerArg::Proposed => ControlMethod::Proposed,
            ControllerArg::Conventional => ControlMethod::Conventional,
            ControllerArg::Paper => ControlMethod::PaperLiteral,
        }
    }
}

/// `--gimbal-servo` on the command line: which gimbal servo model the simulator applies
/// (`aerolink_sim::config::GimbalServoModel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GimbalServoArg {
    /// DRAGON (13)–(14): PD in acceleration form, k_φ,p 625 1/s², k_φ,d 35 1/s (ω_n 25 rad/s,
    /// ζ 0.7; --servo-kp/--servo-kd change the roll servo's).
    Pd,
    /// The source simulator's servo: Gazebo effort PID p = 50 N m/rad, d = 0, clamped at 3 N m,
    /// plus the URDF joint damping 0.1 N m s/rad (ω_n 93.8 rad/s, ζ 0.094).
    SourcePid,
    /// A position servo as the hardware (Dynamixel XH430-W350R-like): goal 10 ms late (see
    /// --servo-delay) and quantised to 0.001534 rad, 1 kHz P loop (13.8 N m/rad) on the
    /// quantised encoder, torque ≤ 3 N m, speed ≤ 12.5 rad/s.
    Position,
}

/// `aerolink sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Scenario: hover, transform, vertical-rhombus, disturbance, rotor-failure,
    /// rotor-failure-transform, rotor-failure-rhombus, rvm-disturbance, rvm-arm-motion, rvm-sag,
    /// grasp-box, grasp-cylinder, push-plate-side, push-plate-bottom (see --list).
    pub scenario: Option<String>,
    /// List the scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Controller of the flight scenarios (default proposed; the grasp and push-plate
    /// scenarios always use proposed, the rvm-* scenarios have their own).
    #[arg(long, allow_hyphen_values = true, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Simulated duration \[s\] (default: the scenario's; > 0, at most 1e8 physics steps).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub seed: u64,
    /// Write an MCAP log (Foxglove) to FILE (finished also when SIGINT/SIGTERM stops the run,
    /// which then exits 130/143).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Gimbal roll servo P gain k_φ,p [1/s²] (eq. 13), in (0, 1e6].
    #[arg(long, allow_hyphen_values = true)]
    pub servo_kp: Option<f64>,
    /// Gimbal roll servo D gain k_φ,d [1/s] (eq. 13), in (0, 1e4].
    #[arg(long, allow_hyphen_values = true)]
    pub servo_kd: Option<f64>,
    /// Gimbal servo model of the flight scenarios (default pd).
    #[arg(long, allow_hyphen_values = true, value_enum, value_name = "MODEL")]
    pub gimbal_servo: Option<GimbalServoArg>,
    /// With --gimbal-servo position: delay from the controller's command to the servo's goal
    /// \[s\] (default 0.01; 0 = none), rounded to physics steps.
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    pub servo_delay: Option<f64>,
    /// Flight scenarios: gimbal roll inertia I_φ [kg m²] of every gimbal (DRAGON (13), (15)):
    /// the inertia distal to the roll joint about its axis at θ = 0, set by moving the rotors
    /// along their arm (mass unchanged), for the simulated world and the controller's model
    /// alike; default the robot's own (the quad: 5.68e-3). The quad takes [9.8e-4, 1] (below, a
    /// pitch module would be no physical body); any --gimbal-servo.
    #[arg(long, allow_hyphen_values = true, value_name = "KG_M2")]
    pub roll_inertia: Option<f64>,
    /// Control rate \[Hz\] (default 40; at most 1 / --dt).
    #[arg(long, allow_hyphen_values = true)]
    pub rate: Option<f64>,
    /// Physics step \[s\] (default 0.001; in [1e-5, 0.01]).
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Enable Alg. 1 (large-thrust avoidance).
    #[arg(long)]
    pub large_thrust_avoidance: bool,
    /// Print the JSON summary.
    #[arg(long)]
    pub json: bool,
    /// rvm-* scenarios: RVM control on (feed-forward + LQR) or off (default on).
    #[arg(long, allow_hyphen_values = true, value_enum)]
    pub rvm: Option<RvmSwitch>,
    /// rvm-* scenarios: module positions along the bar \[m\], comma-separated (default 1.15,1.95).
    #[arg(long, allow_hyphen_values = true, value_name = "X1,X2,...")]
    pub modules: Option<String>,
    /// rvm-* scenarios: number of rigid bar segments (default 20).
    #[arg(long, allow_hyphen_values = true)]
    pub segments: Option<usize>,
    /// Flight, grasp and plate scenarios: the robot, a 4-link TOML or URDF file (default the
    /// built-in quad; see `aerolink dragon --help` for the formats).
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// grasp-* scenarios: the object's mass \[kg\] in (0, 5] (default the scenario's: box 0.32,
    /// cylinder 1.0); its shape stays, Alg. 2 has to weigh it.
    #[arg(long, allow_hyphen_values = true, value_name = "KG")]
    pub object_mass: Option<f64>,
    /// Flight scenarios: inject a fault, KIND@T[:ARGS] (several allowed; rotors 1 … 4):
    /// rotor-out@T:i (rotor i gives no thrust from T s), rotor-weak@T:i:k (its maximum thrust
    /// scaled by k in [0, 1]), gimbal-stuck@T:i (gimbal i holds its angles), mocap-loss@T:D (no
    /// motion capture for D s; the controller runs on the gyro and its last estimate),
    /// servo-delay@T:D (gimbal targets D s late, D ≤ 1). The faults are in the JSON summary and
    /// the MCAP log.
    #[arg(long, allow_hyphen_values = true, value_name = "KIND@T[:ARGS]")]
    pub fault: Vec<String>,
    /// Flight scenarios: rotor-failure detection and re-allocation over the remaining rotors
    /// (default on for the rotor-failure scenarios, off otherwise).
    #[arg(long, allow_hyphen_values = true, value_enum, value_name = "on|off")]
    pub rotor_monitor: Option<OnOff>,
    /// Flight scenarios: once a rotor is found failed, keep the joints where they are instead
    /// of moving them to the three-rotor form.
    #[arg(long)]
    pub no_reconfigure: bool,
    /// Flight scenarios: after a command clamped at the thrust or gimbal limits, hold the pose
    /// controller's integrators (they may shrink, not grow): anti-windup for flight at the
    /// rotors' limits (default on for the rotor-failure scenarios, off otherwise).
    #[arg(long, allow_hyphen_values = true, value_enum, value_name = "on|off")]
    pub integrator_hold: Option<OnOff>,
    /// Flight scenarios: add to each gimbal command the integral of its servo's tracking error
    /// (command minus encoder, 1/s, at most 0.1 rad): removes the servos' steady-state error
    /// under load (default on for the rotor-failure scenarios, off otherwise).
    #[arg(long, allow_hyphen_values = true, value_enum, value_name = "on|off")]
    pub gimbal_integral: Option<OnOff>,
}

/// A switch on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
}

/// The `--fault` arguments parsed (not yet checked against the robot's rotors).
pub fn faults_arg(args: &SimArgs) -> Result<Vec<aerolink::sim::faults::Fault>, CliError> {
    args.fault
        .iter()
        .map(|text| {
            text.parse()
                .map_err(|e| CliError::input(format!("--fault {e}")))
        })
        .collect()
}

/// Rejects the flags that the `family` scenarios do not use: `(flag, given)` pairs.
pub fn reject_unused(family: &str, flags: &[(&str, bool)]) -> Result<(), CliError> {
    match flags.iter().find(|(_, given)| *given) {
        Some((flag, _)) => Err(CliError::input(format!(
            "--{flag}: not used by the {family} scenarios"
        ))),
        None => Ok(()),
    }
}

/// `--duration` of a run at the physics step `physics_dt` \[s\]: finite, > 0 and at most
/// `aerolink_sim::config::MAX_STEPS` physics steps (a run that ends).
pub fn duration_arg(v: Option<f64>, physics_dt: f64) -> Result<Option<f64>, CliError> {
    let Some(d) = v else { return Ok(None) };
    let config = aerolink::sim::SimConfig {
        physics_dt,
        ..aerolink::sim::SimConfig::default()
    };
    match config.check_duration(d) {
        Ok(_) => Ok(Some(d)),
        Err(_) => Err(CliError::input(format!(
            "--duration: must be a positive number of seconds of at most 1e8 physics steps ({} s at the {physics_dt} s step), got {}",
            aerolink::sim::config::MAX_STEPS as f64 * physics_dt,
            super::output::num(d)
        ))),
    }
}

/// `--{name}` within `[min, max]` (inclusive; `0` as `min` means > 0; `unit` for the
/// message).
pub fn bounded(
    name: &str,
    v: Option<f64>,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<Option<f64>, CliError> {
    use super::output::num;
    let ok = |x: f64| x.is_finite() && x <= max && (x >= min && (min > 0.0 || x > 0.0));
    match v {
        Some(x) if !ok(x) => {
            let low = if min > 0.0 { "[" } else { "(" };
            Err(CliError::input(format!(
                "--{name}: must be a number in {low}{}, {}] {unit}, got {}",
                num(min),
                num(max),
                num(x)
            )))
        }
        other => Ok(other),
    }
}
