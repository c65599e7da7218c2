//! Setpoints and state between processes over iceoryx2: `aerolink serve` runs in its own
//! process; the publishers are this test process (through the library API of
//! `aerolink_sim::ipc`) or `aerolink send` children.
//!
//! Properties pinned here:
//! * 10,000 setpoints, some malformed on purpose (non-finite, out of limits, stale, repeated
//!   sequence number): every good one is accepted, in order, none lost; the rejected ones are
//!   exactly the malformed ones, each under its reason (from the state counters and from
//!   serve's journal).
//! * Killing the publisher (SIGKILL) makes serve fall back to hover after the timeout; serve
//!   survives the dead peer and accepts a new publisher afterwards.
//! * Two robot names do not see each other's messages.
//! * A receiver that dies does not block a reliable publisher for good.
//! * The closed loop with setpoints arriving over IPC flies the `hover` scenario like the
//!   in-process run (CoG trajectories within 1 mm RMS).
//! * `serve rvm-disturbance` applies accepted `RvmSetpoint`s (with the feedback gain scaled to
//!   zero the module thrusts in the published `RvmState` converge to the sent feed-forward) and
//!   never applies refused ones (wrong module count, gain scale, non-finite, stale, beyond the
//!   modules' thrust): the thrusts stay between the two accepted feed-forwards, and the journal
//!   and the counters name each refusal.
//!
//! A server stopped by SIGINT exits 130 (an interrupted run, issue 18 item 5).
//!
//! Robot names contain the process id and the test name so that parallel runs do not collide;
//! every child is killed when its guard drops (also on a failed assertion).

use std::time::{Duration, Instant};

use aerolink::analysis::model_file::dragon_quad;
use aerolink::core::messages::{
    ControllerStatus, MessageHeader, MessageKind, PoseSetpointMsg, StateSample,
};
use aerolink::core::messages::{RvmSetpoint, RvmState};
use aerolink::core::multilink::quad::NORMAL_FORM;
use aerolink::core::multilink::JointAngles;
use aerolink::ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, StateSubscriber};
use aerolink::ipc::{RvmSetpointPublisher, RvmStateSubscriber};
use aerolink::scenarios::flight::{run_scenario, Scenario, ScenarioOptions};
use aerolink::sim::controller::ControllerOutput;
use aerolink::sim::sensors::SensorReadings;
use aerolink::sim::simulation::{SimObserver, Simulation};
use aerolink::sim::SimError;

use crate::common::{ChildGuard, PATIENCE};

fn robot(test: &str) -> String {
    format!("t{}-{test}", std::process::id())
}

/// Waits for the first state sample of `robot` (serve is up and subscribed).
fn first_state(states: &StateSubscriber) -> StateSample {
    states
        .receive_timeout(PATIENCE)
        .expect("receive")
        .expect("serve published no state")
}

fn setpoint(seq: u64, ts: u64, position: [f64; 3]) -> PoseSetpointMsg {
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let mut m = PoseSetpointMsg {
        header: MessageHeader::new(MessageKind::PoseSetpoint, seq, ts),
        link_count: 4,
        position,
        ..PoseSetpointMsg::default()
    };
    m.set_joint_targets(&q).unwrap();
    m
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    Accepted,
    Invalid,
    Stale,
    Sequence,
}

