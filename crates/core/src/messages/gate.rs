//! The receiver's safety rules for setpoints that arrive from another process: validation,
//! maximum age, strictly increasing sequence numbers, and a timeout after which the last valid
//! pose is held (hover). Pure flight logic: time comes in as monotonic nanoseconds, so the gate
//! is tested without shared memory and runs on the flight computer as it does in `serve`.

use core::fmt;

use crate::control::pose::PoseSetpoint;
use crate::messages::{
    ControllerStatus, MessageHeader, PoseSetpointMsg, SetpointCounters, SetpointLimits,
};
use crate::multilink::params::RobotParams;

/// Why [`SetpointGate`] refused a setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// `validate()` failed (the core's error names the field).
    Invalid(crate::Error),
    /// Older than the maximum age, or stamped in the future \[s\] (age, negative = future).
    Stale {
        /// Age at receipt \[s\].
        age: f64,
    },
    /// Sequence number not above the last accepted one.
    Sequence {
        /// Sequence number of the last accepted setpoint.
        last: u64,
    },
}

impl Rejection {
    /// Short reason: `invalid`, `stale`, `sequence`.
    pub fn reason(&self) -> &'static str {
        match self {
            Rejection::Invalid(_) => "invalid",
            Rejection::Stale { .. } => "stale",
            Rejection::Sequence { .. } => "sequence",
        }
    }
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::Invalid(e) => write!(f, "invalid: {e}"),
            Rejection::Stale { age } => write!(f, "stale: age {age:.3} s"),
            Rejection::Sequence { last } => {
                write!(f, "sequence: not above the last accepted {last}")
            }
        }
    }
}

/// Settings of [`SetpointGate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GateConfig {
    /// Setpoints older than this at receipt are rejected \[s\].
    pub max_age: f64,
    /// Without an accepted setpoint for this long the controller holds the last valid pose \[s\].
    pub timeout: f64,
    /// Limits of `validate()`.
    pub limits: SetpointLimits,
}

impl Default for GateConfig {
    fn default() -> Self {
        Self {
            max_age: 0.5,
            timeout: 0.5,
            limits: SetpointLimits::default(),
        }
    }
}

/// Future timestamps up to this much are clock jitter, not an error \[ns\].
const FUTURE_TOLERANCE_NS: u64 = 1_000_000;

/// The rules every gate shares, whatever the message: counting by reason, maximum age,
/// strictly increasing sequence numbers, the timeout (used by [`SetpointGate`] and by the RVM
/// bar's gate).
#[derive(Debug, Clone, Default)]
pub(crate) struct Admission {
    counters: SetpointCounters,
    last_sequence: Option<u64>,
    last_receipt_ns: u64,
    timed_out: bool,
}

impl Admission {
    /// Decides on a message with `header` whose own checks gave `validation`, received at
    /// `now_ns`; counts the decision.
    pub(crate) fn offer(
        &mut self,
        header: &MessageHeader,
        validation: Result<(), crate::Error>,
        max_age: f64,
        now_ns: u64,
    ) -> Result<(), Rejection> {
        self.counters.received += 1;
        let result = validation
            .map_err(Rejection::Invalid)
            .and_then(|()| self.check(header, max_age, now_ns));
        match result {
            Ok(()) => {
                self.counters.accepted += 1;
                self.counters.last_accepted_sequence = header.sequence;
                self.last_sequence = Some(header.sequence);
                self.last_receipt_ns = now_ns;
                self.timed_out = false;
            }
            Err(r) => {
                match r {
                    Rejection::Invalid(_) => self.counters.rejected_invalid += 1,
                    Rejection::Stale { .. } => self.counters.rejected_stale += 1,
                    Rejection::Sequence { .. } => self.counters.rejected_sequence += 1,
                }
                self.counters.last_rejected_sequence = header.sequence;
            }
        }
        result
    }

    fn check(&self, header: &MessageHeader, max_age: f64, now_ns: u64) -> Result<(), Rejection> {
        let ts = header.timestamp_ns;
        if ts > now_ns.saturating_add(FUTURE_TOLERANCE_NS) {
            return Err(Rejection::Stale {
                age: -((ts - now_ns) as f64) * 1e-9,
            });
        }
        let age = now_ns.saturating_sub(ts) as f64 * 1e-9;
        if age > max_age {
            return Err(Rejection::Stale { age });
        }
        if let Some(last) = self.last_sequence {
            if header.sequence <= last {
                return Err(Rejection::Sequence { last });
            }
        }
        Ok(())
    }

    /// The status at `now_ns` with `timeout` \[s\]; counts a timeout once when it fires.
    pub(crate) fn status(&mut self, now_ns: u64, timeout: f64) -> ControllerStatus {
        if self.last_sequence.is_none() {
            return ControllerStatus::Waiting;
        }
        if self.since_last(now_ns) > timeout {
            if !self.timed_out {
                self.timed_out = true;
                self.counters.timeouts += 1;
            }
            ControllerStatus::HoverTimeout
        } else {
            ControllerStatus::Tracking
        }
    }

    /// Seconds since the last accepted message at `now_ns` (−1 before the first).
    pub(crate) fn since_last(&self, now_ns: u64) -> f64 {
        match self.last_sequence {
            Some(_) => now_ns.saturating_sub(self.last_receipt_ns) as f64 * 1e-9,
            None => -1.0,
        }
    }

