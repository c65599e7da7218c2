//! # aerolink-sim
//!
//! The aerolink simulator, rapier3d only: physics worlds for the multilink robot and the RVM
//! bar, actuator and sensor models, the controller interface, **one** simulation loop with
//! hooks, and MCAP logs (feature `mcap`, on by default). The paper's experiments that run on it
//! are in `aerolink-scenarios`.
//!
//! * [`world`]: the rapier3d multibody of an N-link DRAGON-type robot (DRAGON paper, Sec. 2.1);
//! * [`actuators`]: rotor lag (DRAGON (11)–(12)), gimbal servo (DRAGON (13)–(14)), joint servo
//!   reference; [`gimbal_servo`]: the source simulator's and a hardware-like gimbal servo
//!   ([`config::GimbalServoModel`]); [`actuator_bank`]: all of them for one robot, the step any engine can call;
//! * [`sensors`]: motion capture with noise and latency, gyro, encoders;
//! * [`faults`]: rotors out or weak, a stuck gimbal, motion-capture loss, servo delay;
//! * [`controller`]: the [`controller::FlightController`] trait the loop calls at the control
//!   rate;
//! * [`simulation`]: [`Simulation`] (the robot plant: physics, actuators, sensors, clock) and
//!   [`run_loop`], the one stepping loop with zero-order hold: a scenario's behaviour comes in
//!   through [`RunHooks`], observers ([`SimObserver`], e.g. [`simulation::ExcursionMetrics`])
//!   watch, a stop flag ends it;
//! * [`mcap_log`]: [`McapLogger`], Foxglove-ready MCAP files;
//! * [`rvm`]: the flexible bar on a ground arm with RVMs (RVM paper, Sec. IV–V);
//! * [`wrench_observer`]: the external wrench observer (DRAGON (103)–(104)) in the loop.
#![warn(missing_docs)]

pub use aerolink_core as core;

pub mod actuator_bank;
pub mod actuators;
pub mod config;
pub mod controller;
pub mod error;
pub mod faults;
#[cfg(feature = "mcap")]
pub mod foxglove_schemas;
pub mod gimbal_servo;
#[cfg(feature = "mcap")]
pub mod mcap_log;
pub mod run;
pub mod rvm;
pub mod sensors;
pub mod simulation;
pub mod world;
pub mod wrench_observer;

pub use actuator_bank::ActuatorBank;
pub use config::SimConfig;
pub use controller::{ActuatorCommand, FlightController, HoldController};
pub use error::SimError;
pub use faults::{Fault, FaultKind, FaultSchedule};
#[cfg(feature = "mcap")]
pub use mcap_log::{McapLogger, McapLoggerConfig};
pub use run::{run_loop, Control, Plant, RunHooks, RunOutcome, RunReport};
pub use simulation::{control_with, InitialState, SimObserver, Simulation};
