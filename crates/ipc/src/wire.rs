//! The wire wrapper that carries iceoryx2's `ZeroCopySend` for the core's `#[repr(C)]` messages.

use core::fmt;

use aerolink_core::messages::{MessageHeader, PoseSetpointMsg, RvmSetpoint, RvmState, StateSample};
use iceoryx2::prelude::ZeroCopySend;

/// A core message in shared memory: `#[repr(transparent)]`, so its layout is the core's
/// `#[repr(C)]` struct; it exists only to carry iceoryx2's `ZeroCopySend`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Wire<M>(pub M);

/// The core messages that travel over iceoryx2, each with its service suffix.
pub trait WireMessage: Copy + fmt::Debug + 'static + private::Sealed {
    /// Last part of the service name, `aerolink/<robot>/<SUFFIX>`.
    const SUFFIX: &'static str;
    /// Whether the service keeps the newest samples when a receiver falls behind (state) or
    /// applies the publisher's backpressure (setpoints).
    const SAFE_OVERFLOW: bool;
    /// Samples kept for late subscribers.
    const HISTORY: usize;
    /// Header of the message.
    fn header(&self) -> &MessageHeader;
}

mod private {
    pub trait Sealed {}
}

macro_rules! wire_message {
    ($ty:ty, $name:literal, $suffix:literal, $overflow:expr, $history:expr) => {
        // SAFETY: `$ty` is a `#[repr(C)]` struct of integers and `f64` arrays only (no pointers,
        // references or handles), and `Wire` is `#[repr(transparent)]`; the type name is fixed
        // and versioned so that every process (and language) agrees on it.
        unsafe impl ZeroCopySend for Wire<$ty> {
            unsafe fn type_name() -> &'static str {
                $name
            }
        }
        impl private::Sealed for $ty {}
        impl WireMessage for $ty {
            const SUFFIX: &'static str = $suffix;
            const SAFE_OVERFLOW: bool = $overflow;
            const HISTORY: usize = $history;
            fn header(&self) -> &MessageHeader {
                &self.header
            }
        }
    };
}

wire_message!(
    PoseSetpointMsg,
    "aerolink.PoseSetpointMsg.v1",
    "setpoint",
    false,
    0
);
wire_message!(StateSample, "aerolink.StateSample.v2", "state", true, 1);
wire_message!(
    RvmSetpoint,
    "aerolink.RvmSetpoint.v1",
    "rvm-setpoint",
    false,
    0
);
wire_message!(RvmState, "aerolink.RvmState.v1", "rvm-state", true, 1);
