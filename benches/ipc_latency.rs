//! One-way latency of a `PoseSetpointMsg` between two processes: iceoryx2 (shared memory, the
//! receiver woken by the iceoryx2 event, and the receiver spinning on `receive()`), next to the
//! same bytes over a loopback UDP socket (blocking `recv`), all in the same run.
//!
//! The bench process is the publisher; it starts itself again as the receiver
//! (`AEROLINK_IPC_BENCH_ROLE`), which stamps every arrival with `CLOCK_MONOTONIC` (shared by both
//! processes) and reports p50/p99/max of `arrival − send timestamp`. Messages are sent every
//! 200 µs so that queueing does not add to the latency.
//!
//! `cargo bench --bench ipc_latency` (20,000 messages per transport); without `--bench` (e.g.
//! from `cargo test --benches`) a quick run of 500 messages.

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use aerolink::core::messages::{MessageHeader, MessageKind, PoseSetpointMsg};
use aerolink::ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber};

const ROLE: &str = "AEROLINK_IPC_BENCH_ROLE";
const INTERVAL: Duration = Duration::from_micros(200);
const WARMUP: usize = 100;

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

fn report(mut lat: Vec<u64>) -> String {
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

/// Receiver side: prints "ready" (UDP: the port), then one line `n p50 p99 max` [µs].
fn receiver(role: &str, count: usize) {
    let total = count + WARMUP;
    let mut lat = Vec::with_capacity(total);
    match role {
        "udp" => {
            let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
            socket
                .set_read_timeout(Some(Duration::from_secs(20)))
                .unwrap();
            println!("{}", socket.local_addr().unwrap().port());
            let mut buf = [0u8; 2048];
            while lat.len() < total {
                let Ok(n) = socket.recv(&mut buf) else { break };
                let now = monotonic_ns();
                if n >= 24 {
                    let ts = u64::from_ne_bytes(buf[16..24].try_into().unwrap());
                    lat.push(now.saturating_sub(ts));
                }
            }
        }
        _ => {
            let robot = std::env::var("AEROLINK_IPC_BENCH_ROBOT").unwrap();
            let node = IpcNode::new("bench-recv").unwrap();
            let sub = SetpointSubscriber::new(&node, &robot).unwrap();
            println!("ready");
            let deadline = Instant::now() + Duration::from_secs(60);
            let spin = role == "iox-spin";
            while lat.len() < total && Instant::now() < deadline {
                if !spin {
                    sub.wait(Duration::from_millis(100)).unwrap();
                }
                while let Some(m) = sub.try_receive().unwrap() {
                    lat.push(monotonic_ns().saturating_sub(m.header.timestamp_ns));
                }
            }
        }
    }
    let measured = lat.split_off(WARMUP.min(lat.len()));
    println!("{}", report(measured));
}

fn run(role: &str, count: usize) -> String {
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
    let total = (count + WARMUP) as u64;
    if role == "udp" {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        socket
            .connect(("127.0.0.1", first.parse::<u16>().unwrap()))
            .unwrap();
        for seq in 1..=total {
            let m = message(seq);
            socket.send(as_bytes(&m)).unwrap();
            std::thread::sleep(INTERVAL);
        }
    } else {
        let node = IpcNode::new("bench-send").unwrap();
        let publisher = SetpointPublisher::new(&node, &robot, Delivery::Reliable).unwrap();
        while publisher.subscribers() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        for seq in 1..=total {
            publisher.publish(&message(seq)).unwrap();
            std::thread::sleep(INTERVAL);
        }
    }
    let result = lines.next().unwrap().unwrap();
    let _ = child.wait();
    result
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
    let count = if full { 20_000 } else { 500 };
    println!(
        "one-way latency of PoseSetpointMsg ({} bytes) between two processes, {count} messages every {} µs",
        std::mem::size_of::<PoseSetpointMsg>(),
        INTERVAL.as_micros()
    );
    println!(
        "{:<34} {:>8} {:>10} {:>10} {:>10}",
        "transport", "n", "p50 [µs]", "p99 [µs]", "max [µs]"
    );
    for (role, label) in [
        ("iox-event", "iceoryx2, receiver woken by event"),
        ("iox-spin", "iceoryx2, receiver spinning"),
        ("udp", "UDP loopback, blocking recv"),
    ] {
        let r = run(role, count);
        let f: Vec<&str> = r.split_whitespace().collect();
        println!(
            "{label:<34} {:>8} {:>10} {:>10} {:>10}",
            f.first().unwrap_or(&"?"),
            f.get(1).unwrap_or(&"?"),
            f.get(2).unwrap_or(&"?"),
            f.get(3).unwrap_or(&"?")
        );
    }
}
