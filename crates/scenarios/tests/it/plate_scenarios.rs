//! The plate scenarios of the DRAGON paper (Sec. 5.3, Fig. 17–20, Table 3) in the rapier
//! simulator: the hatch plate (0.8 m, 1 kg, on rails with μ N = 3.5 N) is pushed on its side and
//! dragged by its bottom to the paper's goals with eq. 169–172 (end-effector feedback), the
//! whole-body QP planner (eq. 173–176) and the reaction-force feed-forward (eq. 177).
//!
//! The checks compare rapier's true plate pose with the goals written here from the paper
//! (not with the scenario's own error figures), and the forces rapier reports with the statics
//! of the plate (μ m g, m g − f_n).
//!
//! Tolerance along n_1: 2 cm — 4 % of the 0.5 m travel, two thirds of the sponge ball's radius.
//! The manipulation ends when the plate is within 5 mm of its goal (`GOAL_TOLERANCE`) and the
//! robot then holds; what remains is the plate coasting on after the end, which the rail
//! friction (≥ 1.7 m/s² on 1 kg) keeps to millimetres at the ≤ 0.05 m/s it then has. Measured
//! final errors (2026-12-17, seeds 0–2 of the turned runs): 3.2–3.7 mm (side), 1.7–2.1 mm
//! (bottom).
//!
//! The plate slides on its rails with rapier's per-point Coulomb friction
//! (`PLATE_FRICTION_MODEL`; why: aerolink-sim's test `plate_friction_twist`). Measured
//! 2026-12-17 (default sensors, seed 0, 10 s runs): side: moved 0.496 m, final |ψ| 0.0007 rad
//! (peak 0.037 rad on the way: the point push turns the plate and eq. 170 turns it back, as in
//! Fig. 18(a)), mean push while sliding 3.22 N, rails 9.78 N; bottom: moved 0.498 m, final
//! |ψ| 0.0029 rad (peak 0.049 rad), mean sponge force 4.87 N, rails 4.90 N. Each run takes
//! ≈ 10 s here (debug build, rapier at opt-level 3).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_scenarios::plate::{
    run_plate_scenario, PlateOptions, PlateScenario, PlateSummary, PLATE_MASS, TRAVEL,
};
use aerolink_sim::config::FrictionModel;
use aerolink_sim::core::multilink::{RobotModel, DRAGON_QUAD};
use std::sync::OnceLock;

/// Paper, Sec. 5.3.1: r_obj^des = [0.07, 1.15] m, ψ^des = 0; Sec. 5.3.2: [−0.04, 0.6] m, 0.
const SIDE_GOAL: [f64; 2] = [0.07, 1.15];
const BOTTOM_GOAL: [f64; 2] = [-0.04, 0.6];
/// Table 3 (proposed method, App. E): final |ψ_obj − ψ_obj^des| \[rad\], side contact.
const SIDE_YAW_BOUND: f64 = 0.03;
/// Table 3: final |ψ_obj − ψ_obj^des| \[rad\], bottom contact.
const BOTTOM_YAW_BOUND: f64 = 0.02;
/// Initial yaw error of the disturbed runs \[rad\] (Fig. 18(a): the side push's deviation
/// reached 0.08 rad).
const TURNED: f64 = 0.08;
/// Along n_1 (module doc) \[m\].
const POSITION_TOLERANCE: f64 = 0.02;
const GRAVITY: f64 = 9.80665;

fn yaw_bound(scenario: PlateScenario) -> f64 {
    match scenario {
        PlateScenario::Side => SIDE_YAW_BOUND,
        PlateScenario::Bottom => BOTTOM_YAW_BOUND,
    }
}

fn goal_of(scenario: PlateScenario) -> [f64; 2] {
    match scenario {
        PlateScenario::Side => SIDE_GOAL,
        PlateScenario::Bottom => BOTTOM_GOAL,
    }
}

fn run(scenario: PlateScenario, options: PlateOptions) -> PlateSummary {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let summary = run_plate_scenario(model, scenario, &options, None).unwrap();
    println!("{}", serde_json::to_string(&summary.to_json()).unwrap());
    summary
}

