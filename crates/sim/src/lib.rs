//! # aerolink-sim
//!
//! The aerolink simulator: physics worlds for the multilink robot, actuator and sensor models,
//! the control loop and MCAP logs.
//!
//! * [`world`]: the rapier3d multibody of an N-link DRAGON-type robot (DRAGON paper, Sec. 2.1);
//! * [`actuators`]: rotor lag (eq. 11–12), gimbal servo (eq. 13–14), joint servo reference;
//! * [`sensors`]: motion capture with noise and latency, gyro, encoders;
//! * [`controller`]: the [`controller::FlightController`] trait the loop calls at the control rate;
//! * [`simulation`]: [`Simulation`], the stepping loop with zero-order hold, observers
//!   ([`SimObserver`], e.g. [`simulation::ExcursionMetrics`]) and a stop flag;
//! * [`mcap_log`]: [`McapLogger`], Foxglove-ready MCAP files;
//! * [`grasp_scenarios`]: `grasp-box`, `grasp-cylinder` (sponge-ball end-effectors, contacts,
//!   thrust grasping, Alg. 2);
//! * [`plate_scenarios`]: `push-plate-side`, `push-plate-bottom` (graspless manipulation of the
//!   hatch plate: eq. 169–177 with the whole-body planner);
//! * [`ipc`]: setpoints and state between processes over iceoryx2, the setpoint gate, `serve`;
//! * [`rvm`]: the flexible bar on a ground arm with RVMs (RVM paper, Sec. IV–V) and its scenarios;
//! * [`wrench_observer`]: the external wrench observer (eq. 103–104) in the loop.
#![warn(missing_docs)]

pub use aerolink_core as core;

pub mod actuators;
pub mod config;
pub mod controller;
pub mod error;
pub mod foxglove_schemas;
pub mod grasp_scenarios;
pub mod ipc;
pub mod mcap_log;
pub mod plate_scenarios;
pub mod rvm;
pub mod scenarios;
pub mod sensors;
pub mod simulation;
pub mod world;
pub mod wrench_observer;

pub use config::SimConfig;
pub use controller::{ActuatorCommand, FlightController, HoldController};
pub use error::SimError;
pub use mcap_log::{McapLogger, McapLoggerConfig};
pub use simulation::{InitialState, RunOutcome, RunReport, SimObserver, Simulation};
