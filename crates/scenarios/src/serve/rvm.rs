//! `serve rvm-…`: an RVM scenario (the flexible bar with its modules, RVM paper Sec. IV–V) run
//! behind the iceoryx2 services `aerolink/<robot>/rvm-setpoint` ([`RvmSetpoint`] in) and
//! `aerolink/<robot>/rvm-state` ([`RvmState`] out, one per control update).
//!
//! As in [`super::serve`], the control loop takes the setpoints at the start of each control
//! period without being woken (sleep to the period's deadline when paced, then poll) and offers
//! them in order to the core's [`RvmSetpointGate`]: a refused setpoint is counted and journaled
//! with its reason and never applied. The accepted one replaces the scenario's feed-forward and
//! shapes its LQR (see [`crate::rvm::RvmSetpointSource`]); before the first one the scenario's own
//! control runs; after `timeout` without one the gate's safe setpoint applies (last
//! feed-forward, zero modal targets, full gain).

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use aerolink_core::messages::{
    ControllerStatus, MessageHeader, MessageKind, RvmGateConfig, RvmSetpoint, RvmSetpointGate,
    RvmState, SetpointCounters,
};
use aerolink_ipc::{monotonic_ns, Delivery, IpcNode, RvmSetpointSubscriber, RvmStatePublisher};
use aerolink_sim::SimError;

use super::{journal_line, pacing_deadline, sleep_until, Pacing};
use crate::error::ScenarioError;
use crate::rvm::{run_rvm_scenario_with, RvmOptions, RvmScenario, RvmSetpointSource, RvmSummary};

/// Settings of [`serve_rvm`].
#[derive(Debug, Clone)]
pub struct RvmServeConfig {
    /// Robot name of the services.
    pub robot: String,
    /// Pacing against the wall clock.
    pub pacing: Pacing,
    /// Gate settings (max age, timeout, the receiver's thrust limit).
    pub gate: RvmGateConfig,
    /// Wait up to this long (wall time) for a first valid setpoint before the simulation
    /// starts, publishing `waiting` states meanwhile; `None` = start at once.
    pub wait_for_setpoint: Option<f64>,
    /// Write one JSON line per received setpoint (sequence, decision, reason) to this file.
    pub journal: Option<PathBuf>,
}

/// What [`serve_rvm`] returns: the run's summary and the final setpoint counters.
#[derive(Debug, Clone)]
pub struct RvmServeReport {
    /// Summary of the run.
    pub summary: RvmSummary,
    /// Setpoint counters at the end.
    pub counters: SetpointCounters,
    /// Status at the end.
    pub status: ControllerStatus,
}

struct RvmBridge {
    node: IpcNode,
    setpoints: RvmSetpointSubscriber,
    state: RvmStatePublisher,
    gate_config: RvmGateConfig,
    /// Made in `begin`, when the bar's modules and modes are known.
    gate: Option<RvmSetpointGate>,
    config: RvmServeConfig,
    journal: Option<std::io::BufWriter<std::fs::File>>,
    wall_start: Option<Instant>,
    state_sequence: u64,
    status: ControllerStatus,
    counters: SetpointCounters,
    last_cleanup: Instant,
    stop: Option<Arc<AtomicBool>>,
}

impl RvmBridge {
    fn stop_flag(&self) -> Option<&AtomicBool> {
        self.stop.as_deref()
    }

    fn drain(&mut self) -> Result<(), ScenarioError> {
        let Some(gate) = self.gate.as_mut() else {
            return Ok(());
        };
        while let Some(msg) = self.setpoints.try_receive()? {
            let result = gate.offer(&msg, monotonic_ns());
            if let Some(j) = self.journal.as_mut() {
                writeln!(j, "{}", journal_line(msg.header.sequence, &result))
                    .map_err(|e| ScenarioError::Journal { source: e })?;
            }
        }
        self.counters = *gate.counters();
        Ok(())
    }

    fn publish(&mut self, state: &RvmState) -> Result<(), ScenarioError> {
        self.state_sequence += 1;
        let mut s = *state;
        s.header = MessageHeader::new(MessageKind::RvmState, self.state_sequence, monotonic_ns());
        s.status = self.status as u32;
        self.state.publish(&s)?;
        Ok(())
    }

