//! Setpoints and state between processes over iceoryx2 (zero-copy shared memory, no broker).
//!
//! Services, per robot name `R` (letters, digits, `-`, `_`):
//!
//! * `aerolink/R/setpoint`: publish-subscribe of [`PoseSetpointMsg`] plus an event service of the
//!   same name that a publisher notifies after each sample, so a receiver sleeps in
//!   [`MessageSubscriber::wait`] instead of polling. No safe overflow: a full buffer either
//!   blocks a [`Delivery::Reliable`] publisher until the receiver has taken samples (nothing is
//!   lost) or drops the new sample of a [`Delivery::Latest`] one.
//! * `aerolink/R/state`: publish-subscribe of [`StateSample`] (+ event), with safe overflow and a
//!   history of one, so that a monitor that falls behind never slows the controller down and a
//!   late subscriber gets the latest state at once.
//!
//! Messages travel as they are (the core's `#[repr(C)]` structs inside the transparent wrapper
//! [`Wire`], which carries iceoryx2's `ZeroCopySend`; the core has no iceoryx2 dependency).
//! Sample timestamps are `CLOCK_MONOTONIC` nanoseconds ([`monotonic_ns`]), shared by every
//! process of the machine.
//!
//! [`SetpointGate`] implements the safety rules of a receiver: a setpoint that fails
//! `validate()`, is older than a maximum age or does not advance the sequence number is
//! rejected and counted by reason; when setpoints stop for longer than a timeout the controller
//! holds the last valid pose (hover) and the state says so. [`serve`] runs a simulated robot
//! with the core's controller behind these services (the `aerolink serve` command).

use std::cell::RefCell;
use std::fmt;
use std::io::Write;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::messages::{
    ControllerStatus, MessageHeader, MessageKind, PoseSetpointMsg, RvmSetpoint, RvmState,
    SetpointCounters, SetpointLimits, StateSample,
};
use aerolink_core::multilink::params::RobotParams;
use aerolink_core::multilink::RobotModel;
use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::{
    ipc, BackpressureStrategy, NodeBuilder, NodeName, PortFactory as _, ServiceName,
    SignalHandlingMode, ZeroCopySend,
};
use nalgebra::UnitQuaternion;

use crate::controller::{ControllerError, ControllerOutput};
use crate::scenarios::{
    run_scenario_with_source, CoreFlightController, Scenario, ScenarioOptions, ScenarioSummary,
    SetpointSource,
};
use crate::sensors::SensorReadings;
use crate::simulation::{SimObserver, Simulation};
use crate::SimError;

/// Nanoseconds of `CLOCK_MONOTONIC`: the clock every message timestamp uses (one clock for all
/// processes of a machine).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if rc != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// Lowers iceoryx2's log output to errors (unless `IOX2_LOG_LEVEL` says otherwise): a peer
/// that died is reported by this module, not by iceoryx2's warnings.
pub fn quiet_logs() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
}

/// An error of the IPC layer: what failed, with iceoryx2's reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IpcError(pub String);

impl fmt::Display for IpcError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for IpcError {}

fn ipc_err(what: &str, e: impl fmt::Debug) -> IpcError {
    IpcError(format!("{what}: {e:?}"))
}

/// A core message in shared memory: `#[repr(transparent)]`, so its layout is the core's
/// `#[repr(C)]` struct; it exists only to carry iceoryx2's `ZeroCopySend`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Wire<M>(pub M);

/// The core messages that travel over iceoryx2, each with its service suffix.
pub trait WireMessage: Copy + fmt::Debug + 'static + private::Sealed {
    /// Last part of the service name, `aerolink/<robot>/<SUFFIX>`.
    const SUFFIX: &'static str;
    /// Whether the service keeps the newest samples when a receiver falls behind (state) or
    /// applies the publisher's backpressure (setpoints).
    const SAFE_OVERFLOW: bool;
    /// Samples kept for late subscribers.
    const HISTORY: usize;
    /// Header of the message.
    fn header(&self) -> &MessageHeader;
}

mod private {
    pub trait Sealed {}
}

