//! The grasping scenarios of the DRAGON paper (Sec. 5.4.2, Fig. 21–24) in the rapier simulator:
//! `grasp-box` (0.32 kg, 0.2 m) and `grasp-cylinder` (1.0 kg, Ø 0.125 m). Each object, handed
//! over between the two sponges (the hand's support falls to zero over 0.5 s), is held through
//! the hand-over and the transport (up/down, along x; the cylinder also turns 0.5 rad in yaw),
//! Alg. 2 estimates its mass within 10 % of the truth (known only to the world), the attitude is
//! back within 0.05 rad less than 1.5 s after the start of the hand-over, the contact forces
//! rapier reports are near ‖f_c^ref‖ = 10 N, and the vectored thrust lowers the yaw joint torques
//! against a joint-torque-only grasp of the same object (seed 0). Both acceptance tests check
//! seeds 0–7 (sensor noise), two at a time in threads.
//!
//! Model (README, "Grasping in the simulator"): each sponge is four balls of radius 0.03 m
//! (±0.01 m across the link, ±0.02 m up and down: the patch of a squeezed sponge ball); the
//! cylinder is held 0.04 m above its centre of mass (held at its middle it crept round the
//! line between the sponges and fell out in the yaw turn for seed 1, and moved > 3 cm for
//! seeds 2 and 3); Alg. 2's running maximum is taken over a two-sample (0.05 s) mean.
//!
//! Measured 2026-12-14 (default sensors), seeds 0 / 1 / 2 / 3: box 0.319 / 0.337 / 0.335 /
//! 0.335 kg, recovery 1.05 / 1.025 / 1.05 / 0.975 s, 0.5–0.7 cm relative motion; cylinder
//! 0.944 / 0.969 / 0.958 / 0.965 kg, recovery 1.325 / 1.30 / 1.30 / 1.30 s (peak ‖e_R‖
//! 0.20–0.21 rad), 2.5 / 2.0 / 2.5 / 2.5 cm relative motion (bound 3 cm), contact forces
//! 9.3–9.5 / 9.1–9.2 N. Seeds 4–7, measured 2026-12-17: box recovery 0.95–1.05 s, cylinder
//! 1.30–1.325 s. Yaw torques, seed 0, thrust vs joints
//! alone: box [4.70, 6.44, 2.54] vs [4.89, 6.83, 2.65] N m, cylinder [4.67, 5.51, 1.30] vs
//! [4.84, 5.87, 1.41] N m.
//!
//! Since 2026-12-17 the acceptance also checks Sec. 5.4.2's "recovery less than 1 s" counted
//! from when the hand has let go (box 0.475–0.55 s, cylinder 0.80–0.825 s), and that the
//! recovery is the time of the ‖e_R‖ peak plus the decay of the attitude PID with Table 2's
//! gains to 0.05 rad (within 0.15 s); `exchanged_weights_relieve_the_yaw_joints_by_30_to_55_percent`
//! pins the relief of DRAGON (92)'s exchanged weight reading (docs/src/fidelity.md, items 1, 4).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_scenarios::grasp::{run_grasp_scenario, GraspOptions, GraspScenario, GraspSummary};
use aerolink_sim::core::control::grasp::GraspWeightReading;
use aerolink_sim::core::control::pose::PoseGains;
use aerolink_sim::core::multilink::{RobotModel, DRAGON_QUAD};

fn run(scenario: GraspScenario, thrust_grasping: bool, duration: f64) -> GraspSummary {
    run_seed(scenario, thrust_grasping, duration, 0)
}

fn run_seed(
    scenario: GraspScenario,
    thrust_grasping: bool,
    duration: f64,
    seed: u64,
) -> GraspSummary {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut options = GraspOptions {
        duration: Some(duration),
        thrust_grasping,
        ..GraspOptions::default()
    };
    options.config.seed = seed;
    let summary = run_grasp_scenario(model, scenario, &options, None).unwrap();
    println!("{}", serde_json::to_string(&summary.to_json()).unwrap());
    summary
}

