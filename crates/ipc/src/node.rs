//! The process's iceoryx2 node, robot and service names, and the services of one message type.

use iceoryx2::node::Node;
use iceoryx2::prelude::{
    ipc, NodeBuilder, NodeName, ServiceName, SignalHandlingMode, ZeroCopySend,
};

use crate::clock::quiet_logs;
use crate::error::{IpcError, Operation};
use crate::wire::{Wire, WireMessage};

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
        Err(IpcError::RobotName {
            name: robot.chars().take(80).collect(),
        })
    }
}

/// The service name `aerolink/<robot>/<suffix>`.
pub fn service_name(robot: &str, suffix: &str) -> Result<ServiceName, IpcError> {
    check_robot_name(robot)?;
    let name = format!("aerolink/{robot}/{suffix}");
    ServiceName::new(&name).map_err(|e| IpcError::service(Operation::ServiceName, &name, e))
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
        let name = NodeName::new(&name).map_err(|e| IpcError::transport(Operation::NodeName, e))?;
        let node = NodeBuilder::new()
            .name(&name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| IpcError::transport(Operation::CreateNode, e))?;
        Ok(Self { node })
    }

    /// Removes the resources of nodes whose process died (e.g. a killed publisher); returns how
    /// many were cleaned up.
    pub fn cleanup_dead_nodes(&self) -> u64 {
        self.node.try_cleanup_dead_nodes().cleanups
    }

    /// Claims `robot` for this process: creates the marker service `aerolink/<robot>/server`,
    /// which exists while the returned [`RobotClaim`] lives. A second claim of the same name
    /// (another `serve` process) fails with [`IpcError::RobotInUse`], so two servers never
    /// publish the same robot's state. Call [`IpcNode::cleanup_dead_nodes`] first: the marker
    /// of a process that died without cleaning up is then removed, not mistaken for a live one.
    pub fn claim_robot(&self, robot: &str) -> Result<RobotClaim, IpcError> {
        use iceoryx2::service::builder::event::EventCreateError;
        let name = service_name(robot, "server")?;
        match self
            .node
            .service_builder(&name)
            .event()
            .max_notifiers(1)
            .max_listeners(1)
            .create()
        {
            Ok(service) => Ok(RobotClaim { _service: service }),
            Err(
                EventCreateError::AlreadyExists | EventCreateError::IsBeingCreatedByAnotherInstance,
            ) => Err(IpcError::RobotInUse {
                name: robot.to_string(),
            }),
            Err(e) => Err(IpcError::service(
                Operation::OpenEventService,
                name.as_str(),
                e,
            )),
        }
    }

    /// The iceoryx2 node.
    pub fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }
}

/// A robot name claimed by this process ([`IpcNode::claim_robot`]); the name is free again when
/// it is dropped (or when the process dies and another node cleans up after it).
pub struct RobotClaim {
    _service: EventFactory,
}

pub(crate) type PubSubFactory<M> =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Wire<M>, ()>;
pub(crate) type EventFactory = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

pub(crate) fn open_services<M: WireMessage>(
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
        .map_err(|e| IpcError::service(Operation::OpenService, name.as_str(), e))?;
    let event = node
        .node
        .service_builder(&name)
        .event()
        .max_notifiers(8)
        .max_listeners(8)
        .max_nodes(32)
        .open_or_create()
        .map_err(|e| IpcError::service(Operation::OpenEventService, name.as_str(), e))?;
    Ok((pubsub, event))
}
