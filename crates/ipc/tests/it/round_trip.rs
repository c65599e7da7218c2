//! A publish → receive round trip through shared memory in one process, and services of two
//! robot names kept apart.

use std::time::Duration;

use aerolink_core::messages::{MessageHeader, MessageKind, PoseSetpointMsg};
use aerolink_ipc::{
    check_robot_name, monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber,
};

fn msg(seq: u64, ts: u64) -> PoseSetpointMsg {
    PoseSetpointMsg {
        header: MessageHeader::new(MessageKind::PoseSetpoint, seq, ts),
        link_count: 4,
        position: [0.0, 0.0, 1.0],
        ..PoseSetpointMsg::default()
    }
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
