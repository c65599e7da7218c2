//! `aerolink sim grasp-box` end to end: the JSON summary has the metric keys with
//! values of the right kind, the MCAP log is written with the grasp channels, and a bad
//! `--duration` exits with code 2 naming the argument. (A 3 s run: the robot is still closing,
//! so no contact and no estimate yet, `mass_estimate`, `recovery_time` and the hold means are
//! null; the grasp
//! itself is tested in `crates/sim/tests/grasp_scenarios.rs`.)

use serde_json::Value;

use crate::common::aerolink;

#[test]
fn grasp_box_json_has_the_metric_keys_and_mcap_has_the_grasp_channels() {
    let dir = std::env::temp_dir().join(format!("aerolink-cli-grasp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mcap = dir.join("grasp.mcap");
    let out = aerolink(&[
        "sim",
        "grasp-box",
        "--json",
        "--duration",
        "3",
        "--seed",
        "2",
        "--mcap",
        mcap.to_str().expect("utf-8 path"),
    ]);
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(j["scenario"], "grasp-box");
    assert_eq!(j["outcome"], "completed");
    assert!((j["sim_time"].as_f64().expect("sim_time") - 3.0).abs() < 1e-6);
    for key in ["final_orientation_error", "final_position_error"] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite() && v >= 0.0, "{key} = {}", j[key]);
    }
    // Before the hand-over: no estimate and no recovery yet (null, not a placeholder 0).
    for key in ["mass_estimate", "recovery_time"] {
        assert!(j.get(key).is_some_and(Value::is_null), "{key} = {}", j[key]);
    }
    assert!(j["object_slipped"].is_boolean());
    // No hold yet: the hold means are null, not placeholder zeros (issue 18 item 5).
    assert_eq!(j["hold_samples"], 0);
    assert!(
        j["joint_torque_mean"].is_null(),
        "{}",
        j["joint_torque_mean"]
    );
    assert_eq!(j["object_mass"].as_f64(), Some(0.32));
    // Before the hand-over: no contact yet.
    assert!(j["contact_time"].is_null());
    let bytes = std::fs::read(&mcap).expect("MCAP written");
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"), "not an MCAP file");
    for topic in ["/grasp/contact", "/grasp/wrench_estimate"] {
        assert!(
            bytes.windows(topic.len()).any(|w| w == topic.as_bytes()),
            "{topic} missing"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn grasp_box_rejects_a_negative_duration() {
    let out = aerolink(&["sim", "grasp-box", "--duration", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--duration"));
}

#[test]
fn object_mass_replaces_the_grasped_mass_and_is_refused_elsewhere() {
    let out = aerolink(&[
        "sim",
        "grasp-box",
        "--duration",
        "5",
        "--object-mass",
        "0.75",
        "--json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    // After the hand-over (4 s) the summary reports the simulated body's mass (f32).
    let simulated = j["object_mass"].as_f64().expect("object_mass");
    assert!((simulated - 0.75).abs() < 1e-6, "{simulated} kg");
    for (args, needle) in [
        (
            &["sim", "grasp-box", "--object-mass", "0"][..],
            "--object-mass",
        ),
        (
            &["sim", "grasp-box", "--object-mass", "nan"][..],
            "--object-mass",
        ),
        (
            &["sim", "grasp-cylinder", "--object-mass", "6"][..],
            "--object-mass",
        ),
        (
            &["sim", "push-plate-side", "--object-mass", "1"][..],
            "--object-mass",
        ),
        (&["sim", "hover", "--object-mass", "1"][..], "--object-mass"),
        (
            &["sim", "rvm-sag", "--object-mass", "1"][..],
            "--object-mass",
        ),
    ] {
        let out = aerolink(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