macro_rules! wire_message {
    ($ty:ty, $name:literal, $suffix:literal, $overflow:expr, $history:expr) => {
        // SAFETY: `$ty` is a `#[repr(C)]` struct of integers and `f64` arrays only (no pointers,
        // references or handles), and `Wire` is `#[repr(transparent)]`; the type name is fixed
        // and versioned so that every process (and language) agrees on it.
        unsafe impl ZeroCopySend for Wire<$ty> {
            unsafe fn type_name() -> &'static str {
                $name
            }
        }
        impl private::Sealed for $ty {}
        impl WireMessage for $ty {
            const SUFFIX: &'static str = $suffix;
            const SAFE_OVERFLOW: bool = $overflow;
            const HISTORY: usize = $history;
            fn header(&self) -> &MessageHeader {
                &self.header
            }
        }
    };
}

wire_message!(
    PoseSetpointMsg,
    "aerolink.PoseSetpointMsg.v1",
    "setpoint",
    false,
    0
);
wire_message!(StateSample, "aerolink.StateSample.v1", "state", true, 1);
wire_message!(
    RvmSetpoint,
    "aerolink.RvmSetpoint.v1",
    "rvm-setpoint",
    false,
    0
);
wire_message!(RvmState, "aerolink.RvmState.v1", "rvm-state", true, 1);

/// Buffer of each subscriber \[samples\].
pub const SUBSCRIBER_BUFFER: usize = 256;

/// Checks a robot name: 1–64 characters of `A–Z a–z 0–9 - _`.
pub fn check_robot_name(robot: &str) -> Result<(), IpcError> {
    let ok = !robot.is_empty()
        && robot.len() <= 64
        && robot
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(IpcError(format!(
            "robot name {robot:?}: use 1–64 characters of A–Z, a–z, 0–9, '-', '_'"
        )))
    }
}

/// The service name `aerolink/<robot>/<suffix>`.
pub fn service_name(robot: &str, suffix: &str) -> Result<ServiceName, IpcError> {
    check_robot_name(robot)?;
    let name = format!("aerolink/{robot}/{suffix}");
    ServiceName::new(&name).map_err(|e| ipc_err(&format!("service name {name}"), e))
}

/// An iceoryx2 node of this process (signal handling left to the program).
pub struct IpcNode {
    node: Node<ipc::Service>,
}

impl IpcNode {
    /// A node named `aerolink-<role>-<pid>` (iceoryx2's log lowered by [`quiet_logs`]).
    pub fn new(role: &str) -> Result<Self, IpcError> {
        quiet_logs();
        let name = format!("aerolink-{role}-{}", std::process::id());
        let name = NodeName::new(&name).map_err(|e| ipc_err("node name", e))?;
        let node = NodeBuilder::new()
            .name(&name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| ipc_err("iceoryx2 node", e))?;
        Ok(Self { node })
    }

    /// Removes the resources of nodes whose process died (e.g. a killed publisher); returns how
    /// many were cleaned up.
    pub fn cleanup_dead_nodes(&self) -> u64 {
        self.node.try_cleanup_dead_nodes().cleanups
    }

    /// The iceoryx2 node.
    pub fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }
}

type PubSubFactory<M> =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Wire<M>, ()>;
type EventFactory = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

fn open_services<M: WireMessage>(
    node: &IpcNode,
    robot: &str,
) -> Result<(PubSubFactory<M>, EventFactory), IpcError>
where
    Wire<M>: ZeroCopySend,
{
    let name = service_name(robot, M::SUFFIX)?;
    let pubsub = node
        .node
        .service_builder(&name)
        .publish_subscribe::<Wire<M>>()
        .max_publishers(8)
        .max_subscribers(8)
        .max_nodes(32)
        .subscriber_max_buffer_size(SUBSCRIBER_BUFFER)
        .history_size(M::HISTORY)
        .enable_safe_overflow(M::SAFE_OVERFLOW)
        .open_or_create()
        .map_err(|e| ipc_err(&format!("service {name}"), e))?;
    let event = node
        .node
        .service_builder(&name)
        .event()
        .max_notifiers(8)
        .max_listeners(8)
        .max_nodes(32)
        .open_or_create()
        .map_err(|e| ipc_err(&format!("event service {name}"), e))?;
    Ok((pubsub, event))
}

