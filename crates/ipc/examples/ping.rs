//! A setpoint through shared memory in one process: a publisher and a subscriber of the robot
//! `ping-<pid>`, one message sent, woken by its event, received and compared.
//! Run: `cargo run -p aerolink-ipc --example ping`.

use std::time::Duration;

use aerolink_core::messages::{MessageHeader, MessageKind, PoseSetpointMsg};
use aerolink_ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = format!("ping-{}", std::process::id());
    let node = IpcNode::new("ping")?;
    let subscriber = SetpointSubscriber::new(&node, &robot)?;
    let publisher = SetpointPublisher::new(&node, &robot, Delivery::Reliable)?;
    let sent = PoseSetpointMsg {
        header: MessageHeader::new(MessageKind::PoseSetpoint, 1, monotonic_ns()),
        link_count: 4,
        position: [0.0, 0.0, 1.0],
        ..PoseSetpointMsg::default()
    };
    publisher.publish(&sent)?;
    let woken = subscriber.wait(Duration::from_secs(1))?;
    let received = subscriber.try_receive()?;
    let age_us = monotonic_ns().saturating_sub(sent.header.timestamp_ns) as f64 * 1e-3;
    println!(
        "woken by the event: {woken}; received the sent setpoint: {}; {age_us:.1} µs after it was stamped",
        received == Some(sent)
    );
    Ok(())
}
