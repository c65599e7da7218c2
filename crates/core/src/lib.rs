//! # aerolink-core
//!
//! The flight-computer core of aerolink: `#![no_std]`, no `alloc`, no panics. Every size is fixed
//! at compile time through const generics, every fallible computation returns a [`Result`], and
//! no NaN is ever handed back as an actuator command.
//!
//! * [`multilink`]: the DRAGON-type articulated robot: parameters, forward kinematics, the wrench
//!   maps Q, Q̃, Q̃' and their Jacobians (DRAGON paper, Sec. 2, eq. 1–10, 48–59, 68–69, 127),
//!   feasibility (eq. 5–10, 77–81).
//! * [`control`]: the conventional and the splitted pose control (eq. 23–30, 40–44), the
//!   single-stage and the two-stage allocation (eq. 31–32, 45–89), actuator models (eq. 11–15).
//! * [`stability`]: the characteristic polynomials of App. C–D and a Routh–Hurwitz test.
//! * [`messages`]: fixed-size `#[repr(C)]` setpoint and state messages for zero-copy IPC, with
//!   `validate()`.
//! * [`beam`]: the Euler–Bernoulli modal model of a flexible bar carrying rotor modules (RVM paper).
//!
//! Frames and units follow `DESIGN.md`: SI units, `f64`, right-handed frames; wrenches are
//! expressed in the CoG frame with torques about the composite CoG.
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[cfg(test)]
extern crate std;

pub mod beam;
pub mod control;
pub mod error;
pub mod math;
pub mod messages;
pub mod multilink;
pub mod stability;

pub use error::Error;