fn check_acceptance(s: &GraspSummary) {
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    let t_c = s.contact_time.expect("no contact detected");
    let t_r = s.release_time.expect("the hand never let go");
    assert!(t_r > t_c, "released {t_r} before the contact {t_c}");
    assert!(!s.object_slipped, "object slipped ({} m)", s.object_drift);
    let rel = (s.mass_estimate - s.object_mass).abs() / s.object_mass;
    assert!(
        rel < 0.1,
        "mass estimate {} kg vs {} kg",
        s.mass_estimate,
        s.object_mass
    );
    assert!(
        s.recovery_time < 1.5,
        "attitude recovered after {} s",
        s.recovery_time
    );
    // Sec. 5.4.2: "recovery from this divergence (less than 1 s)" after the object "was
    // released by human hand": counted from when our hand has let go (the end of its
    // `hand_release_time` ramp, during which the robot already carries part of the weight).
    let after_let_go = s.recovery_time - GraspOptions::default().hand_release_time;
    assert!(
        after_let_go < 1.0,
        "recovered {after_let_go} s after the hand let go"
    );
    // Where the rest goes: from the peak of ‖e_R‖ (when Alg. 2 has caught up with the weight)
    // the attitude PID of DRAGON (26) with Table 2's gains decays like e^(−ζ ω_n t),
    // ζ ω_n = K_T,d / 2 (ω_n² = K_T,p, 2 ζ ω_n = K_T,d), to the 0.05 rad bound.
    let decay_rate = PoseGains::default().ktau_d.x / 2.0;
    let predicted = s.peak_attitude_error_time
        + (s.max_attitude_error_after_release / 0.05).ln().max(0.0) / decay_rate;
    assert!(
        (s.recovery_time - predicted).abs() < 0.15,
        "recovery {} s, peak {} rad at {} s: predicted {predicted} s",
        s.recovery_time,
        s.max_attitude_error_after_release,
        s.peak_attitude_error_time
    );
}

/// Runs `scenario` for `duration` with sensor-noise seeds 0–7 (two at a time) and checks, for
/// each seed, the acceptance, the contact forces rapier reports (the squeeze the planner asked
/// for, within the sponge's give) and that the transport ended where it was sent, level.
fn check_seeds_0_to_7(scenario: GraspScenario, duration: f64) {
    for pair in [[0u64, 1], [2, 3], [4, 5], [6, 7]] {
        let handles = pair.map(|seed| {
            std::thread::spawn(move || (seed, run_seed(scenario, true, duration, seed)))
        });
        for h in handles {
            let (seed, s) = h.join().unwrap();
            println!("seed {seed}");
            check_acceptance(&s);
            for f in s.contact_force_mean {
                assert!((7.0..13.0).contains(&f), "seed {seed}: contact force {f} N");
            }
            assert!(
                s.final_position_error < 0.05,
                "seed {seed}: {}",
                s.final_position_error
            );
            assert!(
                s.final_orientation_error < 0.05,
                "seed {seed}: {}",
                s.final_orientation_error
            );
        }
    }
}

/// The thrust grasp and the joint-torque-only grasp of the same object, `duration` long:
/// both grasp and release; the plans of eq. 93 (thrust) and eq. 95 (τ_q = −b) show the thrust
/// helping on every yaw joint, and the servos deliver at least 0.5 N m less in sum with it.
/// Returns (thrust, joints only).
fn compare_with_joint_torque_only(
    scenario: GraspScenario,
    duration: f64,
) -> (GraspSummary, GraspSummary) {
    let thrust = run(scenario, true, duration);
    let joints = run(scenario, false, duration);
    for s in [&thrust, &joints] {
        assert_eq!(s.outcome, "completed");
        assert!(s.contact_time.is_some() && s.release_time.is_some());
    }
    let (with, without) = thrust.planned_joint_torque;
    for k in 0..3 {
        assert!(
            with[k].abs() < without[k].abs(),
            "planned joint {k}: {} vs {}",
            with[k],
            without[k]
        );
    }
    let sum = |t: [f64; 3]| t.iter().sum::<f64>();
    assert!(
        sum(thrust.joint_torque_mean) < sum(joints.joint_torque_mean) - 0.5,
        "{:?} vs {:?}",
        thrust.joint_torque_mean,
        joints.joint_torque_mean
    );
    (thrust, joints)
}