    fn wait_for_first(
        &mut self,
        wait: f64,
        modules: usize,
        modes: usize,
    ) -> Result<(), ScenarioError> {
        let start = Instant::now();
        let waiting = RvmState {
            module_count: modules as u32,
            mode_count: modes as u32,
            ..RvmState::default()
        };
        while self.gate.as_ref().is_some_and(|g| g.last().is_none())
            && start.elapsed().as_secs_f64() < wait
        {
            if self
                .stop_flag()
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
            {
                break;
            }
            self.publish(&waiting)?;
            sleep_until(Instant::now() + Duration::from_millis(20), self.stop_flag());
            self.drain()?;
        }
        Ok(())
    }
}

impl RvmSetpointSource for RvmBridge {
    fn begin(&mut self, modules: usize, modes: usize) -> Result<(), ScenarioError> {
        self.gate = Some(RvmSetpointGate::new(self.gate_config, modules, modes)?);
        if let Some(wait) = self.config.wait_for_setpoint {
            self.wait_for_first(wait, modules, modes)?;
        }
        Ok(())
    }

    fn before_control(&mut self, time: f64) -> Result<Option<RvmSetpoint>, ScenarioError> {
        let start = *self.wall_start.get_or_insert_with(Instant::now);
        if let Some(deadline) = pacing_deadline(self.config.pacing, start, time) {
            sleep_until(deadline, self.stop_flag());
        }
        self.drain()?;
        if self.last_cleanup.elapsed() > Duration::from_millis(500) {
            self.node.cleanup_dead_nodes();
            self.last_cleanup = Instant::now();
        }
        let Some(gate) = self.gate.as_mut() else {
            return Ok(None);
        };
        self.status = gate.status(monotonic_ns());
        self.counters = *gate.counters();
        Ok(gate.setpoint(self.status))
    }

    fn after_control(&mut self, state: &RvmState) -> Result<(), ScenarioError> {
        self.publish(state)
    }
}

/// Runs the RVM `scenario` with `options` in (paced) real time behind the services of
/// `config.robot`: setpoints from `aerolink/<robot>/rvm-setpoint` through an
/// [`RvmSetpointGate`] at every control update, an [`RvmState`] on
/// `aerolink/<robot>/rvm-state` after it. One server per robot name
/// ([`IpcNode::claim_robot`], shared with the DRAGON `serve`).
pub fn serve_rvm(
    scenario: RvmScenario,
    options: &RvmOptions,
    config: RvmServeConfig,
    stop: Option<Arc<AtomicBool>>,
) -> Result<RvmServeReport, ScenarioError> {
    let node = IpcNode::new("serve-rvm")?;
    node.cleanup_dead_nodes();
    let _claim = node.claim_robot(&config.robot)?;
    let setpoints = RvmSetpointSubscriber::polling(&node, &config.robot)?;
    let state = RvmStatePublisher::new(&node, &config.robot, Delivery::Latest)?;
    let journal = match &config.journal {
        Some(path) => Some(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(SimError::Io)?,
        )),
        None => None,
    };
    let mut bridge = RvmBridge {
        node,
        setpoints,
        state,
        gate_config: config.gate,
        gate: None,
        config,
        journal,
        wall_start: None,
        state_sequence: 0,
        status: ControllerStatus::Waiting,
        counters: SetpointCounters::default(),
        last_cleanup: Instant::now(),
        stop: stop.clone(),
    };
    let mut options = options.clone();
    if let Some(flag) = stop {
        options.stop_flag = Some(flag);
    }
    let result = run_rvm_scenario_with(scenario, &options, Some(&mut bridge));
    if let Some(j) = bridge.journal.as_mut() {
        j.flush()
            .map_err(|e| ScenarioError::Journal { source: e })?;
    }
    match result {
        Ok(summary) => Ok(RvmServeReport {
            summary,
            counters: bridge.counters,
            status: bridge.status,
        }),
        Err(e) => {
            bridge.status = ControllerStatus::Failed;
            let _ = bridge.publish(&RvmState::default());
            Err(e)
        }
    }
}

/// An [`RvmState`] as a JSON object (the `aerolink watch --rvm` line).
pub fn rvm_state_to_json(s: &RvmState) -> serde_json::Value {
    let k = (s.module_count as usize).clamp(1, aerolink_core::messages::MAX_MODULES);
    let m = (s.mode_count as usize).min(aerolink_core::messages::MAX_MODES);
    serde_json::json!({
        "sequence": s.header.sequence,
        "timestamp_ns": s.header.timestamp_ns,
        "time": s.time,
        "status": ControllerStatus::from_u32(s.status).map(|st| st.as_str()).unwrap_or("unknown"),
        "modal_position": &s.modal_position[..m],
        "modal_velocity": &s.modal_velocity[..m],
        "thrust": &s.thrust[..k],
        "tip_deflection": s.tip_deflection,
    })
}
