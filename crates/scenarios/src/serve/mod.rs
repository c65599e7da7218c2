//! `serve`: the simulated quad with the core's controller behind the iceoryx2 services of
//! `aerolink-ipc` (the `aerolink serve` command), and [`serve_rvm`], the RVM bar behind its
//! services (`aerolink serve rvm-…`). Setpoints pass the core's
//! [`SetpointGate`] (validation, maximum age, sequence, timeout to hover); the state goes out
//! after every control update.
//!
//! The control loop takes the setpoints at the start of each control period without being
//! woken: it sleeps until the period's wall-clock deadline (when paced), then polls the
//! subscriber ([`aerolink_ipc::MessageSubscriber::polling`]) and offers everything that
//! arrived meanwhile to the gate in order; the newest accepted setpoint is tracked.

use std::cell::RefCell;
use std::io::Write;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::ScenarioError;
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::messages::{
    ControllerStatus, MessageHeader, MessageKind, SetpointCounters, StateSample,
};
use aerolink_core::messages::{GateConfig, Rejection, SetpointGate};
use aerolink_core::multilink::RobotModel;
use aerolink_ipc::{monotonic_ns, Delivery, IpcNode, SetpointSubscriber, StatePublisher};
use aerolink_sim::controller::{ControllerError, ControllerOutput};
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::simulation::{SimObserver, Simulation};
use aerolink_sim::SimError;
use nalgebra::UnitQuaternion;

mod rvm;
pub use self::rvm::{rvm_state_to_json, serve_rvm, RvmServeConfig, RvmServeReport};

use crate::flight::{
    run_scenario_with_source, CoreFlightController, Scenario, ScenarioOptions, ScenarioSummary,
    SetpointSource,
};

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
    error: Option<ScenarioError>,
    /// Stop request (Ctrl-C): ends the waits early so that the run can stop.
    stop: Option<Arc<AtomicBool>>,
}

impl Bridge {
    fn drain(&mut self) -> Result<(), ScenarioError> {
        while let Some(msg) = self.setpoints.try_receive()? {
            let now = monotonic_ns();
            let result = self.gate.offer(&msg, now);
            if let Some(j) = self.journal.as_mut() {
                writeln!(j, "{}", journal_line(msg.header.sequence, &result))
                    .map_err(|e| ScenarioError::Journal { source: e })?;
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

    /// Sleeps until the wall clock reaches `deadline` (no wake-up by the publishers: a stop
    /// request is seen within 20 ms), then takes every setpoint that arrived meanwhile through
    /// the gate, in order; the newest accepted one is what the next control update tracks.
    fn receive_until(&mut self, deadline: Option<Instant>) -> Result<(), ScenarioError> {
        if let Some(deadline) = deadline {
            sleep_until(deadline, self.stop.as_deref());
        }
        self.drain()
    }

    fn stop_requested(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }

    fn publish_state(&mut self, sample: &mut StateSample) -> Result<(), ScenarioError> {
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

    fn wait_for_first(&mut self, wait: f64) -> Result<(), ScenarioError> {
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
        let deadline = b
            .wall_start
            .and_then(|start| pacing_deadline(b.config.pacing, start, time));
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
        output: &ControllerOutput<4>,
    ) -> Result<(), SimError> {
        let mut b = self.0.borrow_mut();
        let mut s = StateSample {
            time: sim.time(),
            ..StateSample::default()
        };
        // The rotors the controller marked out (its allocation diagnostics).
        let out = output
            .diagnostics
            .allocation
            .as_ref()
            .and_then(|a| a.get("rotors_out"))
            .and_then(|v| v.as_array());
        for (i, v) in out.into_iter().flatten().enumerate().take(4) {
            if v.as_bool() == Some(true) {
                s.rotors_out |= 1 << i;
            }
        }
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
            b.error.get_or_insert(e);
        }
        Ok(())
    }

    fn on_finish(
        &mut self,
        sim: &Simulation<4>,
        report: &aerolink_sim::RunReport,
    ) -> Result<(), SimError> {
        let mut b = self.0.borrow_mut();
        if !matches!(
            report.outcome,
            aerolink_sim::RunOutcome::Completed | aerolink_sim::RunOutcome::Interrupted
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
) -> Result<ServeReport, ScenarioError> {
    let node = IpcNode::new("serve")?;
    // Leftovers of crashed earlier runs would otherwise block the services.
    node.cleanup_dead_nodes();
    // One server per robot name: a second one is refused before it touches anything (its
    // journal, the services).
    let _claim = node.claim_robot(&config.robot)?;
    // Polled once per control period (the flight stack's way: no wake-up per setpoint).
    let setpoints = SetpointSubscriber::polling(&node, &config.robot)?;
    let state = StatePublisher::new(&node, &config.robot, Delivery::Latest)?;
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
    let mut b = bridge.borrow_mut();
    if let Some(e) = b.error.take() {
        return Err(e);
    }
    Ok(ServeReport {
        summary,
        counters: *b.gate.counters(),
        status: b.status,
    })
}

/// One journal line (`serve --journal`): the sequence number and the gate's decision, with the
/// reason of a refusal.
pub(crate) fn journal_line(sequence: u64, result: &Result<(), Rejection>) -> String {
    match result {
        Ok(()) => format!("{{\"sequence\":{sequence},\"decision\":\"accepted\"}}"),
        Err(r) => serde_json::json!({
            "sequence": sequence,
            "decision": r.reason(),
            "why": r.to_string(),
        })
        .to_string(),
    }
}

/// The wall-clock deadline of simulated time `time` under `pacing` from `wall_start` (`None`:
/// unpaced). A deadline beyond the clock's range (a tiny factor) waits until a stop request.
pub(crate) fn pacing_deadline(pacing: Pacing, wall_start: Instant, time: f64) -> Option<Instant> {
    match pacing {
        Pacing::RealTimeFactor(f) if f > 0.0 => Some(
            Duration::try_from_secs_f64(time / f)
                .ok()
                .and_then(|d| wall_start.checked_add(d))
                .unwrap_or_else(|| Instant::now() + Duration::from_secs(86_400 * 365)),
        ),
        _ => None,
    }
}

/// Sleeps until the wall clock reaches `deadline`, in slices of at most 20 ms so that a raised
/// `stop` flag ends the sleep early.
pub(crate) fn sleep_until(deadline: Instant, stop: Option<&AtomicBool>) {
    loop {
        if stop.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
            return;
        }
        let now = Instant::now();
        if now >= deadline {
            return;
        }
        std::thread::sleep((deadline - now).min(Duration::from_millis(20)));
    }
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
        "rotors_out": s.rotors_out_list().collect::<Vec<_>>(),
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