#[test]
fn box_is_held_weighed_within_ten_percent_and_attitude_recovers_within_1_5_s_for_seeds_0_to_7() {
    // 22 s: hand-over, hold, up 0.3 m and down, 0.4 m along x.
    check_seeds_0_to_7(GraspScenario::Box, 22.0);
}

#[test]
fn thrust_grasp_needs_less_yaw_joint_torque_than_joint_torque_alone() {
    // Up to 3.5 s after the release (no manoeuvres needed for the comparison).
    let (thrust, joints) = compare_with_joint_torque_only(GraspScenario::Box, 11.0);
    // q2 yaw and q3 yaw: the joints the lateral thrust relieves most.
    for k in [1, 2] {
        assert!(
            thrust.joint_torque_mean[k] < joints.joint_torque_mean[k],
            "joint {k}: {:?} vs {:?}",
            thrust.joint_torque_mean,
            joints.joint_torque_mean
        );
    }
}

#[test]
fn cylinder_is_held_weighed_within_ten_percent_and_attitude_recovers_within_1_5_s_for_seeds_0_to_7()
{
    // 28 s: hand-over, hold, up 0.3 m and down, 0.4 m along x, 0.5 rad yaw turn.
    check_seeds_0_to_7(GraspScenario::Cylinder, 28.0);
}

/// Item 1 of issue 15: with DRAGON (92)'s weights exchanged (W1 = E on F_in, W2 = 4 E on τ_q,
/// the reading that reproduces Sec. 5.4.2's planned torques) the thrust takes 30–55 % of the
/// box's yaw joint load (paper, planned: 30 / 44 / 44 %, sum 44 %), measured on the servos
/// while holding, against the joint-torque-only grasp of the same object.
#[test]
fn exchanged_weights_relieve_the_yaw_joints_by_30_to_55_percent() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let run_with = |thrust_grasping: bool| {
        let options = GraspOptions {
            duration: Some(11.0),
            thrust_grasping,
            weight_reading: GraspWeightReading::Exchanged,
            ..GraspOptions::default()
        };
        run_grasp_scenario(model, GraspScenario::Box, &options, None).unwrap()
    };
    let (thrust, joints) = std::thread::scope(|scope| {
        let t = scope.spawn(|| run_with(true));
        let j = run_with(false);
        (t.join().unwrap(), j)
    });
    println!("{}", serde_json::to_string(&thrust.to_json()).unwrap());
    println!("{}", serde_json::to_string(&joints.to_json()).unwrap());
    for s in [&thrust, &joints] {
        assert_eq!(s.outcome, "completed");
        assert!(!s.object_slipped, "{} m", s.object_drift);
    }
    let relief = |k: usize| 1.0 - thrust.joint_torque_mean[k] / joints.joint_torque_mean[k];
    for k in 0..3 {
        assert!(
            (0.3..0.55).contains(&relief(k)),
            "joint {k}: relief {} ({:?} vs {:?})",
            relief(k),
            thrust.joint_torque_mean,
            joints.joint_torque_mean
        );
    }
    let sum = |t: [f64; 3]| t.iter().sum::<f64>();
    let total = 1.0 - sum(thrust.joint_torque_mean) / sum(joints.joint_torque_mean);
    assert!((0.3..0.55).contains(&total), "sum relief {total}");
    // The contact forces stay at the planned squeeze: the thrust carries what the joints no
    // longer do.
    for f in thrust.contact_force_mean {
        assert!((8.0..12.0).contains(&f), "contact force {f} N");
    }
}

#[test]
fn cylinder_thrust_grasp_needs_less_yaw_joint_torque_than_joint_torque_alone() {
    // Up to 3.5 s after the hand-over (no manoeuvres needed for the comparison).
    compare_with_joint_torque_only(GraspScenario::Cylinder, 12.0);
}

