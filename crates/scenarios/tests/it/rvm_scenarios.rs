//! The RVM paper's experiments (Sec. V) in the simulator.
//!
//! * `rvm-disturbance`: with the RVMs on, the 2 % settling time of the tip after a force
//!   impulse is at least 10× shorter than with them off. The off case is settled by the bar's
//!   structural damping alone (minutes), so its settling time comes from the decay-rate fit of
//!   the bar's vibration energy over the 9–10 s window between impulses (the paper's spacing for
//!   that case), extrapolated to 2 % — not from minutes of simulation.
//! * The det-optimal placement (1.15, 1.95) m (Fig. 4) settles no slower than a placement with
//!   the inner module at the node of mode 2 (found by bisection on the core's φ₂).
//! * `rvm-sag`: the gravity compensation brings the tip from its sag to within 2 cm of zero.
//! * The estimator (least squares on the mode shapes + Kalman filter) follows the true tip
//!   deflection within 5 mm RMS while the impulses hit.
//! * The MCAP log draws the bar as a `foxglove.SceneUpdate` line strip.

use aerolink_core::beam::ModalBeam;
use aerolink_scenarios::rvm::{run_rvm_scenario, RvmOptions, RvmScenario, RvmSummary};

fn disturbance(
    rvm: bool,
    modules: &[f64],
    duration: f64,
    mcap: Option<std::path::PathBuf>,
) -> RvmSummary {
    let options = RvmOptions {
        rvm,
        modules: modules.to_vec(),
        duration: Some(duration),
        seed: 3,
        mcap,
        ..RvmOptions::default()
    };
    let s = run_rvm_scenario(RvmScenario::Disturbance, &options).expect("run");
    println!(
        "{}",
        serde_json::to_string(&s.to_json()).unwrap_or_default()
    );
    s
}

/// Inner-module position at a node of mode 2 of the bar with modules (x, 1.95): fixed point
/// of x ↦ node of φ₂ (bisection on the sign change of φ₂ inside the bar).
fn mode2_node() -> f64 {
    let spec = RvmOptions::default().spec;
    let mut x = 1.5;
    for _ in 0..20 {
        let modules = [spec.module_template(0, x), spec.module_template(1, 1.95)];
        let beam = ModalBeam::<2, 2>::new(spec.bar, modules).expect("beam");
        let phi2 = |s: f64| beam.values_at(s).expect("values").phi[1];
        let (mut a, mut b) = (0.3, 1.9);
        assert!(phi2(a) * phi2(b) < 0.0, "no node of mode 2 in (0.3, 1.9)");
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if phi2(a) * phi2(m) <= 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        x = 0.5 * (a + b);
    }
    x
}

#[test]
fn rvms_settle_impulses_ten_times_faster_and_det_optimal_placement_is_no_worse() {
    let on = disturbance(true, &[1.15, 1.95], 12.0, None);
    let off = disturbance(false, &[1.15, 1.95], 20.0, None);
    assert!(on.settlings.len() >= 2 && !off.settlings.is_empty());
    assert!(on.settlings.iter().all(|s| s.direct), "{:?}", on.settlings);
    assert!(on.settling_time.is_finite() && off.settling_time.is_finite());
    println!(
        "settling: on {:.2} s, off {:.1} s (decay rate {:.4} 1/s)",
        on.settling_time, off.settling_time, off.settlings[0].decay_rate
    );
    assert!(
        on.settling_time * 10.0 <= off.settling_time,
        "on {} s vs off {} s",
        on.settling_time,
        off.settling_time
    );
    assert!(
        on.estimator_tip_error_rms < 5e-3,
        "estimator tip error {} m",
        on.estimator_tip_error_rms
    );
    let node = mode2_node();
    let log = std::env::temp_dir().join(format!("rvm_scenarios_{}.mcap", std::process::id()));
    let near_node = disturbance(true, &[node, 1.95], 12.0, Some(log.clone()));
    check_log(&log, 12.0);
    let _ = std::fs::remove_file(&log);
    println!(
        "placement: det-optimal (1.15, 1.95) {:.2} s, node of mode 2 ({node:.3}, 1.95) {:.2} s",
        on.settling_time, near_node.settling_time
    );
    assert!(
        near_node.settling_time.is_nan() || on.settling_time <= near_node.settling_time,
        "det-optimal {} s vs near node {} s",
        on.settling_time,
        near_node.settling_time
    );
}

/// The MCAP log holds `/scene` updates with the bar as a line strip of N+1 points at ≈ 50 Hz
/// and the `/rvm` state channel.
fn check_log(path: &std::path::Path, duration: f64) {
    let bytes = std::fs::read(path).expect("log written");
    let mut scenes = 0usize;
    let mut rvm = 0usize;
    for m in mcap::MessageStream::new(&bytes).expect("valid MCAP") {
        let m = m.expect("message");
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON message");
        match m.channel.topic.as_str() {
            "/scene" => {
                scenes += 1;
                let line = &v["entities"][0]["lines"][0];
                assert_eq!(line["type"], 0, "line strip");
                let n = RvmOptions::default().segments;
                assert_eq!(line["points"].as_array().map(|p| p.len()), Some(n + 1));
            }
            "/rvm" => rvm += 1,
            _ => {}
        }
    }
    let expected = (duration * 50.0) as usize;
    assert!(
        scenes + 2 >= expected && scenes <= expected + 2,
        "{scenes} scene updates"
    );
    assert_eq!(
        rvm,
        scenes - 1,
        "one /rvm message per scene update but the last"
    );
}

#[test]
fn gravity_compensation_cancels_the_sag() {
    let options = RvmOptions {
        seed: 1,
        ..RvmOptions::default()
    };
    let s = run_rvm_scenario(RvmScenario::Sag, &options).expect("run");
    println!(
        "{}",
        serde_json::to_string(&s.to_json()).unwrap_or_default()
    );
    assert!(
        s.tip_deflection_before < -0.5,
        "sag {}",
        s.tip_deflection_before
    );
    assert!(
        s.tip_deflection_after.abs() < 0.02,
        "tip after {} m",
        s.tip_deflection_after
    );
}