    /// The counters.
    pub(crate) fn counters(&self) -> &SetpointCounters {
        &self.counters
    }
}

/// The receiver's safety rules for setpoints: validation, maximum age, strictly increasing
/// sequence numbers, and a timeout after which the last valid pose is held (hover).
#[derive(Debug, Clone)]
pub struct SetpointGate<const N: usize> {
    config: GateConfig,
    params: Option<RobotParams<N>>,
    admission: Admission,
    last: Option<PoseSetpointMsg>,
}

impl<const N: usize> SetpointGate<N> {
    /// A gate with `config`; with `params`, joint targets are checked against its limits.
    pub fn new(config: GateConfig, params: Option<RobotParams<N>>) -> Self {
        Self {
            config,
            params,
            admission: Admission::default(),
            last: None,
        }
    }

    /// Checks `msg` received at `now_ns` (monotonic): accepted ones become the last valid
    /// setpoint; rejected ones are counted by reason.
    pub fn offer(&mut self, msg: &PoseSetpointMsg, now_ns: u64) -> Result<(), Rejection> {
        let validation = match &self.params {
            Some(p) => msg.validate_for(p, &self.config.limits),
            None => msg.validate_with(&self.config.limits),
        };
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
    pub fn last(&self) -> Option<&PoseSetpointMsg> {
        self.last.as_ref()
    }

    /// The counters.
    pub fn counters(&self) -> &SetpointCounters {
        self.admission.counters()
    }

    /// The setpoint to track at `status`: the last accepted one while tracking; after a
    /// timeout its pose with zero velocities and no feed-forward (hover where it was told to
    /// be); `None` while waiting.
    pub fn setpoint(&self, status: ControllerStatus) -> Option<PoseSetpoint> {
        let msg = self.last.as_ref()?;
        let sp = msg.to_pose_setpoint(&self.config.limits).ok()?;
        Some(match status {
            ControllerStatus::HoverTimeout => PoseSetpoint {
                position: sp.position,
                attitude: sp.attitude,
                ..PoseSetpoint::default()
            },
            _ => sp,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    //! The gate's rules, each triggered on its own and counted under its own reason.
    use super::*;
    use crate::messages::{MessageHeader, MessageKind, FLAG_JOINT_TARGETS};
    use crate::multilink::quad::DRAGON_QUAD;

    fn msg(seq: u64, ts: u64) -> PoseSetpointMsg {
        PoseSetpointMsg {
            header: MessageHeader::new(MessageKind::PoseSetpoint, seq, ts),
            link_count: 4,
            position: [0.0, 0.0, 1.0],
            ..PoseSetpointMsg::default()
        }
    }

    #[test]
    fn gate_rejects_by_reason_and_times_out_to_hover() {
        let cfg = GateConfig {
            max_age: 0.1,
            timeout: 0.2,
            ..GateConfig::default()
        };
        let mut gate = SetpointGate::<4>::new(cfg, Some(DRAGON_QUAD));
        let t0 = 10_000_000_000u64;
        assert_eq!(gate.status(t0), ControllerStatus::Waiting);
        assert!(gate.offer(&msg(1, t0), t0).is_ok());
        // Backwards and repeated sequence numbers.
        assert!(matches!(
            gate.offer(&msg(1, t0), t0),
            Err(Rejection::Sequence { last: 1 })
        ));
        // 0.15 s old with a 0.1 s maximum age.
        assert!(matches!(
            gate.offer(&msg(2, t0 - 150_000_000), t0),
            Err(Rejection::Stale { .. })
        ));
        // Joint target beyond the model's limit.
        let mut bad = msg(3, t0);
        bad.flags = FLAG_JOINT_TARGETS;
        bad.joint_pitch[0] = 3.0;
        assert!(matches!(
            gate.offer(&bad, t0),
            Err(Rejection::Invalid(crate::Error::OutOfLimits { .. }))
        ));
        let mut v = msg(4, t0);
        v.velocity = [0.5, 0.0, 0.0];
        assert!(gate.offer(&v, t0).is_ok());
        let c = *gate.counters();
        assert_eq!(
            (
                c.received,
                c.accepted,
                c.rejected_sequence,
                c.rejected_stale,
                c.rejected_invalid
            ),
            (5, 2, 1, 1, 1)
        );
        assert_eq!(c.last_accepted_sequence, 4);
        assert_eq!(gate.status(t0 + 100_000_000), ControllerStatus::Tracking);
        let tracking = gate.setpoint(ControllerStatus::Tracking).unwrap();
        assert_eq!(tracking.velocity.x, 0.5);
        assert_eq!(
            gate.status(t0 + 300_000_000),
            ControllerStatus::HoverTimeout
        );
        assert_eq!(
            gate.status(t0 + 400_000_000),
            ControllerStatus::HoverTimeout
        );
        assert_eq!(gate.counters().timeouts, 1);
        let hover = gate.setpoint(ControllerStatus::HoverTimeout).unwrap();
        assert_eq!(hover.velocity, nalgebra::Vector3::zeros());
        assert_eq!(hover.position, nalgebra::Vector3::new(0.0, 0.0, 1.0));
    }
}
