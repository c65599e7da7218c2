//! Flexible bar with rotor modules (RVM paper): gramians, LQR, placement, module design.
//!
//! * [`bar_file`]: the TOML bar description and the built-in default (the paper's experiment).
//! * [`model`]: the core's const-generic modal model ([`aerolink_core::beam`]) run for sizes
//!   chosen at run time, as plain vectors and faer matrices.
//! * [`lyapunov`]: the exact controllability gramian (Lyapunov equation, Sec. IV-C).
//! * [`riccati`]: LQR by the continuous algebraic Riccati equation (Sec. IV-D).
//! * [`placement`]: grid search for the det- and trace-optimal module positions (Fig. 4).
//! * [`design`]: the module design optimisation of eq. (1)–(4).

pub mod bar_file;
pub mod design;
#[cfg(test)]
mod fem_check;
pub mod lyapunov;
pub mod model;
pub mod placement;
pub mod riccati;

/// faer, re-exported for users of the matrices in this module.
pub use faer;

use std::fmt;

/// An error of the RVM analysis, with a message that names what and where.
#[derive(Debug, Clone, PartialEq)]
pub struct RvmError {
    /// What went wrong, naming the input or the computation.
    pub message: String,
    /// True when the input was at fault (bad file, bad value), false for a failed computation.
    pub bad_input: bool,
}

impl RvmError {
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

impl fmt::Display for RvmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for RvmError {}

impl From<aerolink_core::Error> for RvmError {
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
