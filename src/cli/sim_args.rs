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

/// `aerolink sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Scenario: hover, transform, vertical-rhombus, disturbance, rvm-disturbance,
    /// rvm-arm-motion, rvm-sag, grasp-box, grasp-cylinder, push-plate-side, push-plate-bottom
    /// (see --list).
    pub scenario: Option<String>,
    /// List the scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Controller of the flight scenarios (default proposed; the grasp and push-plate
    /// scenarios always use proposed, the rvm-* scenarios have their own).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Simulated duration \[s\] (default: the scenario's).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write an MCAP log (Foxglove) to FILE.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Gimbal roll servo P gain k_φ,p [1/s²] (eq. 13).
    #[arg(long, allow_hyphen_values = true)]
    pub servo_kp: Option<f64>,
    /// Gimbal roll servo D gain k_φ,d [1/s] (eq. 13).
    #[arg(long, allow_hyphen_values = true)]
    pub servo_kd: Option<f64>,
    /// Control rate \[Hz\] (default 40).
    #[arg(long, allow_hyphen_values = true)]
    pub rate: Option<f64>,
    /// Physics step \[s\] (default 0.001).
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Enable Alg. 1 (large-thrust avoidance).
    #[arg(long)]
    pub large_thrust_avoidance: bool,
    /// Print the JSON summary.
    #[arg(long)]
    pub json: bool,
    /// rvm-* scenarios: RVM control on (feed-forward + LQR) or off (default on).
    #[arg(long, value_enum)]
    pub rvm: Option<RvmSwitch>,
    /// rvm-* scenarios: module positions along the bar \[m\], comma-separated (default 1.15,1.95).
    #[arg(long, value_name = "X1,X2,...")]
    pub modules: Option<String>,
    /// rvm-* scenarios: number of rigid bar segments (default 20).
    #[arg(long)]
    pub segments: Option<usize>,
    /// Flight, grasp and plate scenarios: the robot, a 4-link TOML or URDF file (default the
    /// built-in quad; see `aerolink dragon --help` for the formats).
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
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
