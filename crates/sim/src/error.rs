//! The simulator's error type.

use std::fmt;

/// Everything the simulator can refuse or fail at.
#[derive(Debug)]
pub enum SimError {
    /// The robot model or a configuration value was rejected (what and why).
    InvalidConfig(String),
    /// The core refused a computation (kinematics of an invalid pose, ...).
    Core(aerolink_core::Error),
    /// The physics state became non-finite or left the configured bounds at time `time` \[s\].
    Diverged {
        /// Simulated time of the divergence \[s\].
        time: f64,
        /// What diverged.
        what: String,
    },
    /// The flight controller returned an error at time `time` \[s\].
    Controller {
        /// Simulated time \[s\].
        time: f64,
        /// The controller's message.
        message: String,
    },
    /// The run was stopped through the stop flag (e.g. Ctrl-C) at time `time` \[s\].
    Interrupted {
        /// Simulated time \[s\].
        time: f64,
    },
    /// Writing or reading a log file failed.
    Io(std::io::Error),
    /// The MCAP writer failed.
    Mcap(mcap::McapError),
    /// Encoding a log message failed.
    Json(serde_json::Error),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::InvalidConfig(m) => write!(f, "invalid simulator configuration: {m}"),
            SimError::Core(e) => write!(f, "core error: {e}"),
            SimError::Diverged { time, what } => {
                write!(f, "simulation diverged at t = {time:.4} s: {what}")
            }
            SimError::Controller { time, message } => {
                write!(f, "flight controller failed at t = {time:.4} s: {message}")
            }
            SimError::Interrupted { time } => write!(f, "run interrupted at t = {time:.4} s"),
            SimError::Io(e) => write!(f, "I/O error: {e}"),
            SimError::Mcap(e) => write!(f, "MCAP error: {e}"),
            SimError::Json(e) => write!(f, "JSON encoding error: {e}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Core(e) => Some(e),
            SimError::Io(e) => Some(e),
            SimError::Mcap(e) => Some(e),
            SimError::Json(e) => Some(e),
            _ => None,
        }
    }
}

impl From<aerolink_core::Error> for SimError {
    fn from(e: aerolink_core::Error) -> Self {
        SimError::Core(e)
    }
}

impl From<std::io::Error> for SimError {
    fn from(e: std::io::Error) -> Self {
        SimError::Io(e)
    }
}

impl From<mcap::McapError> for SimError {
    fn from(e: mcap::McapError) -> Self {
        SimError::Mcap(e)
    }
}

impl From<serde_json::Error> for SimError {
    fn from(e: serde_json::Error) -> Self {
        SimError::Json(e)
    }
}
