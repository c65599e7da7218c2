//! Issue 18 item 5: what a probe of the CLI found, pinned.
//!
//! * Signals: SIGTERM and SIGINT during `sim --mcap` leave a log the standard reader reads
//!   (footer and summary written) and exit 143 / 130.
//! * `demo` refuses a bad `--duration` before touching `--out`, and an interrupted demo keeps
//!   the earlier log of the flight it was flying (its partial log is `NAME.partial.mcap`).
//! * Output errors: `--json` into `/dev/full` or a closed standard output exits 1 with "write
//!   error"; `watch | head -n 1` stops when the pipe closes (exit 141, quietly); a full
//!   standard error does not make a refusal panic.
//! * A second `serve` of the same robot name is refused (exit 2) without touching its journal;
//!   the name is free again after the first one ends.
//! * `rvm place --threads`: a huge count is refused naming the option; more threads than grid
//!   configurations are capped, and said so.
//! * Metrics of a run shorter than the 2 s settle time are `null`, not 0; an infinite
//!   diagnostic is written as `"inf"`, not `null`.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{finish, signal, spawn, PATIENCE};

const BIN: &str = env!("CARGO_BIN_EXE_aerolink");
const Q: &str = "0,1.5708,0,1.5708,0,1.5708";

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("robustness-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary folder");
    dir
}

/// Waits (bounded) until `path` exists with at least `bytes` bytes.
fn wait_for_file(path: &Path, bytes: u64) {
    let start = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(start.elapsed() < PATIENCE, "{} never grew", path.display());
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// True when the standard reader reads the whole log: the summary section (written with the
/// footer when the logger finishes) and at least one message.
fn readable_mcap(path: &Path) -> bool {
    let bytes = std::fs::read(path).expect("read mcap");
    let summary = matches!(mcap::read::Summary::read(&bytes), Ok(Some(_)));
    let messages = mcap::MessageStream::new(&bytes)
        .map(|s| s.take(10).filter(|m| m.is_ok()).count())
        .unwrap_or(0);
    summary && messages > 0
}

#[test]
fn sigterm_and_sigint_finish_the_mcap_and_exit_143_and_130() {
    let dir = tmp("signals");
    for (sig, code) in [("-TERM", 143), ("-INT", 130)] {
        let file = dir.join(format!("run{sig}.mcap"));
        let child = spawn(&[
            "sim",
            "hover",
            "--duration",
            "120",
            "--mcap",
            file.to_str().unwrap(),
        ]);
        wait_for_file(&file, 100_000);
        assert!(signal(&child, sig));
        let out = finish(child);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{sig}: {stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
        assert!(readable_mcap(&file), "{sig}: {} unreadable", file.display());
    }
}

#[test]
fn demo_refuses_a_bad_duration_without_touching_out() {
    let dir = tmp("demo-duration");
    let earlier = dir.join("transform-proposed.mcap");
    std::fs::write(&earlier, "earlier result").unwrap();
    for d in ["0", "-1", "NaN", "inf", "1e300"] {
        let out = Command::new(BIN)
            .args(["demo", "--duration", d, "--out"])
            .arg(&dir)
            .output()
            .expect("run demo");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--duration {d}: {stderr}");
        assert!(stderr.contains("--duration"), "{stderr}");
        assert!(out.stdout.is_empty(), "--duration {d}: printed a result");
    }
    assert_eq!(std::fs::read_to_string(&earlier).unwrap(), "earlier result");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "files created");
}

#[test]
fn an_interrupted_demo_keeps_the_earlier_log_and_a_readable_partial_one() {
    let dir = tmp("demo-interrupted");
    let earlier = dir.join("transform-proposed.mcap");
    std::fs::write(&earlier, "earlier result").unwrap();
    let mut child = Command::new(BIN)
        .args(["demo", "--duration", "60", "--out"])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start demo");
    let partial = dir.join("transform-proposed.partial.mcap");
    wait_for_file(&partial, 100_000);
    assert!(signal(&child, "-TERM"));
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() && start.elapsed() < PATIENCE {
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = finish(child);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert_eq!(std::fs::read_to_string(&earlier).unwrap(), "earlier result");
    assert!(readable_mcap(&partial), "the partial log is unreadable");
    // The demo stopped after the interrupted flight: no other log.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "{stderr}");
}

#[test]
fn output_errors_exit_1_with_write_error() {
    let args = ["dragon", "hover", "--joints", Q, "--json"];
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    let out = Command::new(BIN)
        .args(args)
        .stdout(full)
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("write error"), "{stderr}");
    // A closed standard output (`>&-`).
    let out = Command::new("sh")
        .arg("-c")
        .arg("exec \"$0\" \"$@\" >&-")
        .arg(BIN)
        .args(args)
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("write error"), "{stderr}");
    // A full standard error does not turn a refusal into a panic (exit 101).
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    let out = Command::new(BIN)
        .args(["sim", "hover", "--dt", "0"])
        .stderr(full)
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    // A redirection to /dev/null is not a closed output.
    let out = Command::new(BIN)
        .args(args)
        .stdout(Stdio::null())
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(0));
}

