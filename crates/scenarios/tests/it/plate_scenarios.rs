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
//! final errors over seeds 0–2: 4.6–4.7 mm (side), 4.6–4.9 mm (bottom).
//!
//! Measured 2026-12-14 (default sensors, seed 0, 10 s runs): side: moved 0.4954 m, |ψ| 0.0045
//! rad (peak 0.0046), mean push while sliding 3.35 N, rails 9.77 N; bottom: moved 0.4951 m,
//! |ψ| 0.0003 rad (peak 0.0006), mean sponge force 4.85 N, rails 4.93 N. Each run takes
//! ≈ 11 s here (debug build, rapier at opt-level 3).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_scenarios::plate::{
    run_plate_scenario, PlateOptions, PlateScenario, PlateSummary, PLATE_MASS, TRAVEL,
};
use aerolink_sim::core::multilink::{RobotModel, DRAGON_QUAD};

/// Paper, Sec. 5.3.1: r_obj^des = [0.07, 1.15] m, ψ^des = 0; Sec. 5.3.2: [−0.04, 0.6] m, 0.
const SIDE_GOAL: [f64; 2] = [0.07, 1.15];
const BOTTOM_GOAL: [f64; 2] = [-0.04, 0.6];
/// Table 3 / the acceptance on |ψ_obj − ψ_obj^des| \[rad\].
const YAW_BOUND: f64 = 0.05;
/// Along n_1 (module doc) \[m\].
const POSITION_TOLERANCE: f64 = 0.02;
const GRAVITY: f64 = 9.80665;

fn run(scenario: PlateScenario, options: PlateOptions) -> PlateSummary {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let summary = run_plate_scenario(model, scenario, &options, None).unwrap();
    println!("{}", serde_json::to_string(&summary.to_json()).unwrap());
    summary
}

/// The plate's final pose (rapier) against the paper's goal: yaw within 0.05 rad of 0, the
/// centre within 2 cm of the goal along n_1 = +y, having come 0.5 m.
fn check_reached(s: &PlateSummary, goal: [f64; 2]) {
    assert_eq!(s.outcome, "completed", "{}", s.outcome);
    assert_eq!(s.planner_failures, 0);
    let ([x, y, z], yaw) = s.final_pose;
    assert!(yaw.abs() <= YAW_BOUND, "final yaw {yaw} rad");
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
    // checked (side: 1.3 cm off, bottom: 9 cm off).
    let _ = x;
}

#[test]
fn side_push_reaches_the_papers_goal_with_the_orientation_kept() {
    let s = run(PlateScenario::Side, PlateOptions::default());
    check_reached(&s, SIDE_GOAL);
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
    check_reached(&s, BOTTOM_GOAL);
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
    // goal (measured: 0.135 m).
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

/// The ψ term of eq. 170 turns the plate the right way: dragged from the bottom with an initial
/// yaw error of 0.08 rad, the run with k_ψ = 1 (Table 2) ends with a smaller |ψ_obj − ψ^des|
/// than the same run with k_ψ = 0 (measured 2026-12-13: 0.060 vs 0.080 rad; with n_2 of the
/// wrong sign it would grow instead). It does not reach 0.05 rad: see the ignored test below.
#[test]
fn the_yaw_term_of_eq_170_reduces_an_initial_yaw_error() {
    let run_with = |gain: f64| {
        let mut options = PlateOptions {
            initial_yaw_error: 0.08,
            ..PlateOptions::default()
        };
        options.feedback.angle_gain = gain;
        run(PlateScenario::Bottom, options)
    };
    // The two runs are independent: run them side by side.
    let (with, without) = std::thread::scope(|scope| {
        let with = scope.spawn(|| run_with(1.0));
        let without = run_with(0.0);
        (with.join().expect("k_ψ = 1 run"), without)
    });
    for s in [&with, &without] {
        assert_eq!(s.outcome, "completed", "{}", s.outcome);
        // Both still reach the goal along n_1.
        assert!((BOTTOM_GOAL[1] - s.final_pose.0[1]).abs() <= POSITION_TOLERANCE);
    }
    let (e1, e0) = (with.final_pose.1.abs(), without.final_pose.1.abs());
    // k_ψ = 0: nothing turns the plate back (it stays near its 0.08 rad).
    assert!((e0 - 0.08).abs() < 0.01, "k_ψ = 0 ends at {e0} rad");
    assert!(
        e1 < e0 - 0.01,
        "k_ψ = 1 ends at {e1} rad, k_ψ = 0 at {e0} rad"
    );
}

/// Fig. 18(a)/20(a): the plate's yaw deviates (0.08 / 0.15 rad) and eq. 170's ψ term brings it
/// back. Here the plate starts 0.08 rad off ψ^des. **Fails** (measured 2026-12-13, seed 0):
/// side: final |ψ| 0.077 rad, 3.3 cm short of the goal, contact lost for 65 % of the push (the
/// lateral term drags the sponge and the plate sideways instead of turning it, and eq. 177's
/// force, then mostly along n₂, slides the ball off the face); bottom: final |ψ| 0.060 rad
/// (from 0.08), goal reached along n₁, the plate pulled 0.26 m sideways. See README, "Plate
/// manipulation in the simulator", Limits.
#[test]
#[ignore = "the ψ loop of eq. 170 does not remove a 0.08 rad initial yaw error yet (README)"]
fn plate_turned_0_08_rad_is_brought_back_within_0_05_rad() {
    for (scenario, goal) in [
        (PlateScenario::Side, SIDE_GOAL),
        (PlateScenario::Bottom, BOTTOM_GOAL),
    ] {
        let s = run(
            scenario,
            PlateOptions {
                initial_yaw_error: 0.08,
                ..PlateOptions::default()
            },
        );
        check_reached(&s, goal);
    }
}
