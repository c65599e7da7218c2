//! # aerolink-ipc
//!
//! Setpoints and state between processes over iceoryx2 (zero-copy shared memory, no broker).
//! This crate is the transport only: a process that sends setpoints or watches state builds it
//! without the simulator. The receiver's safety rules ([`aerolink_core::messages::SetpointGate`])
//! are flight logic and live in the core; the simulated robot behind these services (`serve`)
//! lives in `aerolink-scenarios`.
//!
//! Services, per robot name `R` (letters, digits, `-`, `_`):
//!
//! * `aerolink/R/setpoint`: publish-subscribe of [`PoseSetpointMsg`] plus an event service of the
//!   same name that a publisher notifies after each sample, so a receiver that sleeps between
//!   messages waits in [`MessageSubscriber::wait`]; a control loop instead polls a
//!   [`MessageSubscriber::polling`] subscriber once per cycle (no wake-up, no listener). No safe overflow: a full buffer either
//!   blocks a [`Delivery::Reliable`] publisher until the receiver has taken samples (nothing is
//!   lost) or drops the new sample of a [`Delivery::Latest`] one.
//! * `aerolink/R/state`: publish-subscribe of [`StateSample`] (+ event), with safe overflow and a
//!   history of one, so that a monitor that falls behind never slows the controller down and a
//!   late subscriber gets the latest state at once.
//! * `aerolink/R/rvm-setpoint`, `aerolink/R/rvm-state`: the same for the RVM bar's messages.
//!
//! Messages travel as they are (the core's `#[repr(C)]` structs inside the transparent wrapper
//! [`Wire`], which carries iceoryx2's `ZeroCopySend`; the core has no iceoryx2 dependency).
//! Sample timestamps are `CLOCK_MONOTONIC` nanoseconds ([`monotonic_ns`]), shared by every
//! process of the machine.
#![warn(missing_docs)]

mod clock;
mod error;
mod node;
mod publisher;
mod subscriber;
mod wire;

pub use aerolink_core::messages::{PoseSetpointMsg, RvmSetpoint, RvmState, StateSample};
pub use clock::{monotonic_ns, quiet_logs};
pub use error::{IpcError, Operation};
pub use node::{check_robot_name, service_name, IpcNode, RobotClaim, SUBSCRIBER_BUFFER};
pub use publisher::{Delivery, MessagePublisher, RELIABLE_GIVE_UP};
pub use subscriber::{MessageSubscriber, POLL_SLEEP};
pub use wire::{Wire, WireMessage};

/// Publisher of [`PoseSetpointMsg`].
pub type SetpointPublisher = MessagePublisher<PoseSetpointMsg>;
/// Subscriber of [`PoseSetpointMsg`].
pub type SetpointSubscriber = MessageSubscriber<PoseSetpointMsg>;
/// Publisher of [`StateSample`].
pub type StatePublisher = MessagePublisher<StateSample>;
/// Subscriber of [`StateSample`].
pub type StateSubscriber = MessageSubscriber<StateSample>;
/// Publisher of [`RvmSetpoint`].
pub type RvmSetpointPublisher = MessagePublisher<RvmSetpoint>;
/// Subscriber of [`RvmSetpoint`].
pub type RvmSetpointSubscriber = MessageSubscriber<RvmSetpoint>;
/// Publisher of [`RvmState`].
pub type RvmStatePublisher = MessagePublisher<RvmState>;
/// Subscriber of [`RvmState`].
pub type RvmStateSubscriber = MessageSubscriber<RvmState>;
