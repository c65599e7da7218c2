//! The IPC layer's error type.

/// What the IPC layer was doing when iceoryx2 refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operation {
    /// Building a node name.
    NodeName,
    /// Creating the process's node.
    CreateNode,
    /// Building a service name.
    ServiceName,
    /// Opening or creating a publish-subscribe service.
    OpenService,
    /// Opening or creating an event service.
    OpenEventService,
    /// Creating a publisher port.
    CreatePublisher,
    /// Creating a notifier port.
    CreateNotifier,
    /// Loaning a sample from shared memory.
    Loan,
    /// Sending a sample.
    Send,
    /// Notifying listeners.
    Notify,
    /// Creating a subscriber port.
    CreateSubscriber,
    /// Creating a listener port.
    CreateListener,
    /// Receiving a sample.
    Receive,
    /// Waiting for a notification.
    Wait,
}

impl core::fmt::Display for Operation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let s = match self {
            Operation::NodeName => "build the node name",
            Operation::CreateNode => "create the iceoryx2 node",
            Operation::ServiceName => "build the service name",
            Operation::OpenService => "open the service",
            Operation::OpenEventService => "open the event service",
            Operation::CreatePublisher => "create the publisher",
            Operation::CreateNotifier => "create the notifier",
            Operation::Loan => "loan a sample",
            Operation::Send => "send a sample",
            Operation::Notify => "notify the listeners",
            Operation::CreateSubscriber => "create the subscriber",
            Operation::CreateListener => "create the listener",
            Operation::Receive => "receive a sample",
            Operation::Wait => "wait for a notification",
        };
        f.write_str(s)
    }
}

/// An error of the IPC layer.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// A robot name that cannot be part of a service name.
    #[error("robot name {name:?}: use 1–64 characters of A–Z, a–z, 0–9, '-', '_'")]
    RobotName {
        /// The refused name (at most 80 characters of it).
        name: String,
    },
    /// Another process already serves a robot of this name ([`crate::IpcNode::claim_robot`]).
    #[error("robot name {name:?} is already served by another process (aerolink/{name}/server exists); stop it or choose another name")]
    RobotInUse {
        /// The robot name.
        name: String,
    },
    /// iceoryx2 refused an operation; `reason` is iceoryx2's error, as it names it.
    #[error("iceoryx2: could not {operation}{}: {reason}", service.as_ref().map(|s| format!(" {s}")).unwrap_or_default())]
    Transport {
        /// What was being done.
        operation: Operation,
        /// The service concerned, when there is one.
        service: Option<String>,
        /// iceoryx2's error value, formatted (its error types are many and not all `Error`).
        reason: String,
    },
}

impl IpcError {
    /// iceoryx2 refused `operation`.
    pub(crate) fn transport(operation: Operation, e: impl core::fmt::Debug) -> Self {
        IpcError::Transport {
            operation,
            service: None,
            reason: format!("{e:?}"),
        }
    }

    /// iceoryx2 refused `operation` on `service`.
    pub(crate) fn service(operation: Operation, service: &str, e: impl core::fmt::Debug) -> Self {
        IpcError::Transport {
            operation,
            service: Some(service.to_string()),
            reason: format!("{e:?}"),
        }
    }
}