#[test]
fn ten_thousand_setpoints_none_lost_and_exactly_the_malformed_rejected() {
    let name = robot("burst");
    let journal = std::env::temp_dir().join(format!("{name}.journal"));
    let serve = ChildGuard::spawn(&[
        "serve",
        "hover",
        "--name",
        &name,
        "--duration",
        "600",
        "--wait-for-setpoint",
        "60",
        "--journal",
        journal.to_str().unwrap(),
    ]);
    let node = IpcNode::new("test-burst").unwrap();
    let states = StateSubscriber::new(&node, &name).unwrap();
    let publisher = SetpointPublisher::new(&node, &name, Delivery::Reliable).unwrap();
    let hover = first_state(&states).setpoint_position;

    // The plan: sequence numbers 1..=N; some messages malformed on purpose.
    const N: u64 = 10_000;
    let mut plan = Vec::new();
    let mut last_good = 0;
    for seq in 1..=N {
        let now = monotonic_ns();
        let mut m = setpoint(seq, now, hover);
        let expect = if seq % 97 == 0 {
            m.position[2] = f64::NAN;
            Expect::Invalid
        } else if seq % 89 == 0 {
            m.joint_yaw[1] = 2.5; // beyond the ±(π/2 + 0.05) joint limit
            Expect::Invalid
        } else if seq % 83 == 0 {
            m.header.timestamp_ns = now.saturating_sub(5_000_000_000); // 5 s old
            Expect::Stale
        } else if seq % 79 == 0 && last_good > 0 {
            m.header.sequence = last_good; // repeats the last accepted number
            Expect::Sequence
        } else {
            Expect::Accepted
        };
        if expect == Expect::Accepted {
            last_good = seq;
        }
        plan.push((m.header.sequence, expect));
        publisher.publish(&m).unwrap();
    }
    let count = |e: Expect| plan.iter().filter(|(_, x)| *x == e).count() as u64;

    // Read the state until serve has seen all N; the accepted sequence never goes back.
    let start = Instant::now();
    let mut previous = 0;
    let mut latest = None;
    let final_state = loop {
        if start.elapsed() > PATIENCE {
            serve.signal("-KILL");
            let (_, out, err) = serve.finish();
            panic!("serve did not receive all setpoints: last state {latest:?}\n{out}\n{err}");
        }
        let Some(s) = states.receive_timeout(Duration::from_secs(1)).unwrap() else {
            continue;
        };
        latest = Some((s.time, s.status, s.counters));
        assert!(s.counters.last_accepted_sequence >= previous);
        previous = s.counters.last_accepted_sequence;
        if s.counters.received == N {
            break s;
        }
    };
    serve.signal("-INT");
    let (code, stdout, stderr) = serve.finish();
    assert_eq!(code, Some(130), "serve failed: {stderr}");
    let c = final_state.counters;
    assert_eq!(c.accepted, count(Expect::Accepted));
    assert_eq!(c.rejected_invalid, count(Expect::Invalid));
    assert_eq!(c.rejected_stale, count(Expect::Stale));
    assert_eq!(c.rejected_sequence, count(Expect::Sequence));
    assert_eq!(c.last_accepted_sequence, last_good);
    assert!(count(Expect::Invalid) > 100 && count(Expect::Stale) > 50);
    assert!(count(Expect::Sequence) > 50);
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(summary["setpoints"]["accepted"], count(Expect::Accepted));

    // The journal: one line per setpoint, in the order sent, with the expected decision.
    let text = std::fs::read_to_string(&journal).unwrap();
    let _ = std::fs::remove_file(&journal);
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), plan.len());
    for (line, (seq, expect)) in lines.iter().zip(plan.iter()) {
        let decision = match expect {
            Expect::Accepted => "accepted",
            Expect::Invalid => "invalid",
            Expect::Stale => "stale",
            Expect::Sequence => "sequence",
        };
        assert_eq!(line["sequence"], *seq, "{line}");
        assert_eq!(line["decision"], decision, "{line}");
    }
}

