//! # aerolink-scenarios
//!
//! The experiments of the DRAGON and RVM papers on the aerolink simulator, each a set of hooks
//! on the one simulation loop ([`aerolink_sim::run_loop`]):
//!
//! * [`flight`]: `hover`, `transform`, `vertical-rhombus`, `disturbance`, … (DRAGON Sec. 5.1–5.3);
//! * [`grasp`]: `grasp-box`, `grasp-cylinder` (sponge-ball end-effectors, thrust grasping,
//!   DRAGON (90)–(97), Alg. 2);
//! * [`plate`]: `push-plate-side`, `push-plate-bottom` (graspless manipulation of the hatch
//!   plate, DRAGON (169)–(177) with the whole-body planner);
//! * [`rvm`]: `rvm-disturbance`, `rvm-arm-motion`, `rvm-sag` (RVM Sec. IV–V);
//! * `serve` (feature `serve`, default): the simulated quad behind the IPC services
//!   (`aerolink serve`);
//! * [`registry`]: the one table of scenario names that the CLI, `--list` and Python read.
#![warn(missing_docs)]

mod error;
pub mod flight;
pub mod grasp;
pub mod plate;
pub mod registry;
pub mod rvm;
#[cfg(feature = "serve")]
pub mod serve;

pub use error::ScenarioError;
pub use registry::{ScenarioFamily, ScenarioId, ScenarioInfo, SCENARIOS};
