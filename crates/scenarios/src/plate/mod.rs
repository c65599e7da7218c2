//! Graspless manipulation of the hatch plate (DRAGON paper, Sec. 5.3, Fig. 17–20, Table 3,
//! App. E) in the simulator: `push-plate-side` and `push-plate-bottom`.
//!
//! **The plate** (Sec. 5.3): 0.8 × 0.8 m, 0.05 m thick (the side the robot pushes in case 1),
//! 1 kg, friction with the environment ≈ 3.5 N. It rests on two fixed rails (the "black
//! frames", [`RobotWorld::add_support`](aerolink_sim::world::RobotWorld::add_support)), 0.45 m wide
//! with a 0.3 m gap under the middle of the plate (where the end-effector of case 2 reaches
//! in), long enough to carry it from its start to its goal and 0.2 m wider than the plate on
//! each side (the manipulation also moves it sideways, App. E).
//! The plate–rail friction coefficient is μ = f_fric / (m g) = 3.5 / 9.807 = 0.357 (rapier's
//! Coulomb friction): sliding the plate costs μ N = 3.5 N when nothing else presses on it. A
//! friction coefficient on a real contact was chosen (rather than a prismatic/planar joint with
//! friction, which rapier does not offer for free bodies) because it keeps the plate's motion a
//! free SE(2) motion on the surface (Sec. 5.3: "no rail under the plate") and makes the friction
//! depend on the normal load, as it does on the real frame (case 2 lifts the plate's edge).
//! The rails use rapier's per-point Coulomb friction ([`PLATE_FRICTION_MODEL`]): with rapier's
//! default model the sliding plate cannot be turned by the sponge at all. rapier's Coulomb
//! model slides the plate with ≈ 0.93 μ N (≈ 3.26 N, measured 2026-12-17) and turns a sliding
//! face ≈ 1.8× more easily than converged Coulomb friction would.
//!
//! **Targets** (Sec. 5.3.1–5.3.2): case 1 (side contact) `r_obj^des = [0.07, 1.15] m`, case 2
//! (bottom contact) `r_obj^des = [−0.04, 0.6] m`, `ψ_obj^des = 0` in both, moving parallel along
//! the world y axis: n_1 = +y. The paper gives the goals, not the starts (Fig. 18(c), 20(c) are
//! not readable here): both plates start 0.5 m before the goal along n_1 at ψ_obj = 0 (an
//! assumption).
//!
//! **The robot** flies in q = \[0, 1.2, 0, 1.2, 0, 0\] (links 3 and 4 in line), with link 4's
//! axis along the contact normal so that the sponge ball ([`ContactSettings`], one ball of
//! radius 0.03 m on the tip of link 4) leads and the rest of the body stays off the plate. Case
//! 1: behind the plate (−y), the ball on the middle of the 0.05 m side face. Case 2: ahead of
//! the plate (+y), link 4 reaching back under it, the ball pressing the bottom surface 0.15 m
//! inside the leading edge with ‖f_n‖ = 5 N (half the plate's weight, Sec. 5.3.2), which drags
//! the plate by the sponge's friction.
//!
//! **Control** (App. E, Fig. 25), at every fourth control update (10 Hz), from the sensors and
//! the plate's measured pose (motion capture in the paper; the true pose from rapier here):
//!
//! 1. eq. 169–172 ([`end_effector_step`]) with Table 2's ē_r = 0.32 m, ē_ψ = 0.5 rad, k_ψ = 1,
//!    on the *measured* end-effector position r_ee(t) (root pose from motion capture, joints
//!    from the encoders, forward kinematics): the goal of the end-effector is
//!    `r_ee(t+1) = r_ee(t) + Δr(t)`, in the plane of the surface; its height is held at the
//!    contact (the plate's mid-thickness for the side, its bottom surface for the bottom);
//! 2. the whole-body planner of eq. 173–176 ([`plan_step`], W1 = 0.001, W2 = 1, joint, thrust
//!    and joint-torque limits, quasi-static) takes one step from the previous plan ξ(t) toward
//!    that goal and gives ξ(t+1) = ξ(t) + δξ: the next root pose and joint targets, sent to the
//!    flight controller as the CoG pose setpoint and to the joint servos (Fig. 25);
//! 3. the reaction force of eq. 177 ([`reaction_force`]; f_n = 0 for the side (Sec. 5.3.1)
//!    and 5 N for the bottom; f_fric estimated from the friction coefficient and the load as
//!    App. E assumes, μ (m g − ‖f_n‖): 3.5 N for the side, 1.72 N for the bottom) goes into
//!    the pose controller's external wrench (eq. 25 and 29, [`external_wrench_feedforward`])
//!    through the setpoint's `external_force_world` / `external_torque_cog`, and into the
//!    planner's quasi-static loads.
//!
//! n_2 ⟂ n_1 in the surface is the direction along which moving the contact turns the plate
//! toward positive ψ_obj (Fig. 26): `n_1 × e_z` when the contact is behind the plate's centre
//! (pushing, case 1), `−n_1 × e_z` when it is ahead of it (pulling, case 2). When the plate is
//! within [`GOAL_TOLERANCE`] of its goal along n_1 the manipulation ends (the friction term of
//! eq. 177 is ramped out and the plan holds; eq. 177's direction Δr/‖Δr‖ is undefined there).
//!
//! The metrics use the true state of the simulation; the controller sees only the sensors and
//! the plate's pose.

