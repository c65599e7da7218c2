//! Receiving core messages for one robot.

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::{ipc, ZeroCopySend};

use crate::error::{IpcError, Operation};
use crate::node::{open_services, IpcNode, SUBSCRIBER_BUFFER};
use crate::wire::{Wire, WireMessage};

/// How long [`MessageSubscriber::wait`] of a polling subscriber (no listener) sleeps at most
/// before it returns, so that loops built on it look again soon.
pub const POLL_SLEEP: Duration = Duration::from_millis(1);

/// Receives messages of type `M` for one robot.
///
/// Two kinds: [`Self::new`] also listens to the service's event, so that [`Self::wait`] sleeps
/// until a publisher notifies (for processes that sleep between messages, e.g. `watch`);
/// [`Self::polling`] has no listener and is read at the reader's own rate with
/// [`Self::try_receive`] (a control loop taking the newest setpoint at the start of each
/// cycle: no wake-up, and publishers notify nobody on its behalf).
pub struct MessageSubscriber<M: WireMessage>
where
    Wire<M>: ZeroCopySend,
{
    subscriber: Subscriber<ipc::Service, Wire<M>, ()>,
    listener: Option<Listener<ipc::Service>>,
}

impl<M: WireMessage> MessageSubscriber<M>
where
    Wire<M>: ZeroCopySend,
{
    /// A subscriber on `aerolink/<robot>/<M::SUFFIX>` (with the service's history, if any) and
    /// a listener of its event: [`Self::wait`] sleeps until a publisher notifies.
    pub fn new(node: &IpcNode, robot: &str) -> Result<Self, IpcError> {
        Self::create(node, robot, true)
    }

    /// A subscriber on `aerolink/<robot>/<M::SUFFIX>` without a listener, for a reader that
    /// polls at its own rate ([`Self::try_receive`], [`Self::take_newest_with`]);
    /// [`Self::wait`] then only sleeps (at most [`POLL_SLEEP`]).
    pub fn polling(node: &IpcNode, robot: &str) -> Result<Self, IpcError> {
        Self::create(node, robot, false)
    }

    fn create(node: &IpcNode, robot: &str, listen: bool) -> Result<Self, IpcError> {
        let (service, event) = open_services::<M>(node, robot)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(SUBSCRIBER_BUFFER)
            .history_request(M::HISTORY)
            .create()
            .map_err(|e| IpcError::transport(Operation::CreateSubscriber, e))?;
        let listener = if listen {
            Some(
                event
                    .listener_builder()
                    .create()
                    .map_err(|e| IpcError::transport(Operation::CreateListener, e))?,
            )
        } else {
            None
        };
        Ok(Self {
            subscriber,
            listener,
        })
    }

    /// Whether this subscriber listens to the event ([`Self::new`]) or polls
    /// ([`Self::polling`]).
    pub fn listens(&self) -> bool {
        self.listener.is_some()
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

    /// Calls `f` on every queued message in order, in place, and returns how many there were
    /// (0: nothing new). The last one is the newest: a control loop calls this once at the
    /// start of its cycle.
    pub fn take_newest_with(&self, mut f: impl FnMut(&M)) -> Result<usize, IpcError> {
        let mut n = 0;
        while self.receive_with(&mut f)? {
            n += 1;
        }
        Ok(n)
    }

    /// Sleeps until a publisher notifies or `timeout` passes; returns whether notified. A
    /// signal (Ctrl-C) ends the sleep early as "not notified": the caller's stop flag decides.
    /// A polling subscriber ([`Self::polling`]) sleeps `timeout` but at most [`POLL_SLEEP`] and
    /// returns `false`.
    pub fn wait(&self, timeout: Duration) -> Result<bool, IpcError> {
        let Some(listener) = self.listener.as_ref() else {
            std::thread::sleep(timeout.min(POLL_SLEEP));
            return Ok(false);
        };
        match listener.timed_wait(|_| {}, timeout) {
            Ok(n) => Ok(n > 0),
            Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(false),
            Err(e) => Err(IpcError::transport(Operation::Wait, e)),
        }
    }

    /// Takes pending notifications without sleeping.
    pub fn clear_notifications(&self) -> Result<(), IpcError> {
        if let Some(listener) = self.listener.as_ref() {
            listener
                .try_wait(|_| {})
                .map_err(|e| IpcError::transport(Operation::Wait, e))?;
        }
        Ok(())
    }

    /// Waits up to `timeout` for the next message: returns at once when one is queued,
    /// otherwise sleeps on the event until a publisher notifies (a polling subscriber looks
    /// again every [`POLL_SLEEP`]).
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
