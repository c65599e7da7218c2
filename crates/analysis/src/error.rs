//! The analysis crate's error type.

use std::fmt;

/// An error of the std analyses (RVM maths, contact force, planner), with a message that names
/// what and where.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisError {
    /// What went wrong, naming the input or the computation.
    pub message: String,
    /// True when the input was at fault (bad file, bad value), false for a failed computation.
    pub bad_input: bool,
}

impl AnalysisError {
    /// An error caused by bad input.
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            bad_input: true,
        }
    }

    /// A computation that failed.
    pub fn failure(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            bad_input: false,
        }
    }
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for AnalysisError {}

impl From<aerolink_core::Error> for AnalysisError {
    fn from(e: aerolink_core::Error) -> Self {
        use aerolink_core::Error as E;
        let bad_input = matches!(
            e,
            E::NonFinite { .. }
                | E::InvalidParameter { .. }
                | E::WrongLength { .. }
                | E::OutOfLimits { .. }
        );
        Self {
            message: e.to_string(),
            bad_input,
        }
    }
}
