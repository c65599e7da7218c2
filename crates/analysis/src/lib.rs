//! # aerolink-analysis
//!
//! Offline and planning maths of aerolink that needs the heap or a solver: robot and bar
//! description files (TOML; URDF import and URDF/MJCF export in [`urdf`]), Lyapunov and Riccati equations, placement search, optimisation, the grasp
//! contact-force SOCP ([`contact`]), the whole-body planner QP ([`planner`]) and the gimbal-servo
//! region of a pose by DRAGON App. C–D ([`servo_region`]).
#![warn(missing_docs)]

pub mod contact;
pub mod error;
pub mod model_file;
pub mod planner;
mod reason;
pub mod robot;
pub mod rvm;
pub mod servo_region;
pub mod urdf;

pub use error::AnalysisError;