#[test]
fn bad_options_are_refused_with_their_names() {
    use aerolink_scenarios::plate::{run_plate_scenario, PlateOptions, PlateScenario};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let grasp = |options: GraspOptions| {
        run_grasp_scenario(model, GraspScenario::Box, &options, None)
            .unwrap_err()
            .to_string()
    };
    for bad in [f64::NAN, -0.1, f64::INFINITY] {
        let e = grasp(GraspOptions {
            hand_release_time: bad,
            ..GraspOptions::default()
        });
        assert!(e.contains("hand_release_time"), "{e}");
    }
    for bad in [f64::NAN, 0.0, -1.0, 5.5, f64::INFINITY] {
        let e = grasp(GraspOptions {
            object_mass: Some(bad),
            ..GraspOptions::default()
        });
        assert!(e.contains("object_mass"), "{e}");
    }
    let mut options = GraspOptions::default();
    options.contact.lateral_half_spread = f64::NAN;
    let e = grasp(options);
    assert!(e.contains("lateral_half_spread"), "{e}");
    let mut options = PlateOptions::default();
    options.contact.radius = -0.03;
    let e = run_plate_scenario(model, PlateScenario::Side, &options, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("contact radius"), "{e}");
}

/// Measurement harness for the recovery budget (not an acceptance): prints, per seed, where
/// the recovery time goes. `cargo test --release -p aerolink-scenarios --test it
/// grasp_scenarios::recovery_budget -- --ignored --nocapture`.
#[test]
#[ignore]
fn recovery_budget() {
    type Variant = (&'static str, fn(&mut GraspOptions));
    let variants: [Variant; 4] = [
        ("release 0 s", |o| o.hand_release_time = 0.0),
        ("release 0.25 s", |o| o.hand_release_time = 0.25),
        ("smoothing 1", |o| o.mass_smoothing_samples = 1),
        ("K_w x2", |o| o.observer.gain *= 2.0),
    ];
    for scenario in [GraspScenario::Box, GraspScenario::Cylinder] {
        for (name, f) in variants {
            {
                let handles = [0u64, 1].map(|seed| {
                    std::thread::spawn(move || {
                        let model = RobotModel::new(DRAGON_QUAD).unwrap();
                        let mut options = GraspOptions {
                            duration: Some(match scenario {
                                GraspScenario::Box => 11.0,
                                GraspScenario::Cylinder => 12.0,
                            }),
                            ..GraspOptions::default()
                        };
                        options.config.seed = seed;
                        f(&mut options);
                        (
                            seed,
                            run_grasp_scenario(model, scenario, &options, None).unwrap(),
                        )
                    })
                });
                for h in handles {
                    let (seed, s) = h.join().unwrap();
                    println!(
                        "{:?} | {name} | {seed} | rec {:.3} | onset {:?} | peak {:.3} at {:.3} | m {:.3} rise {:?} | drift {:.3} slip {} | tau {:.2?} | planned {:.2?} / {:.2?} | f {:.1?}",
                        scenario,
                        s.recovery_time,
                        s.attitude_error_onset,
                        s.max_attitude_error_after_release,
                        s.peak_attitude_error_time,
                        s.mass_estimate,
                        s.mass_estimate_rise_time,
                        s.object_drift,
                        s.object_slipped,
                        s.joint_torque_mean,
                        s.planned_joint_torque.0,
                        s.planned_joint_torque.1,
                        s.contact_force_mean,
                    );
                }
            }
        }
    }
}

/// Issue 16's mass axis: the box's shape with another mass (`GraspOptions::object_mass`). The
/// simulated body has that mass (the summary reports the body's), and Alg. 2, which never sees it,
/// weighs it within 10 % (the acceptance of the scenarios' own masses).
#[test]
fn a_box_of_another_mass_is_held_and_weighed_as_that_mass() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    for mass in [0.2, 0.8] {
        let options = GraspOptions {
            duration: Some(10.0),
            object_mass: Some(mass),
            manoeuvres: false,
            ..GraspOptions::default()
        };
        let s = run_grasp_scenario(model, GraspScenario::Box, &options, None).unwrap();
        println!("{}", serde_json::to_string(&s.to_json()).unwrap());
        assert_eq!(s.outcome, "completed", "{}", s.outcome);
        // The summary reports the simulated body's mass (rapier's, f32).
        assert!(
            (s.object_mass - mass).abs() <= 1e-6 * mass,
            "{} kg simulated",
            s.object_mass
        );
        assert!(!s.object_slipped, "{mass} kg: slipped {} m", s.object_drift);
        let rel = (s.mass_estimate - mass).abs() / mass;
        assert!(rel < 0.1, "{mass} kg weighed {} kg", s.mass_estimate);
    }
}