use std::time::Instant;

use aerolink_analysis::planner::{
    end_effector_jacobian, plan_step, EndEffector, PlannerConfig, RobotConfiguration,
};
use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::manipulation::{
    end_effector_step, external_wrench_feedforward, reaction_force, EndEffectorFeedbackConfig,
    ManipulationDirections, ObjectPose,
};
use aerolink_core::control::observer::ObserverConfig;
use aerolink_core::control::pose::{attitude_error, PoseSetpoint};
use aerolink_core::control::ControlMethod;
use aerolink_core::math::rot_z;
use aerolink_core::multilink::{JointAngles, RobotModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

use crate::error::ScenarioError;
use crate::flight::{method_name, CoreFlightController};
use aerolink_core::math::wrap_angle;
use aerolink_sim::config::{FrictionModel, SimConfig};
use aerolink_sim::controller::{ControlDiagnostics, ControllerOutput, FlightController};
use aerolink_sim::mcap_log::McapLogger;
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::simulation::checked_output;
use aerolink_sim::world::{
    ContactSettings, EndEffectors, ObjectHandle, ObjectShape, SupportHandle,
};
use aerolink_sim::wrench_observer::WrenchObserverProbe;
use aerolink_sim::{run_loop, Control, RunHooks, RunReport, SimObserver, Simulation};
use serde::Serialize;

mod controller;
mod run;
use self::controller::*;
use self::run::*;

/// Number of links of the quad.
const N: usize = 4;

/// Plate size: width × depth × thickness \[m\] (Sec. 5.3: 0.8 m wide, the side 0.05 m thick).
pub const PLATE_SIZE: [f64; 3] = [0.8, 0.8, 0.05];
/// Plate mass \[kg\] (Sec. 5.3).
pub const PLATE_MASS: f64 = 1.0;
/// Friction force of the plate on its frame, f_fric of eq. 177 \[N\] (Sec. 5.3, measured ≈ 3.5).
pub const FRICTION_FORCE: f64 = 3.5;
/// Contact normal force of the bottom case, ‖f_n‖ of eq. 177 \[N\] (Sec. 5.3.2: half the plate's
/// weight, 10/2 N).
pub const BOTTOM_NORMAL_FORCE: f64 = 5.0;
/// Travel of the plate from its (assumed) start to its goal along n_1 \[m\].
pub const TRAVEL: f64 = 0.5;
/// The plate is at its goal along n_1 within this distance \[m\]; the manipulation then ends.
pub const GOAL_TOLERANCE: f64 = 0.005;
/// The pushing form q = \[0, 1.2, 0, 1.2, 0, 0\] (links 3 and 4 in line, every joint ≥ 0.4 rad
/// from its limit).
pub const PUSH_FORM: [f64; 6] = [0.0, 1.2, 0.0, 1.2, 0.0, 0.0];
/// Height of the plate's centre above the ground \[m\] (the robot hovers there).
const PLATE_HEIGHT: f64 = 1.0;
/// Rails: width \[m\] and thickness \[m\]. They leave a gap of [`RAIL_GAP`] under the middle of
/// the plate (for the end-effector of the bottom case) and reach 0.2 m beyond its edges, so
/// that the plate stays on them when the manipulation moves it sideways.
const RAIL_WIDTH: f64 = 0.45;
/// Gap between the rails \[m\].
const RAIL_GAP: f64 = 0.3;
const RAIL_THICKNESS: f64 = 0.05;
/// Hover before the manipulation starts \[s\].
const START_TIME: f64 = 2.0;
/// Ramp of the feed-forward of eq. 177 at the start and the end \[s\].
const FEEDFORWARD_RAMP: f64 = 0.5;
/// Gap between the ball and the plate at the start \[m\].
const START_GAP: f64 = 0.01;
/// Bottom case: the contact point lies this far inside the plate's leading edge \[m\].
const BOTTOM_CONTACT_INSET: f64 = 0.15;
/// Bottom case: the end-effector's height goal lies this far inside the plate's bottom \[m\].
const BOTTOM_PRELOAD: f64 = 0.005;
/// rapier solver iterations, as in the grasp runs (rapier's friction needs more than one to
/// reach μ N on a loaded contact).
pub const PLATE_SOLVER_ITERATIONS: usize = 4;
/// Friction model of the plate on its rails: per-point Coulomb friction. rapier's default
/// ([`FrictionModel::Simplified`]) bounds each manifold's twist by μ Σ N_i d_i on its own, so
/// the sliding plate resists turning with its full static torque, μ m g · 0.419 m = 1.47 N m on
/// the two rails (contact points at the corners of the overlaps, 0.419 m from their centres),
/// more than the sponge's friction can apply at the side face's 0.43 m lever (μ = 1 on ≈ 3 N:
/// ≤ 1.3 N m): eq. 170's ψ term then drags the plate sideways instead of turning it (final
/// |ψ| 0.077 rad from 0.08 in the side push). With Coulomb friction a sliding face turns under
/// any torque (the test `plate_friction_twist` of aerolink-sim measures both models).
pub const PLATE_FRICTION_MODEL: FrictionModel = FrictionModel::Coulomb;
/// Eq. 169–177 and the planner run at every `PLAN_EVERY`-th control update (10 Hz at the
/// default 40 Hz); the setpoint is held in between.
const PLAN_EVERY: u64 = 4;
/// A sponge in contact carries more than this normal force \[N\].
const CONTACT_FORCE_MIN: f64 = 0.5;

pub use crate::registry::PlateScenario;

impl PlateScenario {
    /// Every variant, in the registry's order.
    pub const ALL: [PlateScenario; 2] = [PlateScenario::Side, PlateScenario::Bottom];

    /// Goal of the plate's centre, r_obj^des (x, y) \[m\], and yaw ψ_obj^des \[rad\] (Sec. 5.3).
    pub fn goal(&self) -> ([f64; 2], f64) {
        match self {
            PlateScenario::Side => ([0.07, 1.15], 0.0),
            PlateScenario::Bottom => ([-0.04, 0.6], 0.0),
        }
    }

    /// Travelling direction n_1 (world) of Fig. 26: +y in both cases.
    pub fn travel_direction(&self) -> Vector3<f64> {
        Vector3::y()
    }

    /// Start of the plate's centre (x, y) \[m\]: [`TRAVEL`] before the goal along n_1.
    pub fn start(&self) -> [f64; 2] {
        let ([x, y], _) = self.goal();
        let n1 = self.travel_direction();
        [x - TRAVEL * n1.x, y - TRAVEL * n1.y]
    }

    /// Contact normal force ‖f_n‖ of eq. 177 \[N\]: 0 for the side (Sec. 5.3.1), 5 for the
    /// bottom (Sec. 5.3.2).
    pub fn normal_force(&self) -> f64 {
        match self {
            PlateScenario::Side => 0.0,
            PlateScenario::Bottom => BOTTOM_NORMAL_FORCE,
        }
    }

    /// Default duration \[s\].
    pub fn default_duration(&self) -> f64 {
        10.0
    }
}

/// Settings of a plate run.
#[derive(Debug, Clone)]
pub struct PlateOptions {
    /// Simulated duration \[s\]; `None` = the scenario's default.
    pub duration: Option<f64>,
    /// Simulator settings (physics step, control rate, sensors, seed); default
    /// [`SimConfig::default`] with [`PLATE_SOLVER_ITERATIONS`] solver iterations and
    /// [`PLATE_FRICTION_MODEL`] (Coulomb) friction.
    pub config: SimConfig,
    /// End-effector and contact settings (one ball: `half_spread` 0).
    pub contact: ContactSettings,
    /// f_fric of eq. 177 in the feed-forward \[N\]; `None` (default): the friction estimated
    /// from the coefficient and the mass as App. E assumes, μ (m g − ‖f_n‖) with
    /// μ = 3.5 N / (m g): 3.5 N for the side, 1.72 N for the bottom (its f_n lifts half the
    /// weight off the rails).
    pub friction_force: Option<f64>,
    /// Apply eq. 177 as the external-wrench feed-forward, default true.
    pub feedforward: bool,
    /// End-effector feedback gains of eq. 170 (Table 2).
    pub feedback: EndEffectorFeedbackConfig,
    /// Planner weights and limits of eq. 173–174 (Table 2).
    pub planner: PlannerConfig,
    /// Where the ball first touches the plate, off the middle of its face along n_2 \[m\],
    /// default 0 (the approach of Sec. 5.3.1 aims at the middle); an offset makes the push
    /// turn the plate, which eq. 170's ψ term must correct.
    pub contact_offset: f64,
    /// Yaw of the plate at the start relative to ψ_obj^des \[rad\], default 0 (the paper's
    /// ψ_obj^des is the initial yaw); a nonzero value is a disturbance eq. 170 must remove.
    pub initial_yaw_error: f64,
    /// Stop flag (Ctrl-C).
    pub stop_flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for PlateOptions {
    fn default() -> Self {
        Self {
            duration: None,
            config: SimConfig {
                solver_substeps: PLATE_SOLVER_ITERATIONS,
                friction_model: PLATE_FRICTION_MODEL,
                ..SimConfig::default()
            },
            contact: ContactSettings {
                half_spread: 0.0,
                ..ContactSettings::default()
            },
            friction_force: None,
            feedforward: true,
            feedback: EndEffectorFeedbackConfig::default(),
            planner: PlannerConfig::default(),
            contact_offset: 0.0,
            initial_yaw_error: 0.0,
            stop_flag: None,
        }
    }
}

/// What a plate run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateSummary {
    /// Scenario name.
    pub scenario: &'static str,
    /// Controller name.
    pub controller: &'static str,
    /// Goal r_obj^des (x, y) \[m\] and ψ_obj^des \[rad\].
    pub goal: ([f64; 2], f64),
    /// Start of the plate (x, y) \[m\].
    pub start: [f64; 2],
    /// f_fric of eq. 177 used in the feed-forward \[N\].
    pub friction_feedforward: f64,
    /// Final plate centre (x, y, z) \[m\] and yaw ψ_obj \[rad\] (rapier's true pose).
    pub final_pose: ([f64; 3], f64),
    /// Displacement of the plate along n_1 from its start \[m\].
    pub displacement_along_n1: f64,
    /// Final |(r_obj^des − r_obj) · n_1| \[m\] (eq. 171, what the method controls).
    pub final_position_error: f64,
    /// Final ‖r_obj^des − r_obj‖ in the plane \[m\] (the n_2 part is left free by App. E).
    pub final_planar_error: f64,
    /// Final |ψ_obj − ψ_obj^des| \[rad\] (Table 3).
    pub final_orientation_error: f64,
    /// Largest |ψ_obj − ψ_obj^des| during the run \[rad\] (Fig. 18(a), 20(a)).
    pub max_orientation_error: f64,
    /// When the plate came within [`GOAL_TOLERANCE`] of its goal along n_1 \[s\].
    pub goal_time: Option<f64>,
    /// Mean normal force of the sponge on the plate while it slid (speed > 2 cm/s) \[N\].
    pub push_force_mean: Option<f64>,
    /// Mean normal force of the rails on the plate while it slid \[N\].
    pub support_force_mean: Option<f64>,
    /// Mean |τ| of the yaw joints (servo model, true state) during the manipulation \[N m\].
    pub joint_torque_mean: [f64; 3],
    /// The sponge lost contact (< 0.5 N) for more than a tenth of the manipulation between the
    /// first touch and the goal, or the plate left its rails (tilt > 0.1 rad or 2 cm below its
    /// start height).
    pub object_slipped: bool,
    /// Fraction of the manipulation between the first touch and the goal without contact.
    pub contact_lost_fraction: f64,
    /// Largest tilt of the plate from the horizontal \[rad\].
    pub max_plate_tilt: f64,
    /// Largest ‖e_R‖ of the robot against its setpoint during the manipulation \[rad\].
    pub max_robot_attitude_error: f64,
    /// Planner QPs that failed (the plan then holds).
    pub planner_failures: u64,
    /// How the run ended.
    pub outcome: String,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall time \[s\].
    pub wall_time: f64,
}

impl PlateSummary {
    /// The summary as JSON (the `aerolink sim push-plate-… --json` output); the grasp-only
    /// metrics `mass_estimate` and `recovery_time` are null.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or_default()
    }
}

