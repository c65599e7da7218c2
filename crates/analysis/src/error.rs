//! The analysis crate's error type: one `thiserror` enum whose variants say what kind of thing went
//! wrong, so that a caller can `match` (bad input → exit code 2, a failed computation → 1).

use crate::model_file::RobotFileError;

/// An error of the std analyses (RVM maths, contact force, planner, robot files).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// An argument, option or value outside its valid range; the message names it.
    #[error("{0}")]
    InvalidInput(String),
    /// A description file (bar file) that cannot be read or is malformed; names the file, the
    /// section and the key.
    #[error("{path}: {reason}")]
    BadFile {
        /// The file (or `<string>`).
        path: String,
        /// What is wrong, naming the section and the key.
        reason: String,
    },
    /// A robot file (TOML or URDF) that was refused (boxed: its variants carry the file, the
    /// table and the key, and would make every `Result` of this crate large).
    #[error(transparent)]
    RobotFile(Box<RobotFileError>),
    /// An error of the core (non-finite input, invalid parameter, singular matrix, …).
    #[error(transparent)]
    Core(#[from] aerolink_core::Error),
    /// An optimisation solver (Clarabel) could not be set up or did not solve the problem.
    #[error("{problem}: {reason}")]
    Solver {
        /// The problem being solved (e.g. `"maximum contact force SOCP"`).
        problem: &'static str,
        /// The solver's status or setup error.
        reason: String,
    },
    /// A computation failed on valid input (no convergence, a singular block, a non-finite
    /// result, an empty search); the message names the computation.
    #[error("{0}")]
    Failed(String),
}

impl From<RobotFileError> for AnalysisError {
    fn from(e: RobotFileError) -> Self {
        Self::RobotFile(Box::new(e))
    }
}

impl AnalysisError {
    /// An error caused by bad input (the message names the input).
    pub fn input(message: impl Into<String>) -> Self {
        Self::InvalidInput(message.into())
    }

    /// A computation that failed (the message names the computation).
    pub fn failure(message: impl Into<String>) -> Self {
        Self::Failed(message.into())
    }

    /// True when the input was at fault (bad file, bad value), false for a failed computation.
    pub fn bad_input(&self) -> bool {
        use aerolink_core::Error as E;
        match self {
            Self::InvalidInput(_) | Self::BadFile { .. } | Self::RobotFile(_) => true,
            Self::Core(e) => matches!(
                e,
                E::NonFinite { .. }
                    | E::InvalidParameter { .. }
                    | E::WrongLength { .. }
                    | E::OutOfLimits { .. }
            ),
            Self::Solver { .. } | Self::Failed(_) => false,
        }
    }
}
