//! Publishing core messages for one robot.

use std::time::{Duration, Instant};

use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::{ipc, BackpressureStrategy, PortFactory as _, ZeroCopySend};

use crate::error::{IpcError, Operation};
use crate::node::{open_services, IpcNode, PubSubFactory};
use crate::wire::{Wire, WireMessage};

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
        let publisher = builder
            .create()
            .map_err(|e| IpcError::transport(Operation::CreatePublisher, e))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::transport(Operation::CreateNotifier, e))?;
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
                .map_err(|e| IpcError::transport(Operation::Loan, e))?;
            let sample = sample.write_payload(Wire(*message));
            let delivered = sample
                .send()
                .map_err(|e| IpcError::transport(Operation::Send, e))?;
            self.notifier
                .notify()
                .map_err(|e| IpcError::transport(Operation::Notify, e))?;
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
