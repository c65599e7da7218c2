//! Receiving core messages for one robot.

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::{ipc, ZeroCopySend};

use crate::error::{IpcError, Operation};
use crate::node::{open_services, IpcNode, SUBSCRIBER_BUFFER};
use crate::wire::{Wire, WireMessage};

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
            .map_err(|e| IpcError::transport(Operation::CreateSubscriber, e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| IpcError::transport(Operation::CreateListener, e))?;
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
            .map_err(|e| IpcError::transport(Operation::Receive, e))?
            .map(|s| s.payload().0))
    }

    /// Calls `f` on the next message in place (no copy), if any; returns whether there was one.
    pub fn receive_with(&self, f: impl FnOnce(&M)) -> Result<bool, IpcError> {
        match self
            .subscriber
            .receive()
            .map_err(|e| IpcError::transport(Operation::Receive, e))?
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
            Err(e) => Err(IpcError::transport(Operation::Wait, e)),
        }
    }

    /// Takes pending notifications without sleeping.
    pub fn clear_notifications(&self) -> Result<(), IpcError> {
        self.listener
            .try_wait(|_| {})
            .map_err(|e| IpcError::transport(Operation::Wait, e))?;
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
