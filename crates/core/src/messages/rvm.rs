//! The RVM bar's messages (RVM paper): the setpoint of the vibration suppression and the
//! bar's state, with the same header, layout rules and `validate()` as the robot's messages
//! ([`super`]).

use super::checks::*;
use super::{ControllerStatus, MessageHeader, MessageKind, MAX_MODES, MAX_MODULES};
use crate::Error;

/// Setpoint of the RVM vibration suppression on a flexible bar (RVM paper): per-module thrust
/// feed-forward (e.g. the gravity-deflection compensation), modal targets and a gain scale.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct RvmSetpoint {
    /// Version, kind, sequence number, timestamp.
    pub header: MessageHeader,
    /// Number of modules on the bar (1..=[`MAX_MODULES`]).
    pub module_count: u32,
    /// Number of modes the targets refer to (0..=[`MAX_MODES`]).
    pub mode_count: u32,
    /// Thrust feed-forward per module \[N\].
    pub thrust_feedforward: [f64; MAX_MODULES],
    /// Desired modal coordinates (usually zero: no vibration) \[-\].
    pub modal_target: [f64; MAX_MODES],
    /// Fraction of the state-feedback (LQR) gain to apply, in \[0, 1\] (soft start).
    pub gain_scale: f64,
    /// Largest |thrust feed-forward| accepted \[N\].
    pub max_thrust: f64,
}

impl Default for RvmSetpoint {
    fn default() -> Self {
        Self {
            header: MessageHeader::new(MessageKind::RvmSetpoint, 0, 0),
            module_count: 1,
            mode_count: 0,
            thrust_feedforward: [0.0; MAX_MODULES],
            modal_target: [0.0; MAX_MODES],
            gain_scale: 1.0,
            max_thrust: 50.0,
        }
    }
}

impl RvmSetpoint {
    /// Checks header, counts, finiteness, `gain_scale ∈ [0, 1]` and the thrust feed-forward
    /// within ±`max_thrust`.
    pub fn validate(&self) -> Result<(), Error> {
        self.header.validate(MessageKind::RvmSetpoint)?;
        let modules = check_count(
            "RVM setpoint module_count",
            self.module_count,
            1,
            MAX_MODULES,
        )?;
        let modes = check_count("RVM setpoint mode_count", self.mode_count, 0, MAX_MODES)?;
        crate::error::check_positive("RVM setpoint max_thrust", 0, self.max_thrust)?;
        let ff = self.thrust_feedforward.get(..modules).unwrap_or(&[]);
        crate::error::check_finite("RVM setpoint thrust feed-forward", ff)?;
        for (index, f) in ff.iter().enumerate() {
            if f.abs() > self.max_thrust {
                return Err(Error::OutOfLimits {
                    what: "RVM setpoint thrust feed-forward",
                    index,
                    value: *f,
                    lower: -self.max_thrust,
                    upper: self.max_thrust,
                });
            }
        }
        let targets = self.modal_target.get(..modes).unwrap_or(&[]);
        crate::error::check_finite("RVM setpoint modal target", targets)?;
        if !(self.gain_scale.is_finite() && (0.0..=1.0).contains(&self.gain_scale)) {
            return Err(Error::OutOfLimits {
                what: "RVM setpoint gain_scale",
                index: 0,
                value: self.gain_scale,
                lower: 0.0,
                upper: 1.0,
            });
        }
        Ok(())
    }
}

/// State of the RVM bar: modal coordinates and rates, module thrusts, tip deflection.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct RvmState {
    /// Version, kind, sequence number, timestamp.
    pub header: MessageHeader,
    /// Number of modules (1..=[`MAX_MODULES`]).
    pub module_count: u32,
    /// Number of modes (0..=[`MAX_MODES`]).
    pub mode_count: u32,
    /// Time \[s\].
    pub time: f64,
    /// Modal coordinates η \[-\].
    pub modal_position: [f64; MAX_MODES],
    /// Modal rates η̇ \[1/s\].
    pub modal_velocity: [f64; MAX_MODES],
    /// Thrust per module \[N\].
    pub thrust: [f64; MAX_MODULES],
    /// Deflection of the bar's tip \[m\].
    pub tip_deflection: f64,
    /// [`ControllerStatus`] as `u32`.
    pub status: u32,
    /// Reserved, zero.
    pub reserved: u32,
}

impl Default for RvmState {
    fn default() -> Self {
        Self {
            header: MessageHeader::new(MessageKind::RvmState, 0, 0),
            module_count: 1,
            mode_count: 0,
            time: 0.0,
            modal_position: [0.0; MAX_MODES],
            modal_velocity: [0.0; MAX_MODES],
            thrust: [0.0; MAX_MODULES],
            tip_deflection: 0.0,
            status: ControllerStatus::Waiting as u32,
            reserved: 0,
        }
    }
}

impl RvmState {
    /// Checks header, counts, status and finiteness of every number.
    pub fn validate(&self) -> Result<(), Error> {
        self.header.validate(MessageKind::RvmState)?;
        check_count("RVM state module_count", self.module_count, 1, MAX_MODULES)?;
        check_count("RVM state mode_count", self.mode_count, 0, MAX_MODES)?;
        if ControllerStatus::from_u32(self.status).is_none() {
            return Err(Error::InvalidParameter {
                what: "RVM state status (unknown controller status)",
                index: 0,
                value: f64::from(self.status),
            });
        }
        crate::error::check_finite("RVM state time", &[self.time, self.tip_deflection])?;
        crate::error::check_finite("RVM state modal position", &self.modal_position)?;
        crate::error::check_finite("RVM state modal velocity", &self.modal_velocity)?;
        crate::error::check_finite("RVM state thrust", &self.thrust)?;
        Ok(())
    }
}
