//! Issue 15, item 6: the servo region of DRAGON Sec. 3.1.3 / App. C–D, simulation against
//! analysis at cells far from the boundaries. The quad hovers in the Fig. 6(c) pose
//! (`vertical-rhombus`) for 5 s with the gimbal roll servos of eq. 13 at k_φ,p = ω_n²,
//! k_φ,d = 2 ζ ω_n; a run is *unstable* when it diverges or its gyro power above 1 Hz exceeds
//! 10 × that of the same method with the default servo (25 rad/s, 0.7) — the criterion of
//! `examples/servo_region_sim.rs`. The analysis verdict is computed here by the analysis code
//! of `crates/analysis/examples/servo_region.rs` (D_conv and eq. 163, continuous and sampled at
//! 40 Hz with one period of latency):
//!
//! * ω_n 25 rad/s, ζ 0.02: the analysis says the conventional method is unstable (boundaries
//!   0.105 continuous, 0.070 at 40 Hz + 1 period) and the proposed stable; so does the
//!   simulation;
//! * ω_n 25 rad/s, ζ 0.7 (the default): both stable in both;
//! * the source simulator's servo (the effort-PID model, ω_n 93.8 rad/s, ζ 0.094): the
//!   analysis predicts both methods stable (D_conv boundary 0.050, 40 Hz 0.015 / 0); the
//!   simulation agrees.

#[path = "../../../analysis/examples/common/servo_model.rs"]
mod servo_model;

#[path = "../../../analysis/examples/common/fig6c_region.rs"]
mod fig6c_region;

use aerolink_core::control::ControlMethod;
use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions, ScenarioSummary};
use aerolink_sim::config::GimbalServoModel;
use fig6c_region::{Fig6c, Form};
use servo_model::Method;

/// The roll servo of a run: eq. 13 with (ω_n, ζ), or another model.
#[derive(Debug, Clone, Copy)]
enum Servo {
    Pd(f64, f64),
    Model(GimbalServoModel),
}

fn run(method: ControlMethod, servo: Servo) -> ScenarioSummary {
    let mut options = ScenarioOptions {
        method,
        duration: Some(5.0),
        ..ScenarioOptions::default()
    };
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
fn simulation_agrees_with_the_analysis_far_from_the_region_boundary() {
    let analysis = Fig6c::new().expect("analysis");
    let methods = [ControlMethod::Conventional, ControlMethod::Proposed];
    // (servo, its (ω_n, ζ) for the analysis); the first is the criterion's baseline.
    let cells = [
        (Servo::Pd(25.0, 0.7), (25.0, 0.7)),
        (Servo::Pd(25.0, 0.02), (25.0, 0.02)),
        (Servo::Model(GimbalServoModel::source_pid()), (93.8, 0.094)),
    ];
    let handles: Vec<_> = methods
        .iter()
        .flat_map(|&m| (0..cells.len()).map(move |c| (m, c)))
        .map(|(m, c)| {
            let servo = cells[c].0;
            std::thread::spawn(move || (m, c, run(m, servo)))
        })
        .collect();
    let runs: Vec<_> = handles
        .into_iter()
        .map(|h| h.join().expect("thread"))
        .collect();
    let baseline = |m: ControlMethod| {
        runs.iter()
            .find(|(rm, c, _)| *rm == m && *c == 0)
            .map(|r| high_band_power(&r.2))
            .expect("baseline")
    };
    for (m, c, s) in &runs {
        let (servo, (w, z)) = cells[*c];
        let ratio = high_band_power(s) / baseline(*m);
        let simulated_unstable = s.diverged.is_some() || ratio > 10.0;
        let method = match m {
            ControlMethod::Conventional => Method::Conventional,
            _ => Method::Proposed,
        };
        let continuous = analysis.unstable(method, w, z, Form::Continuous);
        let sampled = analysis.unstable(method, w, z, Form::Sampled(1));
        println!(
            "{m:?} {servo:?}: {} | gyro > 1 Hz x{ratio:.1} | analysis unstable: continuous {continuous}, 40 Hz + 1 period {sampled}",
            s.outcome
        );
        assert_eq!(
            continuous, sampled,
            "{m:?} {servo:?}: not a cell far from the boundary"
        );
        assert_eq!(
            simulated_unstable, continuous,
            "{m:?} {servo:?}: simulation ({}, x{ratio:.1}) vs analysis",
            s.outcome
        );
    }
}
