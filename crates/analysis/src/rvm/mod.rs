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

/// The error of the RVM analysis (the crate's [`crate::AnalysisError`]).
pub use crate::error::AnalysisError as RvmError;