/// Waits until a served robot `name` publishes (a `watch --count 1` succeeds).
fn wait_served(name: &str) {
    let out = Command::new(BIN)
        .args(["watch", "--name", name, "--count", "1", "--timeout", "30"])
        .output()
        .expect("watch");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_second_serve_of_the_same_name_is_refused_and_watch_stops_on_a_closed_pipe() {
    let dir = tmp("serve");
    let name = format!("t{}-dup", std::process::id());
    let first = spawn(&[
        "serve",
        "hover",
        "--name",
        &name,
        "--realtime",
        "--duration",
        "60",
    ]);
    wait_served(&name);
    let journal = dir.join("second.jsonl");
    let out = Command::new(BIN)
        .args([
            "serve",
            "hover",
            "--name",
            &name,
            "--duration",
            "1",
            "--journal",
        ])
        .arg(&journal)
        .output()
        .expect("second serve");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("already served"), "{stderr}");
    assert!(!journal.exists(), "the refused server created its journal");

    // `watch | head -n 1`: read one line, close the pipe; watch must stop by itself.
    let mut watch = Command::new(BIN)
        .args(["watch", "--name", &name, "--timeout", "30"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("watch");
    let stdout = watch.stdout.take().expect("stdout");
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).expect("a line");
    assert!(line.starts_with('{'), "{line}");
    // The reader is dropped here: the pipe is closed.
    let start = Instant::now();
    let status = loop {
        if let Some(s) = watch.try_wait().expect("wait") {
            break Some(s);
        }
        if start.elapsed() > Duration::from_secs(10) {
            let _ = watch.kill();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let status = status.expect("watch ran on after the pipe closed");
    assert_eq!(status.code(), Some(141));
    let mut stderr = String::new();
    if let Some(mut e) = watch.stderr.take() {
        use std::io::Read as _;
        let _ = e.read_to_string(&mut stderr);
    }
    assert!(stderr.is_empty(), "EPIPE is not an error message: {stderr}");

    assert!(signal(&first, "-INT"));
    let out = finish(first);
    assert_eq!(out.status.code(), Some(130));
    // The name is free again.
    let out = Command::new(BIN)
        .args(["serve", "hover", "--name", &name, "--duration", "0.2"])
        .output()
        .expect("third serve");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn rvm_place_threads_are_bounded_and_capped_at_the_work() {
    let out = crate::common::aerolink(&["rvm", "place", "--threads", "100000000000"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--threads"), "{stderr}");
    let out = crate::common::aerolink(&[
        "rvm",
        "place",
        "--step",
        "0.5",
        "--threads",
        "200",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let evaluated = v["evaluated"].as_u64().expect("evaluated");
    assert!(evaluated < 200);
    assert_eq!(v["threads"].as_u64(), Some(evaluated));
    assert!(stderr.contains("capped"), "{stderr}");
}

#[test]
fn short_runs_have_null_metrics_and_infinite_diagnostics_say_so() {
    let json = |args: &[&str]| -> Value {
        let out = crate::common::aerolink(args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let short = json(&["sim", "hover", "--duration", "0.5", "--json"]);
    assert_eq!(short["metric_samples"], 0);
    for key in [
        "rms_e_r",
        "rms_e_R",
        "gimbal_rate_rms",
        "max_position_error",
    ] {
        assert!(short[key].is_null(), "{key}: {}", short[key]);
    }
    let long = json(&["sim", "hover", "--duration", "2.5", "--json"]);
    assert!(long["metric_samples"].as_u64().unwrap() > 0);
    assert_eq!(long["rms_e_r"].as_array().map(Vec::len), Some(3));
    // A grasp run that ends before the release: its after-release metrics are null.
    let grasp = json(&["sim", "grasp-box", "--duration", "0.1", "--json"]);
    assert_eq!(grasp["hold_samples"], 0);
    for key in [
        "joint_torque_mean",
        "contact_force_mean",
        "max_attitude_error_after_release",
        "max_position_error_after_release",
    ] {
        assert!(grasp[key].is_null(), "{key}: {}", grasp[key]);
    }
    // The level normal form never reaches a critical roll inertia: "inf", not null.
    let osc = json(&["dragon", "oscillation", "--joints", Q, "--json"]);
    assert_eq!(osc["axes"][0]["critical_roll_inertia"], "inf");
}
