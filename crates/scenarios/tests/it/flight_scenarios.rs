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

/// Alg. 1 (large-thrust avoidance, DRAGON Sec. 3.6.1, eq. 75–76) in flight: with it on, the
/// aerial transformation of Fig. 12 and the Fig. 6(c) hover complete, and in every control
/// cycle the refined thrusts stay within Δλ = 1.5 N (Table 2) of the rough ones of stage 1,
/// ‖λ − λ_tr‖∞ ≤ Δλ. In the transformation Alg. 1 must have engaged (without it the gap
/// reaches 12.65 N and one rotor its 30 N limit, measured 2026-12-17, seed 0).
#[test]
fn large_thrust_avoidance_keeps_the_thrust_gap_within_delta_lambda_in_flight() {
    let handles = [Scenario::Transform, Scenario::VerticalRhombus].map(|scenario| {
        std::thread::spawn(move || {
            let mut options = ScenarioOptions::default();
            options.allocator.large_thrust_avoidance = true;
            let s = run_scenario(model(), scenario, &options, &mut []).expect("run");
            (scenario, options.allocator.thrust_gap_threshold, s)
        })
    });
    for h in handles {
        let (scenario, delta_lambda, s) = h.join().expect("thread");
        println!(
            "{scenario:?}: {} | rms e_r {:.3?} e_R {:.3?} | max λ {:.2} gap {:.2} step {:.2} | engaged {:?}",
            s.outcome,
            s.rms_e_r,
            s.rms_e_rot,
            s.max_thrust,
            s.max_thrust_gap,
            s.max_thrust_step,
            s.large_thrust_cycles
        );
        assert!(s.diverged.is_none(), "{scenario:?}: {}", s.outcome);
        assert!(
            s.max_thrust_gap <= delta_lambda + 1e-6,
            "{scenario:?}: gap {} N",
            s.max_thrust_gap
        );
        if scenario == Scenario::Transform {
            assert!(s.large_thrust_cycles.0 > 0, "Alg. 1 never engaged");
        }
    }
}

/// Measurement harness (not an acceptance): Alg. 1 on in the transformation for seeds 1 and 2.
/// `cargo test -p aerolink-scenarios --test it flight_scenarios::alg1_seeds -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn alg1_seeds() {
    let handles = [1u64, 2].map(|seed| {
        std::thread::spawn(move || {
            let mut options = ScenarioOptions::default();
            options.allocator.large_thrust_avoidance = true;
            options.config.seed = seed;
            let s = run_scenario(model(), Scenario::Transform, &options, &mut []).expect("run");
            format!(
                "seed {seed}: {} | rms e_r {:.3?} e_R {:.3?} | max λ {:.2} gap {:.2} step {:.2} | engaged {:?}",
                s.outcome,
                s.rms_e_r,
                s.rms_e_rot,
                s.max_thrust,
                s.max_thrust_gap,
                s.max_thrust_step,
                s.large_thrust_cycles
            )
        })
    });
    for h in handles {
        println!("{}", h.join().expect("thread"));
    }
}