impl serde::Serialize for PlateSummary {
    /// The JSON form (the `--json` output and Python's summary dict).
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct as _;
        let mut out = serializer.serialize_struct("PlateSummary", 30)?;
        out.serialize_field("scenario", &(self.scenario))?;
        out.serialize_field("controller", &(self.controller))?;
        out.serialize_field("object_mass", &(PLATE_MASS))?;
        out.serialize_field("friction_force", &(FRICTION_FORCE))?;
        out.serialize_field("friction_feedforward", &(self.friction_feedforward))?;
        out.serialize_field("goal_position", &(self.goal.0))?;
        out.serialize_field("goal_yaw", &(self.goal.1))?;
        out.serialize_field("start_position", &(self.start))?;
        out.serialize_field("final_object_position", &(self.final_pose.0))?;
        out.serialize_field("final_object_yaw", &(self.final_pose.1))?;
        out.serialize_field("displacement_along_n1", &(self.displacement_along_n1))?;
        out.serialize_field("final_position_error", &(self.final_position_error))?;
        out.serialize_field("final_planar_error", &(self.final_planar_error))?;
        out.serialize_field("final_orientation_error", &(self.final_orientation_error))?;
        out.serialize_field("max_orientation_error", &(self.max_orientation_error))?;
        out.serialize_field("goal_time", &(self.goal_time))?;
        out.serialize_field("push_force_mean", &(self.push_force_mean))?;
        out.serialize_field("support_force_mean", &(self.support_force_mean))?;
        out.serialize_field("mass_estimate", &(None::<f64>))?;
        out.serialize_field("recovery_time", &(None::<f64>))?;
        out.serialize_field("joint_torque_mean", &(self.joint_torque_mean))?;
        out.serialize_field("object_slipped", &(self.object_slipped))?;
        out.serialize_field("contact_lost_fraction", &(self.contact_lost_fraction))?;
        out.serialize_field("max_plate_tilt", &(self.max_plate_tilt))?;
        out.serialize_field("max_robot_attitude_error", &(self.max_robot_attitude_error))?;
        out.serialize_field("planner_failures", &(self.planner_failures))?;
        out.serialize_field("outcome", &(self.outcome))?;
        out.serialize_field(
            "diverged",
            &(self.outcome.starts_with("diverged") || self.outcome.starts_with("controller")),
        )?;
        out.serialize_field("sim_time", &(self.sim_time))?;
        out.serialize_field("wall_time", &(self.wall_time))?;
        out.end()
    }
}

