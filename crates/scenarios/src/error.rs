//! The scenarios' error type.

use aerolink_analysis::AnalysisError;
#[cfg(feature = "serve")]
use aerolink_ipc::IpcError;
use aerolink_sim::SimError;

/// Everything a scenario can refuse or fail at.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The simulator refused a setting or failed (its error names what).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The core refused a computation (a pose, a model, a message).
    #[error(transparent)]
    Core(#[from] aerolink_core::Error),
    /// An offline computation (module design, LQR, planner) failed or refused its input.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The IPC transport failed (`serve`).
    #[cfg(feature = "serve")]
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The setpoint journal of `serve` could not be written.
    #[error("serve journal: {source}")]
    Journal {
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The scenario's controller failed at simulated time `time` \[s\].
    #[error("controller failed at t = {time:.4} s: {source}")]
    Controller {
        /// Simulated time \[s\].
        time: f64,
        /// The controller's error.
        #[source]
        source: aerolink_sim::controller::ControllerError,
    },
    /// A fault that does not fit the robot (a rotor it does not have, too many faults).
    #[error("fault: {0}")]
    Fault(#[from] aerolink_sim::faults::FaultError),
    /// A scenario option out of its range.
    #[error("option `{option}` = {value}: must be {requirement}")]
    InvalidOption {
        /// The option's name as the CLI and Python spell it.
        option: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
}

impl ScenarioError {
    /// True when the caller's input was at fault (an option, a file, a setpoint), false for a
    /// failed computation or transport.
    pub fn bad_input(&self) -> bool {
        match self {
            ScenarioError::InvalidOption { .. } | ScenarioError::Fault(_) => true,
            ScenarioError::Sim(e) => e.bad_input(),
            ScenarioError::Core(e) => matches!(
                e,
                aerolink_core::Error::NonFinite { .. }
                    | aerolink_core::Error::InvalidParameter { .. }
                    | aerolink_core::Error::WrongLength { .. }
                    | aerolink_core::Error::OutOfLimits { .. }
            ),
            ScenarioError::Analysis(e) => e.bad_input(),
            #[cfg(feature = "serve")]
            ScenarioError::Ipc(IpcError::RobotName { .. } | IpcError::RobotInUse { .. }) => true,
            #[cfg(feature = "serve")]
            ScenarioError::Ipc(_) => false,
            ScenarioError::Journal { .. } | ScenarioError::Controller { .. } => false,
        }
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(option: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidOption {
            option,
            value,
            requirement: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(option: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidOption {
            option,
            value,
            requirement: "finite and >= 0",
        })
    }
}
