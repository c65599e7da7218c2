//! The receiver's safety rules for [`RvmSetpoint`]s (the RVM bar's vibration suppression, RVM
//! paper Sec. IV): the same rules as [`crate::messages::SetpointGate`] — validation, maximum
//! age, strictly increasing sequence numbers, a timeout — plus the checks that only the bar
//! knows: the message is for its number of modules and modes, and no thrust feed-forward
//! exceeds the receiver's own limit (whatever `max_thrust` the sender wrote).

use crate::messages::gate::{Admission, GateConfig, Rejection};
use crate::messages::{ControllerStatus, RvmSetpoint, SetpointCounters, MAX_MODES, MAX_MODULES};
use crate::Error;

/// Settings of [`RvmSetpointGate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RvmGateConfig {
    /// Setpoints older than this at receipt are rejected \[s\], default 0.5.
    pub max_age: f64,
    /// Without an accepted setpoint for this long the bar falls back to the safe setpoint
    /// ([`RvmSetpointGate::setpoint`]) \[s\], default 0.5.
    pub timeout: f64,
    /// Largest |thrust feed-forward| per module the receiver accepts \[N\], default 50.
    pub max_thrust: f64,
}

impl Default for RvmGateConfig {
    fn default() -> Self {
        let g = GateConfig::default();
        Self {
            max_age: g.max_age,
            timeout: g.timeout,
            max_thrust: 50.0,
        }
    }
}

/// The receiver's safety rules for [`RvmSetpoint`]s of a bar with a given number of modules
/// and control modes.
#[derive(Debug, Clone)]
pub struct RvmSetpointGate {
    config: RvmGateConfig,
    modules: usize,
    modes: usize,
    admission: Admission,
    last: Option<RvmSetpoint>,
}

impl RvmSetpointGate {
    /// A gate for a bar with `modules` modules (1..=[`MAX_MODULES`]) and `modes` control modes
    /// (0..=[`MAX_MODES`]); errors name the count out of range or a non-positive setting.
    pub fn new(config: RvmGateConfig, modules: usize, modes: usize) -> Result<Self, Error> {
        if modules == 0 || modules > MAX_MODULES {
            return Err(Error::WrongLength {
                what: "RVM gate modules (1..=MAX_MODULES)",
                expected: MAX_MODULES,
                got: modules,
            });
        }
        if modes > MAX_MODES {
            return Err(Error::WrongLength {
                what: "RVM gate modes (at most MAX_MODES)",
                expected: MAX_MODES,
                got: modes,
            });
        }
        crate::error::check_positive("RVM gate max_age", 0, config.max_age)?;
        crate::error::check_positive("RVM gate timeout", 0, config.timeout)?;
        crate::error::check_positive("RVM gate max_thrust", 0, config.max_thrust)?;
        Ok(Self {
            config,
            modules,
            modes,
            admission: Admission::default(),
            last: None,
        })
    }

    /// The bar's checks of `msg` beyond [`RvmSetpoint::validate`].
    fn check_for_bar(&self, msg: &RvmSetpoint) -> Result<(), Error> {
        msg.validate()?;
        if msg.module_count as usize != self.modules {
            return Err(Error::WrongLength {
                what: "RVM setpoint module_count (the bar's modules)",
                expected: self.modules,
                got: msg.module_count as usize,
            });
        }
        if msg.mode_count as usize > self.modes {
            return Err(Error::WrongLength {
                what: "RVM setpoint mode_count (at most the bar's control modes)",
                expected: self.modes,
                got: msg.mode_count as usize,
            });
        }
        let limit = self.config.max_thrust;
        for (index, f) in msg.thrust_feedforward.iter().take(self.modules).enumerate() {
            if f.abs() > limit {
                return Err(Error::OutOfLimits {
                    what: "RVM setpoint thrust feed-forward (the receiver's max_thrust)",
                    index,
                    value: *f,
                    lower: -limit,
                    upper: limit,
                });
            }
        }
        Ok(())
    }

    /// Checks `msg` received at `now_ns` (monotonic): accepted ones become the last valid
    /// setpoint; rejected ones are counted by reason and never applied.
    pub fn offer(&mut self, msg: &RvmSetpoint, now_ns: u64) -> Result<(), Rejection> {
        let validation = self.check_for_bar(msg);
        self.admission
            .offer(&msg.header, validation, self.config.max_age, now_ns)?;
        self.last = Some(*msg);
        Ok(())
    }

    /// The status at `now_ns`; counts a timeout once when it fires.
    pub fn status(&mut self, now_ns: u64) -> ControllerStatus {
        self.admission.status(now_ns, self.config.timeout)
    }

