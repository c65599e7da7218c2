//! Setpoint latency between two processes: iceoryx2 (shared memory) next to the same bytes over
//! a loopback UDP socket, all in the same run.
//!
//! Two measurements, each for both transports:
//!
//! * **Publish-to-visible latency** of a `PoseSetpointMsg` sent every 200 µs: the receiver
//!   stamps each arrival with `CLOCK_MONOTONIC` (shared by both processes) and reports
//!   p50/p99/max of `arrival − send timestamp` (the timestamp is taken before the publisher
//!   loans and sends). Readers: busy-spinning (iceoryx2 `try_receive` on a polling subscriber;
//!   UDP non-blocking `recv`), and, for comparison with the earlier figures, sleeping (iceoryx2
//!   woken by its event; UDP blocking `recv`). A spinning reader wants a core of its own: on a
//!   loaded machine it competes with the sender and its tails are the scheduler's.
//! * **Age of the setpoint when the controller uses it**: the receiver is a control loop at
//!   1 kHz (absolute deadlines, `thread::sleep`) that polls at the start of each cycle, keeps the
//!   newest setpoint and records its age `now − timestamp` (no wake-up per setpoint, as
//!   `aerolink serve` does). With setpoints every 200 µs the age is the phase between the two
//!   clocks (uniform in [0, 200] µs) plus the transport's latency.
//!
//! The bench process is the publisher; it starts itself again as the receiver
//! (`AEROLINK_IPC_BENCH_ROLE`), which prints "ready" (UDP: its port), then one line
//! `n p50 p99 max` [µs]. The load average (`/proc/loadavg`) is printed before and after.
//!
//! The sender also reports how long its publish call takes (timestamp → call returned), which
//! separates the sender's work from the hand-over to the reader's CPU.
//!
//! `cargo bench --bench ipc_latency` (20,000 messages or control cycles per row); without
//! `--bench` (e.g. from `cargo test --benches`) a quick run of 500; `AEROLINK_IPC_BENCH_N=K`
//! sets the count, `AEROLINK_IPC_BENCH_PIN=1` pins reader and sender to CPUs of their own.

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use aerolink::core::messages::{MessageHeader, MessageKind, PoseSetpointMsg};
use aerolink::ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber};

const ROLE: &str = "AEROLINK_IPC_BENCH_ROLE";
/// Interval between setpoints.
const INTERVAL: Duration = Duration::from_micros(200);
/// Control period of the age measurement (1 kHz).
const CONTROL_PERIOD: Duration = Duration::from_millis(1);
const WARMUP: usize = 100;
/// Bound of every receiver (a lost sender does not hang the bench).
const RECEIVER_LIMIT: Duration = Duration::from_secs(120);

fn message(seq: u64) -> PoseSetpointMsg {
    PoseSetpointMsg {
        header: MessageHeader::new(MessageKind::PoseSetpoint, seq, monotonic_ns()),
        link_count: 4,
        position: [0.1, 0.2, 1.0],
        ..PoseSetpointMsg::default()
    }
}

/// The message's bytes as they lie in memory (what the UDP baseline sends: no serialisation,
/// like the shared-memory path).
fn as_bytes(m: &PoseSetpointMsg) -> &[u8] {
    // SAFETY: `PoseSetpointMsg` is `#[repr(C)]` of u32/u64/f64 fields without padding (its size is
    // the sum of its fields, pinned by a core unit test), so every byte is initialised.
    unsafe {
        std::slice::from_raw_parts(
            (m as *const PoseSetpointMsg).cast::<u8>(),
            std::mem::size_of::<PoseSetpointMsg>(),
        )
    }
}

/// The send timestamp of a datagram (header bytes 16..24), if it is long enough.
fn udp_timestamp(buf: &[u8]) -> Option<u64> {
    Some(u64::from_ne_bytes(buf.get(16..24)?.try_into().ok()?))
}

fn report(mut lat: Vec<u64>) -> String {
    if lat.is_empty() {
        return "0 ? ? ?".into();
    }
    lat.sort_unstable();
    let q = |p: f64| lat[((lat.len() as f64 - 1.0) * p).round() as usize] as f64 / 1000.0;
    format!(
        "{} {:.1} {:.1} {:.1}",
        lat.len(),
        q(0.5),
        q(0.99),
        *lat.last().unwrap_or(&0) as f64 / 1000.0
    )
}

/// The receiving side of a transport: announces itself, then yields send timestamps.
#[allow(clippy::large_enum_variant)] // reason: one per process, built once, never moved in the loop
enum Reader {
    Udp {
        socket: UdpSocket,
        buf: [u8; 2048],
    },
    Iox {
        sub: SetpointSubscriber,
        _node: IpcNode,
    },
}

