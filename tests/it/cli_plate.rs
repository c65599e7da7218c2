//! `aerolink sim push-plate-side|push-plate-bottom` end to end: both are listed by
//! `sim --list`, the JSON summary has the metric keys (the grasp-only `mass_estimate`
//! and `recovery_time` null), the MCAP log has the plate channels, and a bad `--duration`
//! exits with code 2 naming the argument. (A 3 s run: the push has only just begun; the
//! manipulation itself is tested in `crates/sim/tests/plate_scenarios.rs`.)

use serde_json::Value;

use crate::common::aerolink;

#[test]
fn both_plate_scenarios_are_listed() {
    let out = aerolink(&["sim", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in ["push-plate-side", "push-plate-bottom"] {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} not listed:\n{text}"
        );
    }
}

#[test]
fn push_plate_side_json_has_the_metric_keys_and_mcap_has_the_plate_channels() {
    let dir = std::env::temp_dir().join(format!("aerolink-cli-plate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mcap = dir.join("plate.mcap");
    let out = aerolink(&[
        "sim",
        "push-plate-side",
        "--json",
        "--duration",
        "3",
        "--seed",
        "1",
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
    assert_eq!(j["scenario"], "push-plate-side");
    assert_eq!(j["outcome"], "completed");
    assert!((j["sim_time"].as_f64().expect("sim_time") - 3.0).abs() < 1e-6);
    for key in [
        "final_orientation_error",
        "final_position_error",
        "final_planar_error",
        "displacement_along_n1",
    ] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite() && v >= 0.0, "{key} = {}", j[key]);
    }
    assert!(j["object_slipped"].is_boolean());
    assert!(j["mass_estimate"].is_null());
    assert!(j["recovery_time"].is_null());
    assert_eq!(j["joint_torque_mean"].as_array().map(Vec::len), Some(3));
    assert_eq!(j["object_mass"].as_f64(), Some(1.0));
    assert_eq!(j["goal_position"], serde_json::json!([0.07, 1.15]));
    // One second into the push the plate has moved, but not all the way.
    let moved = j["displacement_along_n1"].as_f64().expect("displacement");
    assert!(moved > 0.0 && moved < 0.5, "moved {moved} m");
    let bytes = std::fs::read(&mcap).expect("MCAP written");
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"), "not an MCAP file");
    for topic in ["/plate/contact", "/plate/wrench_estimate", "/plate/plan"] {
        assert!(
            bytes.windows(topic.len()).any(|w| w == topic.as_bytes()),
            "{topic} missing"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn push_plate_bottom_rejects_a_negative_duration() {
    let out = aerolink(&["sim", "push-plate-bottom", "--duration", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--duration"));
}