    /// Seconds since the last accepted setpoint at `now_ns` (−1 before the first).
    pub fn since_last(&self, now_ns: u64) -> f64 {
        self.admission.since_last(now_ns)
    }

    /// The last accepted setpoint.
    pub fn last(&self) -> Option<&RvmSetpoint> {
        self.last.as_ref()
    }

    /// The counters.
    pub fn counters(&self) -> &SetpointCounters {
        self.admission.counters()
    }

    /// The setpoint to apply at `status`: the last accepted one while tracking; after a
    /// timeout its thrust feed-forward (what holds the bar where it was told to be) with zero
    /// modal targets and the full state-feedback gain (`gain_scale` 1: the designed LQR damps
    /// the bar); `None` while waiting (the receiver keeps its own control).
    pub fn setpoint(&self, status: ControllerStatus) -> Option<RvmSetpoint> {
        let msg = self.last?;
        Some(match status {
            ControllerStatus::HoverTimeout => RvmSetpoint {
                mode_count: 0,
                modal_target: [0.0; MAX_MODES],
                gain_scale: 1.0,
                ..msg
            },
            _ => msg,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    //! The RVM gate's rules, each triggered on its own and counted under its own reason, and
    //! the fall-back after the timeout.
    use super::*;
    use crate::messages::{MessageHeader, MessageKind};

    fn msg(seq: u64, ts: u64) -> RvmSetpoint {
        let mut m = RvmSetpoint {
            header: MessageHeader::new(MessageKind::RvmSetpoint, seq, ts),
            module_count: 2,
            mode_count: 2,
            gain_scale: 0.5,
            ..RvmSetpoint::default()
        };
        m.thrust_feedforward[0] = 3.0;
        m.thrust_feedforward[1] = 4.0;
        m.modal_target[1] = 0.01;
        m
    }

    #[test]
    fn rvm_gate_rejects_by_reason_and_falls_back_after_the_timeout() {
        let cfg = RvmGateConfig {
            max_age: 0.1,
            timeout: 0.2,
            max_thrust: 10.0,
        };
        assert!(RvmSetpointGate::new(cfg, 0, 2).is_err());
        assert!(RvmSetpointGate::new(cfg, 2, MAX_MODES + 1).is_err());
        let mut gate = RvmSetpointGate::new(cfg, 2, 2).unwrap();
        let t0 = 10_000_000_000u64;
        assert_eq!(gate.status(t0), ControllerStatus::Waiting);
        assert_eq!(gate.setpoint(ControllerStatus::Waiting), None);
        assert!(gate.offer(&msg(1, t0), t0).is_ok());
        assert!(matches!(
            gate.offer(&msg(1, t0), t0),
            Err(Rejection::Sequence { last: 1 })
        ));
        assert!(matches!(
            gate.offer(&msg(2, t0 - 150_000_000), t0),
            Err(Rejection::Stale { .. })
        ));
        // Three modules for a two-module bar.
        let mut wrong = msg(3, t0);
        wrong.module_count = 3;
        assert!(matches!(
            gate.offer(&wrong, t0),
            Err(Rejection::Invalid(Error::WrongLength {
                expected: 2,
                got: 3,
                ..
            }))
        ));
        // Within the sender's max_thrust (50 N) but beyond the receiver's 10 N.
        let mut strong = msg(4, t0);
        strong.thrust_feedforward[1] = 12.0;
        assert!(matches!(
            gate.offer(&strong, t0),
            Err(Rejection::Invalid(Error::OutOfLimits { index: 1, .. }))
        ));
        // Non-finite.
        let mut nan = msg(5, t0);
        nan.modal_target[0] = f64::NAN;
        assert!(matches!(gate.offer(&nan, t0), Err(Rejection::Invalid(_))));
        let c = *gate.counters();
        assert_eq!(
            (
                c.received,
                c.accepted,
                c.rejected_sequence,
                c.rejected_stale,
                c.rejected_invalid
            ),
            (6, 1, 1, 1, 3)
        );
        // Nothing refused was applied: the last setpoint is the first one.
        assert_eq!(gate.last(), Some(&msg(1, t0)));
        assert_eq!(gate.status(t0 + 100_000_000), ControllerStatus::Tracking);
        assert_eq!(gate.setpoint(ControllerStatus::Tracking), Some(msg(1, t0)));
        assert_eq!(
            gate.status(t0 + 300_000_000),
            ControllerStatus::HoverTimeout
        );
        assert_eq!(gate.counters().timeouts, 1);
        let safe = gate.setpoint(ControllerStatus::HoverTimeout).unwrap();
        assert_eq!(safe.thrust_feedforward, msg(1, t0).thrust_feedforward);
        assert_eq!(safe.modal_target, [0.0; MAX_MODES]);
        assert_eq!(safe.gain_scale, 1.0);
    }
}