/// What a publisher does when a receiver's buffer is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Wait until the receiver has taken samples: nothing is lost. A receiver that takes
    /// nothing for [`RELIABLE_GIVE_UP`] (stalled or dead) is given up on and
    /// [`MessagePublisher::publish`] returns an error; later samples that find its buffer full
    /// fail at once, so a dead peer never blocks the publisher for good
    /// ([`IpcNode::cleanup_dead_nodes`] then removes its port). For setpoint streams that must
    /// arrive complete.
    Reliable,
    /// Drop the new sample: the publisher never waits.
    Latest,
}

/// How long a [`Delivery::Reliable`] publisher waits for a full receiver before giving up on
/// the sample (and reporting an error).
pub const RELIABLE_GIVE_UP: Duration = Duration::from_secs(1);

/// Publishes messages of type `M` for one robot: loan, write in place, send, notify.
pub struct MessagePublisher<M: WireMessage>
where
    Wire<M>: ZeroCopySend,
{
    service: PubSubFactory<M>,
    publisher: Publisher<ipc::Service, Wire<M>, ()>,
    notifier: Notifier<ipc::Service>,
    delivery: Delivery,
}

impl<M: WireMessage> MessagePublisher<M>
where
    Wire<M>: ZeroCopySend,
{
    /// A publisher on `aerolink/<robot>/<M::SUFFIX>`.
    pub fn new(node: &IpcNode, robot: &str, delivery: Delivery) -> Result<Self, IpcError> {
        let (service, event) = open_services::<M>(node, robot)?;
        let strategy = match delivery {
            Delivery::Reliable => BackpressureStrategy::RetryUntilDelivered,
            Delivery::Latest => BackpressureStrategy::DiscardData,
        };
        let mut builder = service.publisher_builder().backpressure_strategy(strategy);
        if delivery == Delivery::Reliable {
            // Receivers given up on once are not waited for again while their buffer is full.
            let given_up = std::sync::Mutex::new(Vec::<u128>::new());
            builder = builder.set_backpressure_handler(move |info: &BackpressureInfo| {
                let Ok(mut given_up) = given_up.lock() else {
                    return BackpressureAction::DiscardDataAndFail;
                };
                if given_up.contains(&info.receiver_port_id) {
                    BackpressureAction::DiscardDataAndFail
                } else if info.elapsed_time < RELIABLE_GIVE_UP {
                    BackpressureAction::Retry
                } else {
                    given_up.push(info.receiver_port_id);
                    BackpressureAction::DiscardDataAndFail
                }
            });
        }
        let publisher = builder.create().map_err(|e| ipc_err("publisher", e))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(|e| ipc_err("notifier", e))?;
        Ok(Self {
            service,
            publisher,
            notifier,
            delivery,
        })
    }

    /// Sends `message` (written straight into a loaned shared-memory sample) and wakes the
    /// receivers; returns the number of receivers it was delivered to.
    ///
    /// A [`Delivery::Reliable`] publisher sends again while the sample reached no receiver
    /// although one is connected (iceoryx2 drops a sample silently when the receiver has just
    /// freed buffer space but not yet returned the samples it took), for up to
    /// [`RELIABLE_GIVE_UP`]; with several receivers a partial delivery is not repeated.
    pub fn publish(&self, message: &M) -> Result<usize, IpcError> {
        let start = Instant::now();
        loop {
            let sample = self
                .publisher
                .loan_uninit()
                .map_err(|e| ipc_err("loan", e))?;
            let sample = sample.write_payload(Wire(*message));
            let delivered = sample.send().map_err(|e| ipc_err("send", e))?;
            self.notifier.notify().map_err(|e| ipc_err("notify", e))?;
            if delivered > 0
                || self.delivery == Delivery::Latest
                || self.subscribers() == 0
                || start.elapsed() > RELIABLE_GIVE_UP
            {
                return Ok(delivered);
            }
            std::thread::yield_now();
        }
    }

    /// Number of subscribers connected to the service.
    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// Receives messages of type `M` for one robot; [`Self::wait`] sleeps until a publisher
/// notifies (no busy polling).
pub struct MessageSubscriber<M: WireMessage>
where
    Wire<M>: ZeroCopySend,
{
    subscriber: Subscriber<ipc::Service, Wire<M>, ()>,
    listener: Listener<ipc::Service>,
}

impl<M: WireMessage> MessageSubscriber<M>
where
    Wire<M>: ZeroCopySend,
{
    /// A subscriber on `aerolink/<robot>/<M::SUFFIX>` (with the service's history, if any).
    pub fn new(node: &IpcNode, robot: &str) -> Result<Self, IpcError> {
        let (service, event) = open_services::<M>(node, robot)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(SUBSCRIBER_BUFFER)
            .history_request(M::HISTORY)
            .create()
            .map_err(|e| ipc_err("subscriber", e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| ipc_err("listener", e))?;
        Ok(Self {
            subscriber,
            listener,
        })
    }

    /// The next message, if any (copied out of the shared-memory sample, which is released).
    pub fn try_receive(&self) -> Result<Option<M>, IpcError> {
        Ok(self
            .subscriber
            .receive()
            .map_err(|e| ipc_err("receive", e))?
            .map(|s| s.payload().0))
    }

    /// Calls `f` on the next message in place (no copy), if any; returns whether there was one.
    pub fn receive_with(&self, f: impl FnOnce(&M)) -> Result<bool, IpcError> {
        match self
            .subscriber
            .receive()
            .map_err(|e| ipc_err("receive", e))?
        {
            Some(sample) => {
                f(&sample.payload().0);
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Sleeps until a publisher notifies or `timeout` passes; returns whether notified. A
    /// signal (Ctrl-C) ends the sleep early as "not notified": the caller's stop flag decides.
    pub fn wait(&self, timeout: Duration) -> Result<bool, IpcError> {
        match self.listener.timed_wait(|_| {}, timeout) {
            Ok(n) => Ok(n > 0),
            Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(false),
            Err(e) => Err(ipc_err("wait", e)),
        }
    }

    /// Takes pending notifications without sleeping.
    pub fn clear_notifications(&self) -> Result<(), IpcError> {
        self.listener
            .try_wait(|_| {})
            .map_err(|e| ipc_err("wait", e))?;
        Ok(())
    }

    /// Waits up to `timeout` for the next message: returns at once when one is queued,
    /// otherwise sleeps on the event until a publisher notifies.
    pub fn receive_timeout(&self, timeout: Duration) -> Result<Option<M>, IpcError> {
        // `None`: a timeout beyond the clock's range, i.e. no deadline.
        let deadline = Instant::now().checked_add(timeout);
        loop {
            if let Some(m) = self.try_receive()? {
                return Ok(Some(m));
            }
            let left = match deadline {
                Some(d) => {
                    let now = Instant::now();
                    if now >= d {
                        return Ok(None);
                    }
                    d - now
                }
                None => timeout,
            };
            // Bounded sleeps so that a sample sent without a notification is still seen.
            self.wait(left.min(Duration::from_millis(50)))?;
        }
    }
}

/// Publisher of [`PoseSetpointMsg`].
pub type SetpointPublisher = MessagePublisher<PoseSetpointMsg>;
/// Subscriber of [`PoseSetpointMsg`].
pub type SetpointSubscriber = MessageSubscriber<PoseSetpointMsg>;
/// Publisher of [`StateSample`].
pub type StatePublisher = MessagePublisher<StateSample>;
/// Subscriber of [`StateSample`].
pub type StateSubscriber = MessageSubscriber<StateSample>;

/// Why [`SetpointGate`] refused a setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// `validate()` failed (the core's error names the field).
    Invalid(aerolink_core::Error),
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

/// The receiver's safety rules for setpoints: validation, maximum age, strictly increasing
/// sequence numbers, and a timeout after which the last valid pose is held (hover).
#[derive(Debug, Clone)]
pub struct SetpointGate<const N: usize> {
    config: GateConfig,
    params: Option<RobotParams<N>>,
    counters: SetpointCounters,
    last: Option<PoseSetpointMsg>,
    last_receipt_ns: u64,
    timed_out: bool,
}

impl<const N: usize> SetpointGate<N> {
    /// A gate with `config`; with `params`, joint targets are checked against its limits.
    pub fn new(config: GateConfig, params: Option<RobotParams<N>>) -> Self {
        Self {
            config,
            params,
            counters: SetpointCounters::default(),
            last: None,
            last_receipt_ns: 0,
            timed_out: false,
        }
    }

    /// Checks `msg` received at `now_ns` (monotonic): accepted ones become the last valid
    /// setpoint; rejected ones are counted by reason.
    pub fn offer(&mut self, msg: &PoseSetpointMsg, now_ns: u64) -> Result<(), Rejection> {
        self.counters.received += 1;
        let result = self.check(msg, now_ns);
        match result {
            Ok(()) => {
                self.counters.accepted += 1;
                self.counters.last_accepted_sequence = msg.header.sequence;
                self.last = Some(*msg);
                self.last_receipt_ns = now_ns;
                self.timed_out = false;
            }
            Err(r) => {
                match r {
                    Rejection::Invalid(_) => self.counters.rejected_invalid += 1,
                    Rejection::Stale { .. } => self.counters.rejected_stale += 1,
                    Rejection::Sequence { .. } => self.counters.rejected_sequence += 1,
                }
                self.counters.last_rejected_sequence = msg.header.sequence;
            }
        }
        result
    }

    fn check(&self, msg: &PoseSetpointMsg, now_ns: u64) -> Result<(), Rejection> {
        match &self.params {
            Some(p) => msg.validate_for(p, &self.config.limits),
            None => msg.validate_with(&self.config.limits),
        }
        .map_err(Rejection::Invalid)?;
        let ts = msg.header.timestamp_ns;
        if ts > now_ns.saturating_add(FUTURE_TOLERANCE_NS) {
            return Err(Rejection::Stale {
                age: -((ts - now_ns) as f64) * 1e-9,
            });
        }
        let age = now_ns.saturating_sub(ts) as f64 * 1e-9;
        if age > self.config.max_age {
            return Err(Rejection::Stale { age });
        }
        if let Some(last) = &self.last {
            if msg.header.sequence <= last.header.sequence {
                return Err(Rejection::Sequence {
                    last: last.header.sequence,
                });
            }
        }
        Ok(())
    }

    /// The status at `now_ns`; counts a timeout once when it fires.
    pub fn status(&mut self, now_ns: u64) -> ControllerStatus {
        if self.last.is_none() {
            return ControllerStatus::Waiting;
        }
        if self.since_last(now_ns) > self.config.timeout {
            if !self.timed_out {
                self.timed_out = true;
                self.counters.timeouts += 1;
            }
            ControllerStatus::HoverTimeout
        } else {
            ControllerStatus::Tracking
        }
    }

    /// Seconds since the last accepted setpoint at `now_ns` (−1 before the first).
    pub fn since_last(&self, now_ns: u64) -> f64 {
        match self.last {
            Some(_) => now_ns.saturating_sub(self.last_receipt_ns) as f64 * 1e-9,
            None => -1.0,
        }
    }

    /// The last accepted setpoint.
    pub fn last(&self) -> Option<&PoseSetpointMsg> {
        self.last.as_ref()
    }

    /// The counters.
    pub fn counters(&self) -> &SetpointCounters {
        &self.counters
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

/// Pacing of [`serve`] against the wall clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// As fast as the simulation runs.
    Unpaced,
    /// `factor` simulated seconds per wall second (1 = real time).
    RealTimeFactor(f64),
}

/// Settings of [`serve`].
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Robot name of the services.
    pub robot: String,
    /// Pacing against the wall clock.
    pub pacing: Pacing,
    /// Gate settings (max age, timeout, limits).
    pub gate: GateConfig,
    /// Wait up to this long (wall time) for a first valid setpoint before the simulation
    /// starts, publishing `waiting` states meanwhile; `None` = start at once.
    pub wait_for_setpoint: Option<f64>,
    /// Write one JSON line per received setpoint (sequence, decision, reason) to this file.
    pub journal: Option<PathBuf>,
}

struct Bridge {
    node: IpcNode,
    setpoints: SetpointSubscriber,
    state: StatePublisher,
    gate: SetpointGate<4>,
    config: ServeConfig,
    journal: Option<std::io::BufWriter<std::fs::File>>,
    wall_start: Option<Instant>,
    state_sequence: u64,
    status: ControllerStatus,
    last_cleanup: Instant,
    setpoint_in_use: PoseSetpoint,
    error: Option<String>,
    /// Stop request (Ctrl-C): ends the waits early so that the run can stop.
    stop: Option<Arc<AtomicBool>>,
}

impl Bridge {
    fn drain(&mut self) -> Result<(), IpcError> {
        while let Some(msg) = self.setpoints.try_receive()? {
            let now = monotonic_ns();
            let result = self.gate.offer(&msg, now);
            if let Some(j) = self.journal.as_mut() {
                let line = match &result {
                    Ok(()) => format!(
                        "{{\"sequence\":{},\"decision\":\"accepted\"}}",
                        msg.header.sequence
                    ),
                    Err(r) => serde_json::json!({
                        "sequence": msg.header.sequence,
                        "decision": r.reason(),
                        "why": r.to_string(),
                    })
                    .to_string(),
                };
                writeln!(j, "{line}").map_err(|e| ipc_err("journal", e))?;
            }
        }
        Ok(())
    }

    fn maybe_cleanup(&mut self) {
        if self.last_cleanup.elapsed() > Duration::from_millis(500) {
            self.node.cleanup_dead_nodes();
            self.last_cleanup = Instant::now();
        }
    }

    /// Receives until the wall clock reaches `deadline` (sleeping on the event in between).
    fn receive_until(&mut self, deadline: Option<Instant>) -> Result<(), IpcError> {
        loop {
            self.drain()?;
            let Some(deadline) = deadline else {
                return Ok(());
            };
            if self.stop_requested() {
                return Ok(());
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(());
            }
            self.setpoints
                .wait((deadline - now).min(Duration::from_millis(20)))?;
        }
    }

    fn stop_requested(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }

    fn publish_state(&mut self, sample: &mut StateSample) -> Result<(), IpcError> {
        self.state_sequence += 1;
        let now = monotonic_ns();
        sample.header = MessageHeader::new(MessageKind::StateSample, self.state_sequence, now);
        sample.status = self.status as u32;
        sample.counters = *self.gate.counters();
        sample.since_last_setpoint = self.gate.since_last(now);
        sample.set_setpoint(&self.setpoint_in_use);
        self.state.publish(sample)?;
        Ok(())
    }

    fn wait_for_first(&mut self, wait: f64) -> Result<(), IpcError> {
        let start = Instant::now();
        let mut sample = StateSample::default();
        while self.gate.last().is_none()
            && start.elapsed().as_secs_f64() < wait
            && !self.stop_requested()
        {
            self.publish_state(&mut sample)?;
            self.receive_until(Some(Instant::now() + Duration::from_millis(20)))?;
        }
        Ok(())
    }
}

struct SharedBridge(Rc<RefCell<Bridge>>);

impl SetpointSource<4> for SharedBridge {
    fn before_control(
        &mut self,
        time: f64,
        controller: &mut CoreFlightController<4>,
    ) -> Result<(), ControllerError> {
        let mut b = self.0.borrow_mut();
        if b.wall_start.is_none() {
            b.setpoint_in_use = *controller.setpoint();
            if let Some(wait) = b.config.wait_for_setpoint {
                b.wait_for_first(wait)?;
            }
            b.wall_start = Some(Instant::now());
        }
        let deadline = match (b.config.pacing, b.wall_start) {
            // A deadline beyond the clock's range (a tiny factor) waits until a stop request.
            (Pacing::RealTimeFactor(f), Some(start)) if f > 0.0 => Some(
                Duration::try_from_secs_f64(time / f)
                    .ok()
                    .and_then(|d| start.checked_add(d))
                    .unwrap_or_else(|| Instant::now() + Duration::from_secs(86_400 * 365)),
            ),
            _ => None,
        };
        b.receive_until(deadline)?;
        b.maybe_cleanup();
        let now = monotonic_ns();
        b.status = b.gate.status(now);
        if let Some(sp) = b.gate.setpoint(b.status) {
            controller.set_setpoint(sp);
            b.setpoint_in_use = sp;
            if let Some(msg) = b.gate.last().copied() {
                if let Ok(Some(q)) = msg.joint_targets::<4>() {
                    controller.set_joint_goal(time, q);
                }
                if b.status == ControllerStatus::Tracking {
                    controller.set_internal_forces(msg.internal_forces::<4>());
                } else {
                    controller.set_internal_forces([nalgebra::Vector3::zeros(); 4]);
                }
            }
        }
        Ok(())
    }
}

impl SimObserver<4> for SharedBridge {
    fn on_control(
        &mut self,
        sim: &Simulation<4>,
        _sensors: &SensorReadings<4>,
        _output: &ControllerOutput<4>,
    ) -> Result<(), SimError> {
        let mut b = self.0.borrow_mut();
        let mut s = StateSample {
            time: sim.time(),
            ..StateSample::default()
        };
        let pose = sim.root_pose();
        let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        s.root_position = v3(&pose.translation.vector);
        let q: UnitQuaternion<f64> = pose.rotation;
        s.root_attitude = [q.w, q.i, q.j, q.k];
        let (v, w) = sim.root_twist();
        s.root_velocity = v3(&v);
        s.root_angular_velocity = v3(&w);
        let (cog, cog_v) = sim.cog();
        s.cog_position = v3(&cog);
        s.cog_velocity = v3(&cog_v);
        let js = sim.joint_state();
        s.set_joints(&js.q, &js.phi, &js.theta, sim.thrust())
            .map_err(SimError::Core)?;
        if let Err(e) = b.publish_state(&mut s) {
            b.error.get_or_insert(e.to_string());
        }
        Ok(())
    }

    fn on_finish(
        &mut self,
        sim: &Simulation<4>,
        report: &crate::simulation::RunReport,
    ) -> Result<(), SimError> {
        let mut b = self.0.borrow_mut();
        if !matches!(
            report.outcome,
            crate::simulation::RunOutcome::Completed | crate::simulation::RunOutcome::Interrupted
        ) {
            b.status = ControllerStatus::Failed;
            let mut s = StateSample {
                time: sim.time(),
                ..StateSample::default()
            };
            let _ = b.publish_state(&mut s);
        }
        if let Some(j) = b.journal.as_mut() {
            j.flush().map_err(SimError::Io)?;
        }
        Ok(())
    }
}

/// What [`serve`] returns: the scenario summary and the final setpoint counters.
#[derive(Debug, Clone)]
pub struct ServeReport {
    /// Summary of the flight.
    pub summary: ScenarioSummary,
    /// Setpoint counters at the end.
    pub counters: SetpointCounters,
    /// Status at the end.
    pub status: ControllerStatus,
}

/// Runs `scenario` for `model` with its setpoints taken from `aerolink/<robot>/setpoint`
/// through a [`SetpointGate`] at every control period and a [`StateSample`] published on
/// `aerolink/<robot>/state` after every control update.
pub fn serve(
    model: RobotModel<4>,
    scenario: Scenario,
    options: &ScenarioOptions,
    config: ServeConfig,
    stop: Option<Arc<AtomicBool>>,
) -> Result<ServeReport, SimError> {
    let to_sim = |e: IpcError| SimError::InvalidConfig(format!("iceoryx2: {e}"));
    let node = IpcNode::new("serve").map_err(to_sim)?;
    // Leftovers of crashed earlier runs would otherwise block the services.
    node.cleanup_dead_nodes();
    let setpoints = SetpointSubscriber::new(&node, &config.robot).map_err(to_sim)?;
    let state = StatePublisher::new(&node, &config.robot, Delivery::Latest).map_err(to_sim)?;
    let journal = match &config.journal {
        Some(path) => Some(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(SimError::Io)?,
        )),
        None => None,
    };
    let gate = SetpointGate::new(config.gate, Some(*model.params()));
    let bridge = Rc::new(RefCell::new(Bridge {
        node,
        setpoints,
        state,
        gate,
        config,
        journal,
        wall_start: None,
        state_sequence: 0,
        status: ControllerStatus::Waiting,
        last_cleanup: Instant::now(),
        setpoint_in_use: PoseSetpoint::default(),
        error: None,
        stop: stop.clone(),
    }));
    let mut options = options.clone();
    if let Some(flag) = stop {
        options.stop_flag = Some(flag);
    }
    let mut source = SharedBridge(bridge.clone());
    let mut observer = SharedBridge(bridge.clone());
    let summary = run_scenario_with_source(
        model,
        scenario,
        &options,
        &mut [&mut observer],
        Some(&mut source),
    )?;
    let b = bridge.borrow();
    if let Some(e) = &b.error {
        return Err(SimError::InvalidConfig(format!("iceoryx2: {e}")));
    }
    Ok(ServeReport {
        summary,
        counters: *b.gate.counters(),
        status: b.status,
    })
}

/// A [`StateSample`] as a JSON object (the `aerolink watch` line).
pub fn state_to_json(s: &StateSample) -> serde_json::Value {
    let n = (s.link_count as usize).clamp(1, aerolink_core::messages::MAX_LINKS);
    let joints = n - 1;
    let c = &s.counters;
    serde_json::json!({
        "sequence": s.header.sequence,
        "timestamp_ns": s.header.timestamp_ns,
        "time": s.time,
        "status": s.controller_status().map(|st| st.as_str()).unwrap_or("unknown"),
        "root_position": s.root_position,
        "root_attitude_wxyz": s.root_attitude,
        "root_velocity": s.root_velocity,
        "root_angular_velocity": s.root_angular_velocity,
        "cog_position": s.cog_position,
        "cog_velocity": s.cog_velocity,
        "q_pitch": &s.q_pitch[..joints],
        "q_yaw": &s.q_yaw[..joints],
        "phi": &s.phi[..n],
        "theta": &s.theta[..n],
        "lambda": &s.lambda[..n],
        "external_wrench": s.external_wrench,
        "setpoint_position": s.setpoint_position,
        "setpoint_attitude_wxyz": s.setpoint_attitude,
        "since_last_setpoint": s.since_last_setpoint,
        "setpoints": {
            "received": c.received,
            "accepted": c.accepted,
            "rejected_invalid": c.rejected_invalid,
            "rejected_stale": c.rejected_stale,
            "rejected_sequence": c.rejected_sequence,
            "timeouts": c.timeouts,
            "last_accepted_sequence": c.last_accepted_sequence,
            "last_rejected_sequence": c.last_rejected_sequence,
        },
    })
}

#[cfg(test)]
mod tests {
    //! The gate's rules, each triggered on its own and counted under its own reason, and a
    //! publish → receive round trip through shared memory in one process.
    use super::*;
    use aerolink_core::messages::FLAG_JOINT_TARGETS;
    use aerolink_core::multilink::quad::DRAGON_QUAD;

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
            Err(Rejection::Invalid(aerolink_core::Error::OutOfLimits { .. }))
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

    #[test]
    fn publish_receive_round_trip_and_name_isolation() {
        let robot = format!("unit-{}", std::process::id());
        let other = format!("unit-other-{}", std::process::id());
        let node = IpcNode::new("unit").unwrap();
        let sub = SetpointSubscriber::new(&node, &robot).unwrap();
        let sub_other = SetpointSubscriber::new(&node, &other).unwrap();
        let publisher = SetpointPublisher::new(&node, &robot, Delivery::Reliable).unwrap();
        assert_eq!(publisher.subscribers(), 1);
        let m = msg(7, monotonic_ns());
        assert_eq!(publisher.publish(&m).unwrap(), 1);
        assert!(sub.wait(Duration::from_secs(1)).unwrap());
        assert_eq!(sub.try_receive().unwrap(), Some(m));
        assert_eq!(sub.try_receive().unwrap(), None);
        assert_eq!(sub_other.try_receive().unwrap(), None);
        assert!(check_robot_name("a/b").is_err());
        assert!(check_robot_name("").is_err());
    }
}
