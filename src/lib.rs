//! # aerolink
//!
//! Facade of the aerolink workspace: the no-alloc flight core, the analysis maths, the
//! simulator, the paper's scenarios and the IPC transport, re-exported under one name, plus the
//! `aerolink` command-line tool.
#![warn(missing_docs)]

pub use aerolink_analysis as analysis;
pub use aerolink_core as core;
pub use aerolink_ipc as ipc;
pub use aerolink_scenarios as scenarios;
pub use aerolink_sim as sim;

/// The README's Rust example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
