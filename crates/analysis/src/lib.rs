//! # aerolink-analysis
//!
//! Offline and planning maths of aerolink that needs the heap or a solver: robot and bar
//! description files, Lyapunov and Riccati equations, placement search, optimisation.
#![warn(missing_docs)]

pub mod model_file;
pub mod rvm;