/// Runs a plate scenario for the quad `model`; `logger` (if any) gets the usual channels plus
/// `/plate/contact`, `/plate/wrench_estimate` and `/plate/plan`.
pub fn run_plate_scenario(
    model: RobotModel<N>,
    scenario: PlateScenario,
    options: &PlateOptions,
    mut logger: Option<&mut McapLogger>,
) -> Result<PlateSummary, ScenarioError> {
    options.feedback.validate()?;
    options.planner.validate()?;
    options.contact.validate()?;
    let weight = PLATE_MASS * model.gravity();
    let friction_force = options
        .friction_force
        .unwrap_or(FRICTION_FORCE * (weight - scenario.normal_force()) / weight);
    crate::error::non_negative("friction_force", friction_force)?;
    let duration = options.duration.unwrap_or(scenario.default_duration());
    crate::error::positive("duration", duration)?;
    let contact = options.contact;
    let n1 = scenario.travel_direction();
    let [sx, sy] = scenario.start();
    let ([gx, gy], goal_yaw) = scenario.goal();
    let plate_start = Vector3::new(sx, sy, PLATE_HEIGHT);
    let half = PLATE_SIZE.map(|s| s / 2.0);
    // Where the ball touches the plate, relative to its centre, and the direction from the
    // ball to the plate (the link-4 axis).
    let (contact_offset, approach) = match scenario {
        PlateScenario::Side => (-n1 * (half[1] + contact.radius), n1),
        PlateScenario::Bottom => (
            n1 * (half[1] - BOTTOM_CONTACT_INSET) - Vector3::z() * (half[2] + contact.radius),
            -n1,
        ),
    };
    let ahead = contact_offset.dot(&n1) > 0.0;
    let n2 = n1.cross(&Vector3::z()) * if ahead { -1.0 } else { 1.0 };
    let directions = ManipulationDirections::new(&n1, &n2)?;
    let contact_height = match scenario {
        PlateScenario::Side => 0.0,
        PlateScenario::Bottom => contact_offset.z + BOTTOM_PRELOAD,
    };
    // The robot: link 4 (root −x in PUSH_FORM) along `approach`.
    let q0 = JointAngles::<N>::from_slice(&PUSH_FORM)?;
    let kin0 = model.kinematics(&q0, &[0.0; N], &[0.0; N])?;
    let link_axis = kin0.link_rotations[N - 1] * Vector3::x();
    let yaw = approach.y.atan2(approach.x) - link_axis.y.atan2(link_axis.x);
    let attitude = rot_z(yaw);
    let ee = EndEffector::last_link_tip(&model, contact.tip_offset);
    let root_rotation = attitude * kin0.cog_rotation_in_root.transpose();
    let at_origin = RobotConfiguration {
        root_rotation,
        root_position: Vector3::zeros(),
        q: q0,
    };
    let (ee_at_origin, _) = end_effector_jacobian(&model, &at_origin, &ee)?;
    let start_gap = match scenario {
        PlateScenario::Side => -approach * START_GAP,
        PlateScenario::Bottom => -Vector3::z() * START_GAP,
    };
    if !(options.initial_yaw_error.is_finite() && options.initial_yaw_error.abs() <= 0.3) {
        return Err(ScenarioError::InvalidOption {
            option: "initial_yaw_error",
            value: options.initial_yaw_error,
            requirement: "within ±0.3 rad",
        });
    }
    if !(options.contact_offset.is_finite() && options.contact_offset.abs() <= 0.3) {
        return Err(ScenarioError::InvalidOption {
            option: "contact_offset",
            value: options.contact_offset,
            requirement: "within ±0.3 m of the middle of the plate",
        });
    }
    let ee_start = plate_start + contact_offset + start_gap + n2 * options.contact_offset;
    let root_position = ee_start - ee_at_origin;
    let initial = crate::flight::hover_initial_state(&model, q0, &attitude, root_position)?;
    let config = options.config;
    let mut sim = Simulation::with_initial_state(model, config, &initial)?;
    let balls: EndEffectors = sim.world_mut().attach_end_effectors(&contact);
    let plate_pose0 = Isometry3::from_parts(
        Translation3::from(plate_start),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), goal_yaw + options.initial_yaw_error),
    );
    let plate = sim.world_mut().add_object(
        ObjectShape::Cuboid(PLATE_SIZE),
        PLATE_MASS,
        &plate_pose0,
        &contact,
        None,
    );
    let mu = FRICTION_FORCE / (PLATE_MASS * model.gravity());
    // Two rails under the plate's outer edges, from its start to beyond its goal along n_1.
    let rail_length = TRAVEL + PLATE_SIZE[1] + 0.2;
    let rail_centre_along = plate_start + n1 * (TRAVEL + 0.2) * 0.5;
    let across = n1.cross(&Vector3::z());
    let rail_z = PLATE_HEIGHT - half[2] - RAIL_THICKNESS / 2.0;
    let rail_yaw = n1.y.atan2(n1.x) - core::f64::consts::FRAC_PI_2;
    let mut rails: Vec<SupportHandle> = Vec::new();
    for side in [-1.0, 1.0] {
        let mut c = rail_centre_along + across * side * (RAIL_GAP + RAIL_WIDTH) / 2.0;
        c.z = rail_z;
        let pose = Isometry3::from_parts(
            Translation3::from(c),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rail_yaw),
        );
        rails.push(sim.world_mut().add_support(
            [RAIL_WIDTH, rail_length, RAIL_THICKNESS],
            &pose,
            mu,
            &plate,
        )?);
    }
    let (cog, _) = sim.cog();
    let max_speed = model.params().links[0].joint.max_speed;
    let inner = CoreFlightController::new(
        model,
        ControlMethod::Proposed,
        AllocatorConfig::default(),
        cog,
        attitude,
        q0,
        q0,
        0.0,
        max_speed,
    )?;
    let hover = PoseSetpoint {
        position: cog,
        attitude,
        ..PoseSetpoint::default()
    };
    let geometry = Geometry {
        directions,
        goal: ObjectPose {
            position: Vector3::new(gx, gy, PLATE_HEIGHT),
            yaw: goal_yaw,
        },
        contact_height,
        normal_force: scenario.normal_force(),
        friction_force,
    };
    let controller = PlateController {
        model,
        options: options.clone(),
        geometry,
        ee,
        inner,
        plan: RobotConfiguration {
            root_rotation,
            root_position,
            q: q0,
        },
        hover,
        phase: Phase::Hover,
        done_time: None,
        last_step: None,
        ee_goal: ee_start,
        ee_measured: ee_start,
        force_feedforward: Vector3::zeros(),
        planner_failures: 0,
        last_planner_status: String::new(),
        updates: 0,
        last_setpoint: hover,
    };
    let probe = WrenchObserverProbe::new(model, ObserverConfig::default())?;
    if let Some(l) = logger.as_deref_mut() {
        extra_channels(l)?;
    }
    let total_steps = sim.steps_for(duration);
    let started = Instant::now();
    let mut run = PlateRun {
        controller,
        probe,
        balls,
        plate,
        rails,
        metrics: PlateMetrics {
            min_height: PLATE_HEIGHT,
            ..PlateMetrics::default()
        },
        logger,
    };
    let report = run_loop(
        &mut sim,
        total_steps,
        &mut run,
        options.stop_flag.as_deref(),
    )?;
    let outcome = report.outcome.to_string();
    let PlateRun {
        controller,
        metrics,
        plate,
        ..
    } = run;
    let wall_time = started.elapsed().as_secs_f64();
    let final_pose = plate_pose(&sim.world().object_pose(&plate));
    let goal_xy = Vector3::new(gx, gy, 0.0);
    let mut planar = final_pose.position - goal_xy;
    planar.z = 0.0;
    let along = (final_pose.position - plate_start).dot(&n1);
    let lost_fraction = metrics.lost_samples as f64 / metrics.manip_samples.max(1) as f64;
    let slid = metrics.sliding_samples.max(1) as f64;
    let torque_n = metrics.torque_samples.max(1) as f64;
    Ok(PlateSummary {
        scenario: scenario.name(),
        controller: method_name(ControlMethod::Proposed),
        goal: ([gx, gy], goal_yaw),
        start: [sx, sy],
        friction_feedforward: friction_force,
        final_pose: (
            [
                final_pose.position.x,
                final_pose.position.y,
                final_pose.position.z,
            ],
            final_pose.yaw,
        ),
        displacement_along_n1: along,
        final_position_error: (goal_xy - final_pose.position).dot(&n1).abs(),
        final_planar_error: planar.norm(),
        final_orientation_error: wrap_angle(final_pose.yaw - goal_yaw).abs(),
        max_orientation_error: metrics.max_orientation_error,
        goal_time: controller.done_time,
        push_force_mean: (metrics.sliding_samples > 0).then(|| metrics.push_sum / slid),
        support_force_mean: (metrics.sliding_samples > 0).then(|| metrics.support_sum / slid),
        joint_torque_mean: metrics.torque_sum.map(|s| s / torque_n),
        object_slipped: lost_fraction > 0.1
            || metrics.max_tilt > 0.1
            || metrics.min_height < PLATE_HEIGHT - 0.02,
        contact_lost_fraction: lost_fraction,
        max_plate_tilt: metrics.max_tilt,
        max_robot_attitude_error: metrics.max_attitude_error,
        planner_failures: controller.planner_failures,
        outcome,
        sim_time: sim.time(),
        wall_time,
    })
}