impl Reader {
    fn new(udp: bool, listen: bool, nonblocking: bool) -> Self {
        if udp {
            let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
            if nonblocking {
                socket.set_nonblocking(true).unwrap();
            } else {
                socket
                    .set_read_timeout(Some(Duration::from_millis(100)))
                    .unwrap();
            }
            println!("{}", socket.local_addr().unwrap().port());
            Reader::Udp {
                socket,
                buf: [0; 2048],
            }
        } else {
            let robot = std::env::var("AEROLINK_IPC_BENCH_ROBOT").unwrap();
            let node = IpcNode::new("bench-recv").unwrap();
            let sub = if listen {
                SetpointSubscriber::new(&node, &robot).unwrap()
            } else {
                SetpointSubscriber::polling(&node, &robot).unwrap()
            };
            println!("ready");
            Reader::Iox { sub, _node: node }
        }
    }

    /// The send timestamp of the next queued message, without waiting.
    fn poll(&mut self) -> Option<u64> {
        match self {
            Reader::Udp { socket, buf } => match socket.recv(&mut buf[..]) {
                Ok(n) => udp_timestamp(buf.get(..n)?),
                Err(_) => None,
            },
            Reader::Iox { sub, .. } => sub.try_receive().unwrap().map(|m| m.header.timestamp_ns),
        }
    }

    /// Sleeps until a message may be there (blocking `recv`, the iceoryx2 event).
    fn sleep(&mut self) -> Option<u64> {
        match self {
            Reader::Udp { .. } => self.poll(),
            Reader::Iox { sub, .. } => {
                sub.wait(Duration::from_millis(100)).unwrap();
                self.poll()
            }
        }
    }
}

/// Pins this thread to CPU `cpu` (the reader to the last CPU, the sender to the first, see
/// [`pinned`]); whether it worked.
fn pin(cpu: usize) -> bool {
    // SAFETY: `set` is a plain bit set on the stack, initialised by CPU_ZERO; pid 0 = this thread.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        libc::CPU_SET(cpu, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
    }
}

fn cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `AEROLINK_IPC_BENCH_PIN=1` (and more than one CPU): reader and sender pinned to CPUs of their
/// own. Off by default: on a machine shared with other work a pinned reader cannot move away from
/// the CPU that others' processes are using.
fn pinned() -> bool {
    cpus() > 1 && std::env::var("AEROLINK_IPC_BENCH_PIN").is_ok_and(|v| v == "1")
}

/// Receiver side of one row.
fn receiver(role: &str, count: usize) {
    if pinned() {
        pin(cpus() - 1);
    }
    let udp = role.starts_with("udp");
    let total = count + WARMUP;
    let mut lat = Vec::with_capacity(total);
    let deadline = Instant::now() + RECEIVER_LIMIT;
    match role {
        "iox-age" | "udp-age" => {
            let mut reader = Reader::new(udp, false, true);
            let mut newest: Option<u64> = None;
            let mut next = Instant::now() + CONTROL_PERIOD;
            while lat.len() < total && Instant::now() < deadline {
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
                next += CONTROL_PERIOD;
                // The start of a control cycle: take what arrived, keep the newest.
                while let Some(ts) = reader.poll() {
                    newest = Some(newest.map_or(ts, |n| n.max(ts)));
                }
                if let Some(ts) = newest {
                    lat.push(monotonic_ns().saturating_sub(ts));
                }
            }
        }
        _ => {
            let sleeping = role == "iox-event" || role == "udp-block";
            let mut reader = Reader::new(udp, role == "iox-event", !sleeping);
            while lat.len() < total && Instant::now() < deadline {
                let got = if sleeping {
                    reader.sleep()
                } else {
                    reader.poll()
                };
                if let Some(ts) = got {
                    lat.push(monotonic_ns().saturating_sub(ts));
                }
                // One notification may stand for several samples: take them all (a blocking
                // socket would block here instead; each datagram has its own `recv`).
                if role == "iox-event" {
                    while lat.len() < total {
                        let Some(ts) = reader.poll() else { break };
                        lat.push(monotonic_ns().saturating_sub(ts));
                    }
                }
            }
        }
    }
    let measured = lat.split_off(WARMUP.min(lat.len()));
    println!("{}", report(measured));
}

