//! # aerolink
//!
//! Facade of the aerolink workspace: the no-alloc flight core, the analysis maths and the
//! simulator, re-exported under one name, plus the `aerolink` command-line tool.
#![warn(missing_docs)]

pub use aerolink_analysis as analysis;
pub use aerolink_core as core;
pub use aerolink_sim as sim;