/// The plate's final pose (rapier) against the paper's goal: yaw within Table 3's error of 0
/// (0.03 rad side, 0.02 rad bottom), the centre within 2 cm of the goal along n_1 = +y, having
/// come 0.5 m.
fn check_reached(s: &PlateSummary, scenario: PlateScenario) {
    let goal = goal_of(scenario);
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    assert_eq!(s.planner_failures, 0);
    let ([x, y, z], yaw) = s.final_pose;
    assert!(
        yaw.abs() <= yaw_bound(scenario),
        "{}: final yaw {yaw} rad",
        s.scenario
    );
    assert!(
        (goal[1] - y).abs() <= POSITION_TOLERANCE,
        "final y {y} m vs the goal {} m",
        goal[1]
    );
    // It started TRAVEL before the goal (and was moved, not placed there).
    assert!((s.start[1] - (goal[1] - TRAVEL)).abs() < 1e-12);
    assert!(
        y - s.start[1] >= TRAVEL - POSITION_TOLERANCE,
        "moved {} m",
        y - s.start[1]
    );
    // Still on its rails, flat.
    assert!((z - 1.0).abs() < 0.01, "plate height {z}");
    assert!(s.max_plate_tilt < 0.05, "tilt {}", s.max_plate_tilt);
    assert!(
        !s.object_slipped,
        "contact lost {}",
        s.contact_lost_fraction
    );
    assert!(s.goal_time.is_some());
    // App. E leaves the position along n_2 free ((r^des − r(t∞)) · n_1 = 0 only): x is not
    // checked (seed 0, not turned: side 13 cm off, bottom 5.6 cm off).
    let _ = x;
}

#[test]
fn side_push_reaches_the_papers_goal_with_the_orientation_kept() {
    let s = run(PlateScenario::Side, PlateOptions::default());
    check_reached(&s, PlateScenario::Side);
    // Sliding at about constant speed the sponge's push balances the rail friction μ m g = 3.5 N
    // (plus m a while it speeds up or slows down).
    let push = s.push_force_mean.expect("the plate slid");
    assert!((push - 3.5).abs() < 0.7, "mean push {push} N");
    // The whole weight rests on the rails.
    let rails = s.support_force_mean.expect("the plate slid");
    assert!(
        (rails - PLATE_MASS * GRAVITY).abs() < 0.5,
        "rails carry {rails} N"
    );
}

#[test]
fn bottom_drag_reaches_the_papers_goal_with_the_orientation_kept() {
    let s = run(PlateScenario::Bottom, PlateOptions::default());
    check_reached(&s, PlateScenario::Bottom);
    // f_n of eq. 177 (5 N up, half the weight): the sponge carries it and the rails the rest.
    let sponge = s.push_force_mean.expect("the plate slid");
    assert!((sponge - 5.0).abs() < 1.0, "sponge force {sponge} N");
    let rails = s.support_force_mean.expect("the plate slid");
    assert!(
        (rails - (PLATE_MASS * GRAVITY - 5.0)).abs() < 1.0,
        "rails carry {rails} N"
    );
}

#[test]
fn without_the_friction_feedforward_the_side_push_stops_short() {
    // Eq. 177 off: the position loop alone must supply the 3.5 N, which takes a lag of
    // 3.5 / (K_p m_Σ) = 3.5 / (3.6 · 7.35) = 0.132 m, so the plate stalls that far before its
    // goal (measured 2026-12-17: 0.134 m).
    let s = run(
        PlateScenario::Side,
        PlateOptions {
            feedforward: false,
            ..PlateOptions::default()
        },
    );
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    let short = SIDE_GOAL[1] - s.final_pose.0[1];
    // The end-effector goal leads the measured position by e_r (eq. 169–171), so the push of
    // the position loop is K_p m_Σ e_r: it stalls where that equals the friction. (K_p = 3.6,
    // Table 2; the slow I term, K_i = 0.03, barely moves it in 8 s.)
    let stall = 3.5 / (3.6 * DRAGON_QUAD.total_mass());
    assert!(
        (short - stall).abs() < 0.2 * stall,
        "stopped {short} m short, the stall distance is {stall} m"
    );
    assert!(s.goal_time.is_none());
}

/// The runs with the plate turned by [`TURNED`] at the start, k_ψ of Table 2, seed `seed`:
/// run once and shared by the tests below.
fn turned_run(scenario: PlateScenario, seed: u64) -> &'static PlateSummary {
    static RUNS: [[OnceLock<PlateSummary>; 3]; 2] = [
        [OnceLock::new(), OnceLock::new(), OnceLock::new()],
        [OnceLock::new(), OnceLock::new(), OnceLock::new()],
    ];
    let row = match scenario {
        PlateScenario::Side => 0,
        PlateScenario::Bottom => 1,
    };
    RUNS[row][seed as usize].get_or_init(|| {
        let mut options = PlateOptions {
            initial_yaw_error: TURNED,
            ..PlateOptions::default()
        };
        options.config.seed = seed;
        run(scenario, options)
    })
}

