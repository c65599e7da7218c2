//! `aerolink demo` flies the paper's experiments in the simulator and leaves one valid MCAP file
//! per run: read back with the `mcap` crate, every file has the Foxglove channels
//! (`/tf` as `foxglove.FrameTransforms`, `/scene` as `foxglove.SceneUpdate`, and the JSON
//! channels of setpoint, estimate, errors, wrenches, command and allocation), messages on each,
//! and log times that never go backwards.

use std::collections::BTreeMap;
use std::process::Command;

use serde_json::Value;

#[test]
fn the_demo_writes_valid_mcap_files_for_every_flight() {
    let out = std::env::temp_dir().join(format!("aerolink-demo-test-{}", std::process::id()));
    let result = Command::new(env!("CARGO_BIN_EXE_aerolink"))
        .args(["demo", "--json", "--duration", "2.5", "--out"])
        .arg(&out)
        .output()
        .expect("run the demo");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let v: Value = serde_json::from_slice(&result.stdout).expect("JSON");
    let flights = v["flights"].as_array().expect("flights");
    assert_eq!(flights.len(), 6);
    for f in flights {
        let path = f["mcap"].as_str().expect("mcap path");
        let bytes = std::fs::read(path).expect("read mcap");
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut schemas: BTreeMap<String, String> = BTreeMap::new();
        let mut last = 0u64;
        for message in mcap::MessageStream::new(&bytes).expect("mcap stream") {
            let message = message.expect("valid message");
            assert!(message.log_time >= last, "{path}: log time went backwards");
            last = message.log_time;
            *counts.entry(message.channel.topic.clone()).or_default() += 1;
            if let Some(schema) = &message.channel.schema {
                schemas.insert(message.channel.topic.clone(), schema.name.clone());
            }
        }
        for topic in [
            "/tf",
            "/scene",
            "/setpoint",
            "/state_estimate",
            "/errors",
            "/wrench",
            "/command",
            "/allocation",
        ] {
            assert!(
                counts.get(topic).copied().unwrap_or(0) > 0,
                "{path}: no messages on {topic}: {counts:?}"
            );
        }
        assert_eq!(schemas["/tf"], "foxglove.FrameTransforms");
        assert_eq!(schemas["/scene"], "foxglove.SceneUpdate");
        // 40 Hz control for the simulated time (a diverged run stops early but stays valid).
        let sim_time = f["sim_time"].as_f64().unwrap();
        let expected = (sim_time * 40.0).floor() as usize;
        assert!(
            counts["/command"] + 1 >= expected,
            "{path}: {} commands for {sim_time} s",
            counts["/command"]
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
