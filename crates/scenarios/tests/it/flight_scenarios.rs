//! The flight scenarios with the core's controller in the rapier world:
//!
//! * `hover` with the proposed controller: RMS e_r ≤ 0.02 m per axis and RMS e_R ≤ 0.02 rad
//!   after 2 s with the default sensor noise (issue acceptance);
//! * the oscillation of Sec. 3.1.3: with a fast, lightly damped gimbal servo (k_φ,p = 2500 s⁻²,
//!   k_φ,d = 5 s⁻¹, inside the region where eq. 38–39 predict an unstable G(s) for the
//!   conventional method in the Fig. 6(c) pose) the conventional controller diverges and the
//!   proposed one does not; with the default servo both fly.

use aerolink_core::control::ControlMethod;
use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions};

fn model() -> RobotModel<4> {
    RobotModel::new(DRAGON_QUAD).expect("quad")
}

#[test]
fn hover_with_the_proposed_controller_stays_within_two_centimetres() {
    let options = ScenarioOptions::default();
    let s = run_scenario(model(), Scenario::Hover, &options, &mut []).expect("run");
    assert!(s.diverged.is_none(), "{}", s.outcome);
    assert!((s.sim_time - 20.0).abs() < 1e-6);
    for axis in 0..3 {
        assert!(s.rms_e_r[axis] <= 0.02, "RMS e_r {:?}", s.rms_e_r);
        assert!(s.rms_e_rot[axis] <= 0.02, "RMS e_R {:?}", s.rms_e_rot);
    }
}

#[test]
fn a_lightly_damped_fast_servo_makes_only_the_conventional_method_diverge() {
    let run = |method, servo: Option<(f64, f64)>| {
        let mut options = ScenarioOptions {
            method,
            duration: Some(6.0),
            ..ScenarioOptions::default()
        };
        if let Some((kp, kd)) = servo {
            options.config.gimbal_servo.roll_kp = kp;
            options.config.gimbal_servo.roll_kd = kd;
        }
        run_scenario(model(), Scenario::VerticalRhombus, &options, &mut []).expect("run")
    };
    let fast = Some((2500.0, 5.0));
    let conventional_fast = run(ControlMethod::Conventional, fast);
    let proposed_fast = run(ControlMethod::Proposed, fast);
    assert!(
        conventional_fast.diverged.is_some(),
        "{}",
        conventional_fast.outcome
    );
    assert!(
        proposed_fast.diverged.is_none(),
        "{}",
        proposed_fast.outcome
    );
    let conventional = run(ControlMethod::Conventional, None);
    assert!(conventional.diverged.is_none(), "{}", conventional.outcome);
}

#[test]
fn a_push_on_the_last_link_is_rejected_by_both_controllers() {
    // 20 N sideways for 0.1 s on the end of link 4 at t = 5 s: the CoG is knocked off by more
    // than 2 cm and both controllers bring it back within 1 cm and 0.02 rad by t = 15 s.
    for method in [ControlMethod::Proposed, ControlMethod::Conventional] {
        let options = ScenarioOptions {
            method,
            ..ScenarioOptions::default()
        };
        let s = run_scenario(model(), Scenario::Disturbance, &options, &mut []).expect("run");
        assert!(s.diverged.is_none(), "{method:?}: {}", s.outcome);
        assert!(
            s.max_position_error > 0.02,
            "{method:?}: push not felt ({})",
            s.max_position_error
        );
        assert!(
            s.final_error.0 < 0.01 && s.final_error.1 < 0.02,
            "{method:?}: {:?}",
            s.final_error
        );
    }
}

/// Measurement harness for Alg. 1 (not an acceptance): transform and vertical-rhombus with and
/// without large-thrust avoidance. `cargo test -p aerolink-scenarios --test it
/// flight_scenarios::alg1_budget -- --ignored --nocapture`.
#[test]
#[ignore]
fn alg1_budget() {
    let handles = [Scenario::Transform, Scenario::VerticalRhombus].map(|scenario| {
        std::thread::spawn(move || {
            let mut lines = Vec::new();
            for on in [false, true] {
                let mut options = ScenarioOptions::default();
                options.allocator.large_thrust_avoidance = on;
                let s = run_scenario(model(), scenario, &options, &mut []).expect("run");
                lines.push(format!(
                    "{scenario:?} alg1={on} | {} | rms e_r {:.3?} e_R {:.3?} | max λ {:.2} gap {:.2} step {:.2} | engaged {:?} | sat {:.2}",
                    s.outcome,
                    s.rms_e_r,
                    s.rms_e_rot,
                    s.max_thrust,
                    s.max_thrust_gap,
                    s.max_thrust_step,
                    s.large_thrust_cycles,
                    s.saturation_time
                ));
            }
            lines
        })
    });
    for h in handles {
        for l in h.join().unwrap() {
            println!("{l}");
        }
    }
}
