//! Issue 15, item 6: the servo region of DRAGON Sec. 3.1.3 / App. C–D, simulation against
//! analysis. The quad hovers in the Fig. 6(c) pose (`vertical-rhombus`) for 5 s with the gimbal
//! roll servos of eq. 13 at k_φ,p = ω_n², k_φ,d = 2 ζ ω_n; a run is *unstable* when it diverges
//! or its gyro power above 1 Hz (after 2 s) exceeds 1e-2 (rad/s)² (RMS 0.1 rad/s; the default
//! servo's runs: 1–3e-5) — the criterion of the root crate's `examples/servo_region_sim.rs`.
//! The analysis verdict is computed here by `aerolink_analysis::servo_region` (the analysis of
//! `crates/analysis/examples/servo_region.rs`: D_conv and eq. 163, continuous and sampled at
//! 40 Hz with one period of latency), at cells far from its boundaries:
//!
//! * ω_n 25 rad/s, ζ 0.02: the analysis says the conventional method is unstable (boundaries
//!   0.105 continuous, 0.070 at 40 Hz + 1 period) and the proposed stable; so does the
//!   simulation (the conventional diverges within 1.5 s);
//! * ω_n 25 rad/s, ζ 0.7 (the default): both stable in both.
//!
//! And the source simulator's servo (the effort-PID model, ω_n 93.8 rad/s, ζ 0.094; divergence
//! bound raised to 1000 rad/s, because its lightly damped swings after the first commands sum
//! past the default bound of 100 rad/s on |ω_root| + Σ|q̇| within 0.05 s): the analysis
//! predicts both methods stable (D_conv boundary 0.050, at 40 Hz 0.015 / 0). The proposed method
//! agrees (asserted). **The conventional method does not**: it flies in a sustained 5–10 Hz
//! oscillation (gyro power 0.55 (rad/s)², gimbal rates 9 rad/s RMS, 2026-12-17) — a documented
//! disagreement (docs/src/fidelity.md, item 6), pinned here so that a change of either side
//! shows.

use aerolink_analysis::servo_region::{Form, Method, PoseRegion};
use aerolink_core::control::ControlMethod;
use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions, ScenarioSummary};
use aerolink_sim::config::GimbalServoModel;

/// The roll servo of a run: eq. 13 with (ω_n, ζ), or another model.
#[derive(Debug, Clone, Copy)]
enum Servo {
    Pd(f64, f64),
    Model(GimbalServoModel),
}

/// Gyro power above 1 Hz of an oscillating run [(rad/s)²].
const OSCILLATING: f64 = 1e-2;

fn run(method: ControlMethod, servo: Servo) -> ScenarioSummary {
    let mut options = ScenarioOptions {
        method,
        duration: Some(5.0),
        ..ScenarioOptions::default()
    };
    if matches!(servo, Servo::Model(_)) {
        options.config.divergence.max_angular_rate = 1000.0;
    }
    match servo {
        Servo::Pd(w, z) => {
            options.config.gimbal_servo.roll_kp = w * w;
            options.config.gimbal_servo.roll_kd = 2.0 * z * w;
        }
        Servo::Model(m) => options.config.gimbal_servo_model = m,
    }
    let model = RobotModel::new(DRAGON_QUAD).expect("quad");
    run_scenario(model, Scenario::VerticalRhombus, &options, &mut []).expect("run")
}

fn high_band_power(s: &ScenarioSummary) -> f64 {
    s.gyro_band_power.iter().skip(1).sum()
}

#[test]
fn simulation_against_the_analysis_in_the_fig6c_pose() {
    // The analysis at eq. 15's I_φ (4.80e-3), as the boundary tables of fidelity.md.
    let i_phi = RobotModel::new(DRAGON_QUAD).expect("quad").roll_inertia()[0];
    let analysis = PoseRegion::quad_fig6c(i_phi).expect("analysis");
    let methods = [ControlMethod::Conventional, ControlMethod::Proposed];
    // (servo, its (ω_n, ζ) for the analysis, whether simulation and analysis agree).
    let cells = [
        (Servo::Pd(25.0, 0.7), (25.0, 0.7), true),
        (Servo::Pd(25.0, 0.02), (25.0, 0.02), true),
        (
            Servo::Model(GimbalServoModel::source_pid()),
            (93.8, 0.094),
            false,
        ),
    ];
    let handles: Vec<_> = methods
        .iter()
        .flat_map(|&m| (0..cells.len()).map(move |c| (m, c)))
        .map(|(m, c)| {
            let servo = cells[c].0;
            std::thread::spawn(move || (m, c, run(m, servo)))
        })
        .collect();
    for h in handles {
        let (m, c, s) = h.join().expect("thread");
        let (servo, (w, z), agree) = cells[c];
        let power = high_band_power(&s);
        let simulated_unstable = s.diverged.is_some() || power > OSCILLATING;
        let method = match m {
            ControlMethod::Conventional => Method::Conventional,
            _ => Method::Proposed,
        };
        let continuous = analysis.unstable(method, w, z, Form::Continuous);
        let sampled = analysis.unstable(method, w, z, Form::Sampled(1));
        println!(
            "{m:?} {servo:?}: {} | gyro power > 1 Hz {power:.2e} | analysis unstable: continuous {continuous}, 40 Hz + 1 period {sampled}",
            s.outcome
        );
        assert_eq!(
            continuous, sampled,
            "{m:?} {servo:?}: not a cell far from the boundary"
        );
        // The documented disagreement: the conventional method with the source servo.
        let expected = if agree || method == Method::Proposed {
            continuous
        } else {
            !continuous
        };
        assert_eq!(
            simulated_unstable, expected,
            "{m:?} {servo:?}: simulation ({}, {power:.2e}) vs analysis {continuous}",
            s.outcome
        );
    }
}
