//! The simulator's error type.

/// Everything the simulator can refuse or fail at.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A setting out of its range (physics step, rates, contact parameters, arm links, …).
    #[error("simulator setting `{option}` = {value}: must be {requirement}")]
    InvalidOption {
        /// The setting's name.
        option: &'static str,
        /// The value given (a count as a number; NaN where the setting has no single value).
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// A gimbal roll inertia I_φ the robot cannot be given
    /// ([`crate::world::with_roll_inertia`]; DRAGON (13), (15)).
    #[error(
        "simulator setting `roll_inertia` = {value} kg m²: must be a number in [{min:.4e}, {max}] kg m² \
         (below {min:.4e} a gimbal's pitch module would be no physical body; {max} is MAX_ROLL_INERTIA)"
    )]
    RollInertia {
        /// The value given \[kg m²\].
        value: f64,
        /// The smallest value the robot admits \[kg m²\].
        min: f64,
        /// The largest value accepted \[kg m²\].
        max: f64,
    },
    /// rapier did not build or hold what was asked of it (a joint refused, a body missing).
    #[error("physics world: {what}")]
    World {
        /// What failed.
        what: &'static str,
    },
    /// An iterative set-up computation (a static equilibrium) did not converge.
    #[error("{what} did not converge (residual {residual:e})")]
    NotConverged {
        /// Which computation.
        what: &'static str,
        /// Residual reached.
        residual: f64,
    },
    /// A log message for a topic that was never registered.
    #[error("unknown log topic {topic:?}")]
    UnknownTopic {
        /// The topic.
        topic: String,
    },
    /// A log message after the log was finished.
    #[error("the MCAP log is already finished")]
    LogFinished,
    /// The core refused a computation (kinematics of an invalid pose, ...).
    #[error("core: {0}")]
    Core(#[from] aerolink_core::Error),
    /// An offline computation the simulator relies on (a bar file, a module design) failed.
    #[error(transparent)]
    Analysis(#[from] aerolink_analysis::AnalysisError),
    /// The physics state became non-finite or left the configured bounds at time `time` \[s\].
    #[error("simulation diverged at t = {time:.4} s: {what}")]
    Diverged {
        /// Simulated time of the divergence \[s\].
        time: f64,
        /// What diverged.
        what: String,
    },
    /// Writing or reading a log file failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The MCAP writer failed.
    #[cfg(feature = "mcap")]
    #[error("MCAP error: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Encoding a log message failed.
    #[error("JSON encoding error: {0}")]
    Json(#[from] serde_json::Error),
}

impl SimError {
    /// True when a setting or input was at fault, false for a failed run or computation.
    pub fn bad_input(&self) -> bool {
        match self {
            SimError::InvalidOption { .. }
            | SimError::RollInertia { .. }
            | SimError::UnknownTopic { .. } => true,
            SimError::Core(e) => matches!(
                e,
                aerolink_core::Error::NonFinite { .. }
                    | aerolink_core::Error::InvalidParameter { .. }
                    | aerolink_core::Error::WrongLength { .. }
                    | aerolink_core::Error::OutOfLimits { .. }
            ),
            SimError::Analysis(e) => e.bad_input(),
            _ => false,
        }
    }
}

/// A setting out of range: `option` = `value` must be `requirement`.
pub(crate) fn invalid(option: &'static str, value: f64, requirement: &'static str) -> SimError {
    SimError::InvalidOption {
        option,
        value,
        requirement,
    }
}