/// Publishes every [`INTERVAL`] to the receiver of `role` (a child process) until it reports;
/// returns the receiver's line and the sender's (duration of the publish call).
fn run(role: &str, count: usize) -> (String, String) {
    if pinned() {
        pin(0);
    }
    let robot = format!("bench{}-{role}", std::process::id());
    let mut child = Command::new(std::env::current_exe().unwrap())
        .env(ROLE, role)
        .env("AEROLINK_IPC_BENCH_ROBOT", &robot)
        .env("AEROLINK_IPC_BENCH_COUNT", count.to_string())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        let line = lines.next().and_then(|l| l.ok()).unwrap_or_default();
        let _ = tx.send(());
        line
    });
    let done = || rx.try_recv().is_ok();
    let limit = Instant::now() + RECEIVER_LIMIT;
    // Sender side: how long the publish call takes (timestamp taken → call returned).
    let mut calls = Vec::with_capacity(count + WARMUP);
    if role.starts_with("udp") {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        socket
            .connect(("127.0.0.1", first.parse::<u16>().unwrap()))
            .unwrap();
        let mut seq = 0;
        while !done() && Instant::now() < limit {
            seq += 1;
            let m = message(seq);
            // After the receiver has finished its socket is gone: errors are expected then.
            let _ = socket.send(as_bytes(&m));
            calls.push(monotonic_ns().saturating_sub(m.header.timestamp_ns));
            std::thread::sleep(INTERVAL);
        }
    } else {
        let node = IpcNode::new("bench-send").unwrap();
        let publisher = SetpointPublisher::new(&node, &robot, Delivery::Latest).unwrap();
        while publisher.subscribers() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut seq = 0;
        while !done() && Instant::now() < limit {
            seq += 1;
            let m = message(seq);
            publisher.publish(&m).unwrap();
            calls.push(monotonic_ns().saturating_sub(m.header.timestamp_ns));
            std::thread::sleep(INTERVAL);
        }
    }
    let result = reader.join().unwrap_or_default();
    let _ = child.wait();
    calls.truncate(count + WARMUP);
    let calls = calls.split_off(WARMUP.min(calls.len()));
    (result, report(calls))
}

fn row(label: &str, line: &str) {
    let f: Vec<&str> = line.split_whitespace().collect();
    println!(
        "{label:<52} {:>8} {:>10} {:>10} {:>10}",
        f.first().unwrap_or(&"?"),
        f.get(1).unwrap_or(&"?"),
        f.get(2).unwrap_or(&"?"),
        f.get(3).unwrap_or(&"?")
    );
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn main() {
    if let Ok(role) = std::env::var(ROLE) {
        let count = std::env::var("AEROLINK_IPC_BENCH_COUNT")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(1000);
        receiver(&role, count);
        return;
    }
    let full = std::env::args().any(|a| a == "--bench");
    let count = std::env::var("AEROLINK_IPC_BENCH_N")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(if full { 20_000 } else { 500 });
    println!(
        "PoseSetpointMsg ({} bytes) between two processes, one every {} µs; {count} messages \
         (age: control cycles at {} Hz) per row; {} CPUs, {}; load average before: {}",
        std::mem::size_of::<PoseSetpointMsg>(),
        INTERVAL.as_micros(),
        1.0 / CONTROL_PERIOD.as_secs_f64(),
        cpus(),
        if pinned() {
            "reader and sender pinned"
        } else {
            "not pinned"
        },
        loadavg()
    );
    println!(
        "{:<52} {:>8} {:>10} {:>10} {:>10}",
        "measurement", "n", "p50 [µs]", "p99 [µs]", "max [µs]"
    );
    let mut p50 = std::collections::HashMap::new();
    for (role, label) in [
        ("iox-poll", "publish-to-visible, iceoryx2, reader spinning"),
        (
            "udp-poll",
            "publish-to-visible, UDP, non-blocking reader spinning",
        ),
        (
            "iox-event",
            "publish-to-visible, iceoryx2, reader woken by event",
        ),
        ("udp-block", "publish-to-visible, UDP, blocking recv"),
        (
            "iox-age",
            "age at use, iceoryx2, 1 kHz control loop polling",
        ),
        ("udp-age", "age at use, UDP, 1 kHz control loop polling"),
    ] {
        let (r, calls) = run(role, count);
        let f: Vec<&str> = r.split_whitespace().collect();
        if let Some(v) = f.get(1).and_then(|v| v.parse::<f64>().ok()) {
            p50.insert(role, v);
        }
        row(label, &r);
        if role.ends_with("poll") {
            row("  (sender: the publish call itself)", &calls);
        }
    }
    if let (Some(i), Some(u)) = (p50.get("iox-poll"), p50.get("udp-poll")) {
        println!(
            "p50 publish-to-visible, spinning readers: UDP / iceoryx2 = {:.1}",
            u / i.max(1e-3)
        );
    }
    println!("load average after: {}", loadavg());
}
