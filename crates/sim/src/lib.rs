//! # aerolink-sim
//!
//! The aerolink simulator: physics worlds for the multilink robot and the RVM bar, actuator and
//! sensor models, scenarios and logs. (The rapier worlds land with the simulator issue.)
#![warn(missing_docs)]

pub use aerolink_analysis as analysis;
pub use aerolink_core as core;