#[test]
fn killing_the_publisher_falls_back_to_hover_within_the_timeout() {
    let name = robot("kill");
    let timeout = 0.3;
    let serve = ChildGuard::spawn(&[
        "serve",
        "hover",
        "--name",
        &name,
        "--realtime",
        "--duration",
        "60",
        "--timeout",
        "0.3",
    ]);
    let node = IpcNode::new("test-kill").unwrap();
    let states = StateSubscriber::new(&node, &name).unwrap();
    first_state(&states);
    let sender = ChildGuard::spawn(&[
        "send",
        "--name",
        &name,
        "--position",
        "0.25,0.2,1.05",
        "--repeat",
        "0",
        "--interval",
        "0.02",
    ]);
    let start = Instant::now();
    loop {
        assert!(start.elapsed() < PATIENCE, "never tracking");
        let s = first_state(&states);
        if s.controller_status() == Some(ControllerStatus::Tracking) && s.counters.accepted >= 10 {
            break;
        }
    }
    sender.signal("-KILL");
    drop(sender);
    // The first state after the fall-back: since the last setpoint more than the timeout, by
    // less than two control periods (25 ms each) plus scheduling slack.
    let hover = loop {
        assert!(start.elapsed() < PATIENCE, "never fell back to hover");
        let s = first_state(&states);
        if s.controller_status() == Some(ControllerStatus::HoverTimeout) {
            break s;
        }
    };
    assert!(hover.since_last_setpoint > timeout);
    assert!(
        hover.since_last_setpoint < timeout + 0.1,
        "{}",
        hover.since_last_setpoint
    );
    assert_eq!(hover.counters.timeouts, 1);
    assert_eq!(hover.setpoint_position, [0.25, 0.2, 1.05]);
    // Serve survived the dead peer and takes a new publisher.
    let (code, out, err) =
        ChildGuard::spawn(&["send", "--name", &name, "--position", "0.25,0.2,1.1"]).finish();
    assert_eq!(code, Some(0), "{out} {err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["accepted"], true);
    assert_eq!(v["status"], "tracking");
    serve.signal("-INT");
    let (code, _, err) = serve.finish();
    assert_eq!(code, Some(130), "{err}");
}

#[test]
fn two_robot_names_do_not_see_each_other() {
    let a = robot("iso-a");
    let b = robot("iso-b");
    let serve = ChildGuard::spawn(&[
        "serve",
        "hover",
        "--name",
        &a,
        "--realtime",
        "--duration",
        "60",
    ]);
    let node = IpcNode::new("test-iso").unwrap();
    let states_a = StateSubscriber::new(&node, &a).unwrap();
    let states_b = StateSubscriber::new(&node, &b).unwrap();
    let hover = first_state(&states_a).setpoint_position;
    let to_b = SetpointPublisher::new(&node, &b, Delivery::Latest).unwrap();
    for seq in 1..=50 {
        to_b.publish(&setpoint(seq, monotonic_ns(), hover)).unwrap();
    }
    // Nothing of a's reaches b's state service.
    assert_eq!(
        states_b
            .receive_timeout(Duration::from_millis(300))
            .unwrap(),
        None
    );
    let (code, out, err) = ChildGuard::spawn(&[
        "send",
        "--name",
        &a,
        "--position",
        &format!("{},{},{}", hover[0], hover[1], hover[2]),
    ])
    .finish();
    assert_eq!(code, Some(0), "{out} {err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    // a received exactly the one setpoint sent to a, none of the 50 sent to b.
    assert_eq!(v["setpoints"]["received"], 1);
    assert_eq!(v["setpoints"]["accepted"], 1);
    // `watch` prints a's state as JSON lines; on b it finds nothing and gives up.
    let (code, out, err) = ChildGuard::spawn(&["watch", "--name", &a, "--count", "3"]).finish();
    assert_eq!(code, Some(0), "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert!(lines.iter().all(|l| l["status"] == "tracking"));
    assert!(lines.iter().all(|l| l["setpoints"]["accepted"] == 1));
    let (code, out, _) =
        ChildGuard::spawn(&["watch", "--name", &b, "--count", "1", "--timeout", "0.5"]).finish();
    assert_eq!(code, Some(1));
    assert!(out.is_empty());
    serve.signal("-INT");
    let (code, _, err) = serve.finish();
    assert_eq!(code, Some(130), "{err}");
}

/// The true CoG at every control update.
#[derive(Default)]
struct CogTrace(Vec<(f64, [f64; 3])>);

impl SimObserver<4> for CogTrace {
    fn on_control(
        &mut self,
        sim: &Simulation<4>,
        _sensors: &SensorReadings<4>,
        _output: &ControllerOutput<4>,
    ) -> Result<(), SimError> {
        let (c, _) = sim.cog();
        self.0.push((sim.time(), [c.x, c.y, c.z]));
        Ok(())
    }
}

#[test]
fn closed_loop_over_ipc_flies_hover_like_the_in_process_run() {
    let duration = 4.0;
    // In-process: the scenario with its own setpoint and the options `aerolink serve` uses.
    let mut options = ScenarioOptions {
        duration: Some(duration),
        ..ScenarioOptions::default()
    };
    options.allocator.singularity_avoidance = true;
    let mut reference = CogTrace::default();
    run_scenario(
        dragon_quad().unwrap(),
        Scenario::Hover,
        &options,
        &mut [&mut reference],
    )
    .unwrap();

    // Over IPC: serve waits for the first setpoint; this process streams the hover setpoint.
    let name = robot("loop");
    let serve = ChildGuard::spawn(&[
        "serve",
        "hover",
        "--name",
        &name,
        "--duration",
        "4",
        "--wait-for-setpoint",
        "60",
    ]);
    let node = IpcNode::new("test-loop").unwrap();
    let states = StateSubscriber::new(&node, &name).unwrap();
    let publisher = SetpointPublisher::new(&node, &name, Delivery::Latest).unwrap();
    let first = first_state(&states);
    assert_eq!(first.controller_status(), Some(ControllerStatus::Waiting));
    let hover = first.setpoint_position;
    let mut trace: Vec<(f64, [f64; 3], u32)> = Vec::new();
    let start = Instant::now();
    let mut seq = 0;
    let mut last_send = Instant::now() - Duration::from_secs(1);
    while start.elapsed() < PATIENCE {
        if last_send.elapsed() > Duration::from_millis(5) {
            seq += 1;
            publisher
                .publish(&setpoint(seq, monotonic_ns(), hover))
                .unwrap();
            last_send = Instant::now();
        }
        if let Some(s) = states.receive_timeout(Duration::from_millis(5)).unwrap() {
            if s.controller_status() != Some(ControllerStatus::Waiting) {
                trace.push((s.time, s.cog_position, s.status));
                if s.time >= duration - 0.03 {
                    break;
                }
            }
        }
    }
    let (code, _, err) = serve.finish();
    assert_eq!(code, Some(0), "{err}");
    assert!(
        trace
            .iter()
            .all(|(_, _, st)| *st == ControllerStatus::Tracking as u32),
        "the setpoint stream must not time out"
    );
    // Match samples by control period and compare.
    let mut sum = 0.0;
    let mut matched = 0;
    for (t, c, _) in &trace {
        if let Some((_, r)) = reference.0.iter().find(|(tr, _)| (tr - t).abs() < 1e-9) {
            sum += (0..3).map(|k| (c[k] - r[k]).powi(2)).sum::<f64>();
            matched += 1;
        }
    }
    assert!(
        matched * 10 >= reference.0.len() * 9,
        "{matched} of {}",
        reference.0.len()
    );
    let rms = (sum / matched as f64).sqrt();
    eprintln!("CoG RMS difference IPC vs in-process: {rms:e} m over {matched} samples");
    assert!(rms < 1e-3, "CoG RMS difference {rms} m");
    // The robot did hover (the comparison is not between two empty runs).
    let (_, end) = reference.0.last().unwrap();
    assert!((0..3).all(|k| (end[k] - hover[k]).abs() < 0.05));
}

#[test]
fn a_dying_receiver_does_not_take_a_reliable_publisher_down() {
    let name = robot("die");
    let serve = ChildGuard::spawn(&[
        "serve",
        "hover",
        "--name",
        &name,
        "--realtime",
        "--duration",
        "60",
    ]);
    let node = IpcNode::new("test-die").unwrap();
    let states = StateSubscriber::new(&node, &name).unwrap();
    let hover = first_state(&states).setpoint_position;
    let (done_tx, done_rx) = std::sync::mpsc::channel();
    let publisher_name = name.clone();
    // The publisher blocks on a full buffer (reliable delivery) while serve is killed.
    let worker = std::thread::spawn(move || {
        let node = IpcNode::new("test-die-pub").unwrap();
        let publisher = SetpointPublisher::new(&node, &publisher_name, Delivery::Reliable).unwrap();
        let mut results = (0, 0);
        for seq in 1..=5_000 {
            match publisher.publish(&setpoint(seq, monotonic_ns(), hover)) {
                Ok(_) => results.0 += 1,
                Err(_) => results.1 += 1,
            }
            if seq == 1_000 {
                done_tx.send(()).unwrap();
            }
        }
        node.cleanup_dead_nodes();
        results
    });
    done_rx.recv_timeout(PATIENCE).unwrap();
    serve.signal("-KILL");
    drop(serve);
    let start = Instant::now();
    while !worker.is_finished() {
        assert!(
            start.elapsed() < PATIENCE,
            "publisher hangs on a dead receiver"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let (ok, failed) = worker.join().unwrap();
    assert_eq!(ok + failed, 5_000);
    // Every publish returned (delivered, or reported as undeliverable: which one depends on
    // whether some node has already cleaned up the dead receiver's port).
    assert!(ok >= 1_000, "{ok} delivered, {failed} failed");
}

fn rvm_setpoint(seq: u64, feedforward: &[f64]) -> RvmSetpoint {
    let mut m = RvmSetpoint {
        header: MessageHeader::new(MessageKind::RvmSetpoint, seq, monotonic_ns()),
        module_count: feedforward.len() as u32,
        gain_scale: 0.0,
        ..RvmSetpoint::default()
    };
    m.thrust_feedforward[..feedforward.len()].copy_from_slice(feedforward);
    m
}

/// Reads RVM states until the two module thrusts are within 1e-6 N of `target`; returns every
/// state read.
fn rvm_states_until(states: &RvmStateSubscriber, target: [f64; 2]) -> Vec<RvmState> {
    let start = Instant::now();
    let mut seen = Vec::new();
    loop {
        assert!(
            start.elapsed() < PATIENCE,
            "thrusts never reached {target:?}: last {:?}",
            seen.last().map(|s: &RvmState| s.thrust)
        );
        let Some(s) = states.receive_timeout(Duration::from_secs(1)).unwrap() else {
            continue;
        };
        seen.push(s);
        if (0..2).all(|k| (s.thrust[k] - target[k]).abs() < 1e-6) {
            return seen;
        }
    }
}

#[test]
fn serve_rvm_applies_accepted_setpoints_and_never_refused_ones() {
    let name = robot("rvm");
    let journal = std::env::temp_dir().join(format!("{name}.journal"));
    let serve = ChildGuard::spawn(&[
        "serve",
        "rvm-disturbance",
        "--name",
        &name,
        "--realtime",
        "--duration",
        "600",
        "--timeout",
        "1000",
        "--journal",
        journal.to_str().unwrap(),
    ]);
    let node = IpcNode::new("test-rvm").unwrap();
    let states = RvmStateSubscriber::new(&node, &name).unwrap();
    let first = states
        .receive_timeout(PATIENCE)
        .unwrap()
        .expect("serve rvm published no state");
    assert_eq!(first.module_count, 2);
    assert_eq!(
        ControllerStatus::from_u32(first.status),
        Some(ControllerStatus::Waiting)
    );
    let publisher = RvmSetpointPublisher::new(&node, &name, Delivery::Reliable).unwrap();
    let start = Instant::now();
    while publisher.subscribers() == 0 {
        assert!(start.elapsed() < PATIENCE, "serve never subscribed");
        std::thread::sleep(Duration::from_millis(5));
    }
    // Feed-forward only (gain scale 0): the commanded thrust is the feed-forward itself.
    let a = [3.0, 2.0];
    publisher.publish(&rvm_setpoint(1, &a)).unwrap();
    let applied = rvm_states_until(&states, a);
    assert_eq!(
        ControllerStatus::from_u32(applied.last().unwrap().status),
        Some(ControllerStatus::Tracking)
    );
    // Refused, each for its own reason; all would pull the thrusts towards 5 N.
    let wrong_count = rvm_setpoint(2, &[5.0, 5.0, 5.0]);
    let mut gain = rvm_setpoint(3, &[5.0, 5.0]);
    gain.gain_scale = 1.5;
    let mut nan = rvm_setpoint(4, &[5.0, 5.0]);
    nan.mode_count = 1;
    nan.modal_target[0] = f64::NAN;
    let mut stale = rvm_setpoint(5, &[5.0, 5.0]);
    stale.header.timestamp_ns = monotonic_ns().saturating_sub(5_000_000_000);
    // Within the sender's own max_thrust (50 N), beyond what a module produces (24 N).
    let strong = rvm_setpoint(6, &[30.0, 5.0]);
    let repeated = rvm_setpoint(1, &[5.0, 5.0]);
    for m in [wrong_count, gain, nan, stale, strong, repeated] {
        publisher.publish(&m).unwrap();
    }
    let c = [1.0, 4.0];
    publisher.publish(&rvm_setpoint(7, &c)).unwrap();
    let between = rvm_states_until(&states, c);
    for s in &between {
        for k in 0..2 {
            // The lag converges to `a` from where the scenario's control left the rotors: the
            // first states are within 1e-6 N of it, not at it.
            let (lo, hi) = (a[k].min(c[k]) - 1e-5, a[k].max(c[k]) + 1e-5);
            assert!(
                (lo..=hi).contains(&s.thrust[k]),
                "module {k} thrust {} at t = {} left [{lo}, {hi}]: a refused setpoint was applied",
                s.thrust[k],
                s.time
            );
        }
    }
    serve.signal("-INT");
    let (code, stdout, stderr) = serve.finish();
    assert_eq!(code, Some(130), "serve rvm failed: {stderr}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(summary["scenario"], "rvm-disturbance");
    let counters = &summary["setpoints"];
    assert_eq!(counters["received"], 8);
    assert_eq!(counters["accepted"], 2);
    assert_eq!(counters["rejected_invalid"], 4);
    assert_eq!(counters["rejected_stale"], 1);
    assert_eq!(counters["rejected_sequence"], 1);
    assert_eq!(counters["last_accepted_sequence"], 7);
    let text = std::fs::read_to_string(&journal).unwrap();
    let _ = std::fs::remove_file(&journal);
    let decisions: Vec<(u64, String)> = text
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["sequence"].as_u64().unwrap(),
                v["decision"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let expected = [
        (1, "accepted"),
        (2, "invalid"),
        (3, "invalid"),
        (4, "invalid"),
        (5, "stale"),
        (6, "invalid"),
        (1, "sequence"),
        (7, "accepted"),
    ];
    assert_eq!(decisions.len(), expected.len(), "{text}");
    for ((seq, decision), (e_seq, e_decision)) in decisions.iter().zip(expected.iter()) {
        assert_eq!((*seq, decision.as_str()), (*e_seq, *e_decision), "{text}");
    }
}

/// The rotors the controller marks out reach other processes in the state (issue 18 item 3):
/// `serve rotor-failure` with the 36 N rotors publishes no rotor out before t = 5 s and rotor 2
/// out from its detection on (within 0.3 s).
#[test]
fn a_rotor_failure_is_reported_in_the_published_state() {
    let name = robot("rotorout");
    let robot_file = concat!(env!("CARGO_MANIFEST_DIR"), "/models/dragon_quad_36n.toml");
    let _serve = ChildGuard::spawn(&[
        "serve",
        "rotor-failure",
        "--name",
        &name,
        "--robot",
        robot_file,
        "--duration",
        "6",
        "--rate",
        "3",
    ]);
    let node = IpcNode::new("test-rotorout").unwrap();
    let states = StateSubscriber::new(&node, &name).unwrap();
    let mut first_out = None;
    let mut last_time = 0.0;
    let deadline = Instant::now() + PATIENCE + Duration::from_secs(10);
    while Instant::now() < deadline && last_time < 5.9 {
        let Some(s) = states
            .receive_timeout(Duration::from_secs(2))
            .expect("receive")
        else {
            break;
        };
        s.validate().expect("valid state");
        last_time = s.time;
        let out: Vec<usize> = s.rotors_out_list().collect();
        if s.time < 5.0 {
            assert!(
                out.is_empty(),
                "t = {}: {out:?} out before the failure",
                s.time
            );
        } else if !out.is_empty() && first_out.is_none() {
            assert_eq!(out, vec![2], "t = {}", s.time);
            first_out = Some(s.time);
        }
    }
    let at = first_out.expect("rotor 2 never reported out");
    assert!(at - 5.0 <= 0.3, "reported at t = {at}");
}
