//! The clock of every message timestamp, and iceoryx2's log level.

/// Nanoseconds of `CLOCK_MONOTONIC`: the clock every message timestamp uses (one clock for all
/// processes of a machine).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if rc != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// Lowers iceoryx2's log output to errors (unless `IOX2_LOG_LEVEL` says otherwise): a peer
/// that died is reported by this module, not by iceoryx2's warnings.
pub fn quiet_logs() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
}