/// Fig. 18(a)/20(a) and Table 3: the plate's yaw deviates and eq. 170's ψ term brings it back.
/// Here the plate starts 0.08 rad off ψ^des; over seeds 0–2 (sensor noise) both cases still
/// reach their goal along n_1 and end within Table 3's errors, 0.03 rad (side) and 0.02 rad
/// (bottom). Measured 2026-12-17, seeds 0 / 1 / 2: side 0.0002 / 0.0002 / 0.0002 rad (the
/// plate is turned back within ≈ 0.6 s of sliding), bottom 0.0054 / 0.0125 / 0.0057 rad (seed
/// 0: 0.0001 rad when the manipulation ends, the rest turned as the plate coasts against the
/// sponge). With rapier's
/// simplified friction (see `with_rapiers_simplified_friction_the_sliding_plate_does_not_turn`)
/// seed 0 ended at 0.077 and 0.060 rad. Runtime: six 10 s runs, two at a time (≈ 60 s CPU).
#[test]
fn plate_turned_0_08_rad_ends_within_table_3s_orientation_errors() {
    let cases: Vec<(PlateScenario, u64)> = PlateScenario::ALL
        .iter()
        .flat_map(|&sc| (0..3).map(move |seed| (sc, seed)))
        .collect();
    // Independent runs: two at a time (the machine's two cores).
    std::thread::scope(|scope| {
        for pair in cases.chunks(2) {
            let handles: Vec<_> = pair
                .iter()
                .map(|&(sc, seed)| scope.spawn(move || turned_run(sc, seed)))
                .collect();
            for h in handles {
                h.join().expect("plate run");
            }
        }
    });
    for (scenario, seed) in cases {
        let s = turned_run(scenario, seed);
        println!(
            "{} seed {seed}: final |ψ| {:.4} rad, peak {:.4} rad",
            s.scenario,
            s.final_pose.1.abs(),
            s.max_orientation_error
        );
        // It did start turned (the peak is at least the initial error).
        assert!(s.max_orientation_error >= TURNED - 1e-3);
        check_reached(s, scenario);
    }
}

/// The ψ term of eq. 170 is what turns the plate back: the bottom drag started 0.08 rad off
/// ends within Table 3's 0.02 rad with k_ψ = 1 (Table 2), and with k_ψ = 0 (the same run without
/// the term) it does not: it turns on to 0.27 rad (measured 2026-12-17, seed 0; the open loop of
/// Table 3's middle column, "Zhao et al. (2020)" planning, ended at 0.10 rad in the paper). With
/// n_2 of the wrong sign the k_ψ = 1 run would end further off.
#[test]
fn the_yaw_term_of_eq_170_removes_an_initial_yaw_error() {
    let with = turned_run(PlateScenario::Bottom, 0);
    let mut options = PlateOptions {
        initial_yaw_error: TURNED,
        ..PlateOptions::default()
    };
    options.feedback.angle_gain = 0.0;
    let without = run(PlateScenario::Bottom, options);
    for s in [with, &without] {
        assert_eq!(s.outcome, "completed", "{}", s.outcome);
        // Both still reach the goal along n_1.
        assert!((BOTTOM_GOAL[1] - s.final_pose.0[1]).abs() <= POSITION_TOLERANCE);
    }
    let (e1, e0) = (with.final_pose.1.abs(), without.final_pose.1.abs());
    println!("k_ψ = 1: {e1} rad, k_ψ = 0: {e0} rad");
    assert!(e1 <= BOTTOM_YAW_BOUND, "k_ψ = 1 ends at {e1} rad");
    assert!(e0 > BOTTOM_YAW_BOUND, "k_ψ = 0 ends at {e0} rad");
}

/// Why the plate did not turn before 2026-12-17: with rapier's default friction model
/// ([`FrictionModel::Simplified`], the plate's rails one friction cone plus one twist limit
/// μ Σ N_i d_i per manifold, bounded separately) the sliding plate resists turning with its
/// full static torque, ≈ 1.5 N m on the two rails, which the sponge cannot apply on the side
/// face: the side push started 0.08 rad off keeps its yaw (measured 0.077 rad at the end, the
/// ψ term dragging the plate sideways instead). Same run as the turned side push of seed 0
/// but for the friction model.
#[test]
fn with_rapiers_simplified_friction_the_sliding_plate_does_not_turn() {
    let mut options = PlateOptions {
        initial_yaw_error: TURNED,
        ..PlateOptions::default()
    };
    options.config.friction_model = FrictionModel::Simplified;
    let s = run(PlateScenario::Side, options);
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    let e = s.final_pose.1.abs();
    // It keeps (nearly) all of its 0.08 rad, far outside Table 3's 0.03 rad.
    assert!(e > TURNED - 0.01, "final |ψ| {e} rad");
    assert!(s.max_orientation_error < TURNED + 0.01);
}
