//! The grasping scenarios of the DRAGON paper (Sec. 5.4.2, Fig. 21–24) in the simulator:
//! `grasp-box` (0.32 kg, 0.2 m wide) and `grasp-cylinder` (1.0 kg, Ø 0.125 m).
//!
//! The quad hovers in the open form q = [0, π/4, 0, π/2, 0, π/4] with a sponge on the tips of
//! links 1 and 4 ([`ContactSettings`]; each four balls of radius 0.03 m, ±0.01 m across the link
//! and ±0.02 m up and down, the patch of a squeezed sponge ball,
//! [`GRASP_SPONGE_LATERAL_HALF_SPREAD`]). A hand (a compliant spring) holds the object still
//! between them (the cylinder 0.04 m below the sponges' line, [`GraspScenario::grasp_height`]).
//! The robot closes q1 yaw and q3 yaw at the joint speed limit and detects the contact when the
//! q2 yaw joint torque, estimated from the servo model (`τ̂ = k_s (q_ref − q)`, what a
//! current-based estimate gives), exceeds 1.8 Nm (Sec. 5.4.2).
//! From then on it
//!
//! * squeezes with q1 yaw and q3 yaw current-limited at the planned joint torques τ_q of eq. 90
//!   (targets 0.15 rad beyond the contact), q2 yaw and the pitch joints hold;
//! * feeds the internal forces f_in of eq. 93 (‖f_c^ref‖ = 10 N; Table 2's weights as printed,
//!   W1 = 4 on F_in, W2 = 1 on τ_q, or exchanged, the reading that reproduces the paper's
//!   Sec. 5.4.2 joint torques: [`GraspOptions::weight_reading`]), recomputed at
//!   every control update from the measured joint and gimbal angles, to the allocator (eq. 73–74);
//!   with [`GraspOptions::thrust_grasping`] off, f_in = 0 and the joints squeeze alone
//!   (τ_q = −b, eq. 95);
//! * 1.5 s after the contact the hand hands the object over: its support falls linearly to zero
//!   over [`GraspOptions::hand_release_time`] (0.5 s, a person letting go; 0 = at once), then it
//!   lets go. From the start of the hand-over Alg. 2 runs on the momentum observer of
//!   eq. 103–104 (applied thrust, with the object model): m̂_obj = −Δŵ_ex,z / g + m̂_model
//!   (eq. 105, the change since just before the hand-over, as the paper reads the relative
//!   change), and every new running maximum updates the object model at once (see below);
//! * then ascends and descends 0.3 m, moves 0.4 m along x and (cylinder) turns 0.5 rad in yaw.
//!
//! **Model update (Sec. 4.3, Alg. 2).** The estimate goes into the flight controller as a
//! [`Payload`] (m̂ at the grasp centre p, CoG frame): the pose controller uses m_Σ + m̂ (eq. 19,
//! 23) and I_Σ + m̂ (|p|² E − p pᵀ) (eq. 20, 26) and compensates the object's weight moment
//! (eq. 29; for the statics the same as the shifted CoG and p_Fi of eq. 49), the controlled point
//! staying the robot's CoG. The inertia matters: the attitude PID's limits are accelerations
//! (10 rad/s² in roll/pitch), so with the robot's I_Σ alone it cannot produce the 3.5 N m of a
//! 1 kg object 0.41 m from the CoG. The observer's model gets the same object
//! (`ObjectObserver`), so that its estimate is not biased by the object's inertial force
//! when the robot tips. The [`ObjectModelUpdate`] of [`add_point_mass`] is reported.
//!
//! The metrics use the true state of the simulation; the controller sees only the sensors.

use std::time::Instant;

use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::grasp::{
    contact_joint_torque, internal_wrench, GraspSolution, GraspWeightReading, GraspWeights,
};
use aerolink_core::control::observer::{
    add_point_mass, ExternalWrenchObserver, MassEstimator, MassEstimatorConfig, ObjectModelUpdate,
    ObserverConfig,
};
use aerolink_core::control::pose::{attitude_error, PoseSetpoint};
use aerolink_core::control::{ControlMethod, Payload};
use aerolink_core::math::rot_z;
use aerolink_core::multilink::wrench::achieved_wrench;
use aerolink_core::multilink::{JointAngles, JointAxes, Kinematics, RobotModel};
use nalgebra::{
    Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6,
};
use serde::Serialize;
use serde_json::Value;

use crate::error::ScenarioError;
use crate::flight::{method_name, CoreFlightController};
use aerolink_sim::config::SimConfig;
use aerolink_sim::controller::{ControllerOutput, FlightController};
use aerolink_sim::mcap_log::McapLogger;
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::simulation::checked_output;
use aerolink_sim::world::{ContactSettings, EndEffectors, Hand, ObjectHandle, ObjectShape};
use aerolink_sim::SimError;
use aerolink_sim::{run_loop, Control, RunHooks, RunReport, SimObserver, Simulation};

mod controller;
mod run;
use self::controller::*;
use self::run::*;

/// Number of links of the quad.
const N: usize = 4;
/// Joints of the quad, `2 (N − 1)`, in the order `[pitch_1, yaw_1, …]`.
const J: usize = 6;
/// Stacked internal-force entries, `3 N`.
const M: usize = 12;

/// The open form of the hand-over, q = [0, π/4, 0, π/2, 0, π/4] (Sec. 5.4.2).
pub const OPEN_FORM: [f64; 6] = [
    0.0,
    core::f64::consts::FRAC_PI_4,
    0.0,
    core::f64::consts::FRAC_PI_2,
    0.0,
    core::f64::consts::FRAC_PI_4,
];
/// q1 yaw and q3 yaw the closing motion heads for \[rad\] (beyond the contact of both objects).
pub const CLOSING_YAW: f64 = 1.5;
/// Contact detection threshold on the q2 yaw joint torque [N m] (Sec. 5.4.2).
pub const CONTACT_TORQUE_THRESHOLD: f64 = 1.8;
/// Desired contact force ‖f_c^ref‖ \[N\] (Sec. 5.4.2).
pub const CONTACT_FORCE: f64 = 10.0;

pub use crate::registry::GraspScenario;

impl GraspScenario {
    /// Every variant, in the registry's order.
    pub const ALL: [GraspScenario; 2] = [GraspScenario::Box, GraspScenario::Cylinder];

    /// Object mass \[kg\].
    pub fn object_mass(&self) -> f64 {
        match self {
            GraspScenario::Box => 0.32,
            GraspScenario::Cylinder => 1.0,
        }
    }

    /// Object shape (box: 0.2 m between the grasped faces, 0.15 × 0.15 m otherwise; cylinder
    /// 0.2 m high).
    pub fn shape(&self) -> ObjectShape {
        match self {
            GraspScenario::Box => ObjectShape::Cuboid([0.2, 0.15, 0.15]),
            GraspScenario::Cylinder => ObjectShape::Cylinder {
                diameter: 0.125,
                height: 0.2,
            },
        }
    }

    /// Width between the grasped surfaces \[m\].
    pub fn width(&self) -> f64 {
        match self {
            GraspScenario::Box => 0.2,
            GraspScenario::Cylinder => 0.125,
        }
    }

    /// How far above the object's centre of mass the sponges hold it \[m\] (where the hand puts
    /// it): box 0 (its middle), cylinder 0.04 (in its upper half, 0.06 m below its top).
    ///
    /// Two sponges hold an object on one line (the contact normal); about that line only the
    /// sponges' torsional friction holds it. Held at its middle, the 1 kg cylinder is an
    /// unstable balance there: a centimetre of slip at the hand-over leaves its centre beside
    /// the line, the weight's moment (≈ 0.15 N m) makes it creep round the line (0.3 rad in
    /// 10 s in rapier, whose point-contact friction creeps under a steady load), and the yaw
    /// turn tips it out. Held above its centre it hangs like a pendulum (m g · 0.04 = 0.39 N m/
    /// rad restoring), as a person or a gripper holds a bottle. The paper does not say where
    /// the cylinder was held. The box's flat faces carry the moment as it is.
    pub fn grasp_height(&self) -> f64 {
        match self {
            GraspScenario::Box => 0.0,
            GraspScenario::Cylinder => CYLINDER_GRASP_HEIGHT,
        }
    }

    /// Default duration \[s\].
    pub fn default_duration(&self) -> f64 {
        match self {
            GraspScenario::Box => 22.0,
            GraspScenario::Cylinder => 28.0,
        }
    }
}

/// Settings of a grasp run.
#[derive(Debug, Clone)]
pub struct GraspOptions {
    /// Simulated duration \[s\]; `None` = the scenario's default.
    pub duration: Option<f64>,
    /// Simulator settings (physics step, control rate, sensors, seed).
    pub config: SimConfig,
    /// End-effector and contact settings.
    pub contact: ContactSettings,
    /// Use the vectored thrust as internal wrench (eq. 93), default true; false = the joints
    /// squeeze alone.
    pub thrust_grasping: bool,
    /// Desired contact force ‖f_c^ref‖ \[N\], default 10.
    pub contact_force: f64,
    /// Which term of DRAGON (92) gets Table 2's weight 4 and which 1, default
    /// [`GraspWeightReading::Table2`] (W1 = 4 E on F_in, W2 = E on τ_q, as printed).
    /// [`GraspWeightReading::Exchanged`] (W1 = E, W2 = 4 E) is the reading that reproduces the
    /// paper's Sec. 5.4.2 joint torques (DRAGON (93) with the paper's b: [2.92, 3.25, 0.71] vs
    /// the printed [2.95, 3.26, 0.78] N m; `docs/src/fidelity.md`, item 1), and in the
    /// simulator it relieves the yaw joints by 44 % (box) / 46 % (cylinder) in sum instead of
    /// 5 %. It is not the default because, measured 2026-12-17 (seeds 0–1), it leaves the
    /// box's hold at ‖e_R‖ ≈ 0.05–0.07 rad already before the hand-over, so the box's
    /// attitude is back within 0.05 rad only 1.9–2.2 s after it (the acceptance is 1.5 s);
    /// the cylinder passes (recovery 1.325–1.35 s, seeds 0–3).
    pub weight_reading: GraspWeightReading,
    /// Run Alg. 2 and compensate the object, default true.
    pub estimate_mass: bool,
    /// Do the transport manoeuvres (up/down, move, turn) after the grasp, default true.
    pub manoeuvres: bool,
    /// How long the hand takes to give the object's weight to the robot \[s\]: its support falls
    /// linearly to zero, then it lets go; default [`HAND_RELEASE_TIME`]. 0 = lets go at once.
    pub hand_release_time: f64,
    /// Mass of the object \[kg\], in (0, [`MAX_OBJECT_MASS`]]; `None` = the scenario's own
    /// ([`GraspScenario::object_mass`]: box 0.32, cylinder 1.0). Its shape and size stay the
    /// scenario's (a denser or lighter object of the same form), so Alg. 2 has to find it.
    pub object_mass: Option<f64>,
    /// Observer samples averaged before Alg. 2's running maximum (DRAGON Alg. 2, eq. 105),
    /// default [`MASS_SMOOTHING`] (2: 0.05 s at 40 Hz); 1 = the plain running maximum of
    /// Alg. 2. Must be ≥ 1.
    pub mass_smoothing_samples: usize,
    /// Gain K_w of the momentum observer of DRAGON (104), default Table 2's
    /// diag(5, 5, 5, 2.5, 2.5, 2.5) \[1/s\] (time constant 1/K_w = 0.2 s on the force).
    pub observer: ObserverConfig,
    /// Stop flag (Ctrl-C).
    pub stop_flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for GraspOptions {
    fn default() -> Self {
        Self {
            duration: None,
            config: SimConfig {
                // rapier's friction needs more than one solver iteration to reach μ N.
                solver_substeps: GRASP_SOLVER_ITERATIONS,
                ..SimConfig::default()
            },
            contact: ContactSettings {
                lateral_half_spread: GRASP_SPONGE_LATERAL_HALF_SPREAD,
                ..ContactSettings::default()
            },
            thrust_grasping: true,
            contact_force: CONTACT_FORCE,
            weight_reading: GraspWeightReading::Table2,
            estimate_mass: true,
            manoeuvres: true,
            hand_release_time: HAND_RELEASE_TIME,
            object_mass: None,
            mass_smoothing_samples: MASS_SMOOTHING,
            observer: ObserverConfig::default(),
            stop_flag: None,
        }
    }
}

/// Phase of the grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Open,
    PreClose,
    Approach,
    Grasping,
    Released,
}

/// The closing motion starts \[s\].
const CLOSING_START: f64 = 1.0;
/// q1 yaw and q3 yaw of the pre-closed form, where the robot waits for the object \[rad\]
/// (ball centres ≈ 0.45 m apart).
const PRE_CLOSE_YAW: f64 = 1.05;
/// The hand brings the object between the balls, and the slow approach starts \[s\].
const HANDOVER_TIME: f64 = 4.0;
/// Speed of q1 yaw and q3 yaw during the approach [rad/s] (the paper's "gradually").
const APPROACH_SPEED: f64 = 0.1;
/// Squeeze ramp after contact \[s\].
const SQUEEZE_RAMP: f64 = 0.3;
/// Contact detection ignores the first seconds of the closing motion \[s\].
const DETECTION_DELAY: f64 = 0.5;
/// Joint targets stay this far inside the joint limits \[rad\].
const LIMIT_MARGIN: f64 = 0.02;
/// rapier solver iterations of the grasp runs (one, the flight default, lets a 1 kg object
/// slide out of a 10 N squeeze with μ = 1).
pub const GRASP_SOLVER_ITERATIONS: usize = 4;
/// Sponges hold the cylinder this far above its centre of mass \[m\] (see
/// [`GraspScenario::grasp_height`]).
pub const CYLINDER_GRASP_HEIGHT: f64 = 0.04;
/// Horizontal half-spread of the grasp sponges \[m\] ([`ContactSettings::lateral_half_spread`]):
/// each sponge is four balls, ±0.01 m across the link and ±0.02 m up and down, a 2 × 4 cm patch
/// of a sponge ball squeezed flat. On the cylinder the two side-by-side contacts couple the
/// object's swing to the robot's: seeds 0–3 (4-sample mass smoothing), peak ‖e_R‖ after the
/// hand-over 0.23–0.24 rad instead of 0.26–0.27 with two stacked balls, recovery 1.325–1.375 s
/// instead of 1.35–1.425 s.
pub const GRASP_SPONGE_LATERAL_HALF_SPREAD: f64 = 0.01;
/// Observer samples averaged before Alg. 2's running maximum (0.05 s at 40 Hz). Alg. 2 takes
/// the plain running maximum; averaging keeps it off the motion-capture noise's peaks at the
/// price of a delay. Measured, seeds 0–3: 1 sample (the plain maximum) overestimates the box by
/// 7–11 % (0.342–0.355 kg); 2 samples: box −0.3 to +5.3 %, cylinder −3 to −6 %, cylinder recovery
/// 1.30–1.325 s; 4 samples (0.1 s, before 2026-12-14): similar estimates, recovery 1.325–1.375 s.
pub const MASS_SMOOTHING: usize = 2;
/// The yaw joints (0-based joint index) that squeeze with their planned torque: q1 yaw and q3
/// yaw. q2 yaw holds its angle: with three torque-controlled yaw joints the chain around a
/// round object is a mechanism and walks around it.
const SQUEEZING_JOINTS: [usize; 2] = [0, 2];
/// How far beyond the contact angle the squeezing yaw servos aim \[rad\].
const SQUEEZE_REACH: f64 = 0.15;
/// Hand lets go this long after the contact \[s\].
const RELEASE_DELAY: f64 = 1.5;
/// Default time the hand takes to hand the weight over \[s\] (see [`GraspOptions`]).
pub const HAND_RELEASE_TIME: f64 = 0.5;
/// Hold after the release before the manoeuvres \[s\].
const HOLD_AFTER_RELEASE: f64 = 3.0;
/// Largest [`GraspOptions::object_mass`] \[kg\] accepted as input (the robot itself weighs
/// about 5 kg); a mass below it that the robot cannot hold is not an error but a run whose
/// summary says so (`object_slipped`, the outcome).
pub const MAX_OBJECT_MASS: f64 = 5.0;

/// Whether `mass` \[kg\] is an accepted [`GraspOptions::object_mass`]: finite, in
/// (0, [`MAX_OBJECT_MASS`]].
pub fn valid_object_mass(mass: f64) -> bool {
    mass.is_finite() && mass > 0.0 && mass <= MAX_OBJECT_MASS
}

impl GraspOptions {
    /// The object's mass \[kg\]: [`Self::object_mass`] or the scenario's.
    pub fn object_mass_of(&self, scenario: GraspScenario) -> f64 {
        self.object_mass.unwrap_or(scenario.object_mass())
    }
}

/// What the grasp run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspSummary {
    /// Scenario name.
    pub scenario: &'static str,
    /// Controller name.
    pub controller: &'static str,
    /// Thrust grasping on (else joint torque only).
    pub thrust_grasping: bool,
    /// True object mass \[kg\].
    pub object_mass: f64,
    /// Alg. 2 result m_max \[kg\]: the final value after t_max, the running maximum if the run
    /// ended inside the window, 0 before the hand-over or with estimation off (null in JSON).
    pub mass_estimate: f64,
    /// When the q2 yaw torque crossed the threshold \[s\] (None: no contact detected).
    pub contact_time: Option<f64>,
    /// When the hand-over started \[s\]: the hand begins to give the weight to the robot and lets
    /// go [`GraspOptions::hand_release_time`] later.
    pub release_time: Option<f64>,
    /// Joint angles at contact `[pitch_1, yaw_1, …]` \[rad\].
    pub contact_joints: [f64; J],
    /// Time from the start of the hand-over until ‖e_R‖ stays below 0.05 rad (before the
    /// manoeuvres) \[s\]; 0 if it never left; the hold duration if it never came back; 0 (null in
    /// JSON) if the run ended before the hand-over.
    pub recovery_time: f64,
    /// Largest ‖e_R‖ after the release, before the manoeuvres \[rad\].
    pub max_attitude_error_after_release: f64,
    /// Where the recovery time goes: first time ‖e_R‖ ≥ 0.05 rad after the start of the
    /// hand-over \[s\] (None: it never left).
    pub attitude_error_onset: Option<f64>,
    /// When the largest ‖e_R‖ after the hand-over occurred, from its start \[s\].
    pub peak_attitude_error_time: f64,
    /// When Alg. 2's estimate first reached 90 % of the true object mass, from the start of
    /// the hand-over \[s\] (None: never, or estimation off).
    pub mass_estimate_rise_time: Option<f64>,
    /// The reading of DRAGON (92)'s weights used ([`GraspOptions::weight_reading`]).
    pub weight_reading: GraspWeightReading,
    /// Largest CoG position error after the release, before the manoeuvres \[m\].
    pub max_position_error_after_release: f64,
    /// Mean |τ| of the yaw joints (servo model, true state) while holding the object after the
    /// release [N m].
    pub joint_torque_mean: [f64; 3],
    /// Planned yaw joint torques of eq. 90 at contact: with the thrust grasp and joint-only
    /// [N m].
    pub planned_joint_torque: ([f64; 3], [f64; 3]),
    /// Mean normal contact force on each ball while holding (after the release) \[N\].
    pub contact_force_mean: [f64; 2],
    /// Samples of the hold (after the release): 0 when the run ended before it, and the hold
    /// means are then undefined (`null` in the JSON, not 0).
    pub hold_samples: u64,
    /// The object moved more than 3 cm relative to the grasp centre (midpoint of the two
    /// sponges, root-link axes; from 1.5 s after the release), or a sponge lost contact for
    /// more than a tenth of the hold.
    pub object_slipped: bool,
    /// Largest object displacement relative to the grasp centre from 1.5 s after the release
    /// \[m\].
    pub object_drift: f64,
    /// ‖e_R‖ at the end \[rad\] (true attitude vs the final setpoint).
    pub final_orientation_error: f64,
    /// ‖e_r‖ at the end \[m\] (true CoG vs the final setpoint).
    pub final_position_error: f64,
    /// Robot mass with the estimated object and the CoG shift of the model update (eq. 19, 49).
    pub model_update: Option<ObjectModelUpdate>,
    /// How the run ended.
    pub outcome: String,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall time \[s\].
    pub wall_time: f64,
}

impl GraspSummary {
    /// The summary as JSON (the `aerolink sim grasp-… --json` output). `mass_estimate`,
    /// `mass_estimate_error` and `recovery_time` are null when the run ended before the
    /// hand-over (or, for the mass, when no estimate was made).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or_default()
    }
}

impl serde::Serialize for GraspSummary {
    /// The JSON form (the `--json` output and Python's summary dict).
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct as _;
        let estimate =
            (self.release_time.is_some() && self.mass_estimate > 0.0).then_some(self.mass_estimate);
        let mut out = serializer.serialize_struct("GraspSummary", 31)?;
        out.serialize_field("scenario", &(self.scenario))?;
        out.serialize_field("controller", &(self.controller))?;
        out.serialize_field("thrust_grasping", &(self.thrust_grasping))?;
        out.serialize_field("object_mass", &(self.object_mass))?;
        out.serialize_field("mass_estimate", &(estimate))?;
        out.serialize_field(
            "mass_estimate_error",
            &(estimate.map(|m| m - self.object_mass)),
        )?;
        out.serialize_field("contact_time", &(self.contact_time))?;
        out.serialize_field("release_time", &(self.release_time))?;
        out.serialize_field("contact_joints", &(self.contact_joints))?;
        out.serialize_field(
            "recovery_time",
            &(self.release_time.map(|_| self.recovery_time)),
        )?;
        // Metrics of the time after the release are undefined (null) for a run that ended
        // before it; the hold means without a hold sample.
        let after_release = |v: f64| self.release_time.map(|_| v);
        let held = |v| (self.hold_samples > 0).then_some(v);
        out.serialize_field(
            "max_attitude_error_after_release",
            &after_release(self.max_attitude_error_after_release),
        )?;
        out.serialize_field("attitude_error_onset", &(self.attitude_error_onset))?;
        out.serialize_field(
            "peak_attitude_error_time",
            &after_release(self.peak_attitude_error_time),
        )?;
        out.serialize_field("mass_estimate_rise_time", &(self.mass_estimate_rise_time))?;
        out.serialize_field("weight_reading", &(self.weight_reading.name()))?;
        out.serialize_field(
            "max_position_error_after_release",
            &after_release(self.max_position_error_after_release),
        )?;
        out.serialize_field("joint_torque_mean", &held(self.joint_torque_mean))?;
        out.serialize_field(
            "planned_joint_torque_thrust",
            &(self.planned_joint_torque.0),
        )?;
        out.serialize_field(
            "planned_joint_torque_joint_only",
            &(self.planned_joint_torque.1),
        )?;
        out.serialize_field(
            "contact_force_mean",
            &(self.hold_samples > 0).then_some(self.contact_force_mean),
        )?;
        out.serialize_field("hold_samples", &self.hold_samples)?;
        out.serialize_field("object_slipped", &(self.object_slipped))?;
        out.serialize_field("object_drift", &(self.object_drift))?;
        out.serialize_field("final_orientation_error", &(self.final_orientation_error))?;
        out.serialize_field("final_position_error", &(self.final_position_error))?;
        out.serialize_field(
            "model_total_mass",
            &(self.model_update.map(|u| u.total_mass)),
        )?;
        out.serialize_field(
            "model_cog_shift",
            &(self
                .model_update
                .map(|u| [u.cog_shift.x, u.cog_shift.y, u.cog_shift.z])),
        )?;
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

/// Runs a grasp scenario for the quad `model`; `logger` (if any) gets the usual channels plus
/// `/grasp/contact` and `/grasp/wrench_estimate`.
pub fn run_grasp_scenario(
    model: RobotModel<N>,
    scenario: GraspScenario,
    options: &GraspOptions,
    mut logger: Option<&mut McapLogger>,
) -> Result<GraspSummary, ScenarioError> {
    options.contact.validate()?;
    aerolink_sim::config::non_negative("hand_release_time", options.hand_release_time)?;
    if options.mass_smoothing_samples == 0 {
        return Err(ScenarioError::InvalidOption {
            option: "mass_smoothing_samples",
            value: 0.0,
            requirement: "at least 1",
        });
    }
    options.observer.validate()?;
    if let Some(mass) = options.object_mass {
        if !valid_object_mass(mass) {
            return Err(ScenarioError::InvalidOption {
                option: "object_mass",
                value: mass,
                requirement: "a mass in (0, MAX_OBJECT_MASS = 5] kg",
            });
        }
    }
    let q0 = JointAngles::<N>::from_slice(&OPEN_FORM)?;
    let attitude = Matrix3::identity();
    let initial =
        crate::flight::hover_initial_state(&model, q0, &attitude, Vector3::new(0.0, 0.0, 1.0))?;
    let config = options.config;
    let mut sim = Simulation::with_initial_state(model, config, &initial)?;
    let ee = sim.world_mut().attach_end_effectors(&options.contact);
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
    let controller = GraspController {
        model,
        options: options.clone(),
        scenario,
        inner,
        ee,
        hover_position: cog,
        hover_attitude: attitude,
        phase: Phase::Open,
        contact_time: None,
        contact_q: q0,
        release_time: None,
        squeeze: SVector::zeros(),
        planned: None,
        estimator: MassEstimator::new(MassEstimatorConfig::default())?,
        baseline: Vec::new(),
        baseline_fz: 0.0,
        mass_estimate: 0.0,
        model_update: None,
        torque_limits: None,
        handover_due: false,
        recent_mass_samples: Vec::new(),
        payload_position: Vector3::zeros(),
    };
    let object_observer = ObjectObserver::new(model, options.observer)?;
    if let Some(l) = logger.as_deref_mut() {
        extra_channels(l)?;
    }
    let duration = options.duration.unwrap_or(scenario.default_duration());
    crate::error::positive("duration", duration)?;
    let total_steps = sim.steps_for(duration);
    let started = Instant::now();
    let mut run = GraspRun {
        model,
        scenario,
        options,
        controller,
        object_observer,
        ee,
        metrics: GraspMetrics::default(),
        object: None,
        handover_start: None,
        hand_anchor: None,
        hand: Hand::default(),
        logger,
    };
    let report = run_loop(
        &mut sim,
        total_steps,
        &mut run,
        options.stop_flag.as_deref(),
    )?;
    let outcome = report.outcome.to_string();
    let GraspRun {
        controller,
        metrics,
        object,
        ..
    } = run;
    // The mass of the body the simulator carried (rapier's, in f32), once it exists.
    let object_mass = object.map_or(options.object_mass_of(scenario), |o| {
        sim.world().object_mass(&o)
    });
    let wall_time = started.elapsed().as_secs_f64();
    let planned = controller.planned.map_or(([0.0; 3], [0.0; 3]), |p| {
        (yaw3(&p.solution.joint_torque), yaw3(&p.joint_only))
    });
    let mut contact_joints = [0.0; J];
    controller.contact_q.write_slice(&mut contact_joints);
    let hold = metrics.hold_samples.max(1) as f64;
    Ok(GraspSummary {
        scenario: scenario.name(),
        controller: method_name(ControlMethod::Proposed),
        thrust_grasping: options.thrust_grasping,
        object_mass,
        mass_estimate: controller
            .estimator
            .result()
            .unwrap_or(controller.estimator.running_max()),
        contact_time: controller.contact_time,
        release_time: controller.release_time,
        contact_joints,
        recovery_time: metrics.recovery_time(&controller),
        max_attitude_error_after_release: metrics.max_attitude_error,
        attitude_error_onset: metrics.onset(&controller),
        peak_attitude_error_time: metrics.peak_time(&controller),
        mass_estimate_rise_time: metrics
            .mass_rise_time
            .zip(controller.release_time)
            .map(|(t, t_r)| t - t_r),
        weight_reading: options.weight_reading,
        max_position_error_after_release: metrics.max_position_error,
        joint_torque_mean: metrics.torque_sum.map(|s| s / hold),
        planned_joint_torque: planned,
        contact_force_mean: metrics.force_sum.map(|s| s / hold),
        hold_samples: metrics.hold_samples,
        object_slipped: metrics.slipped(),
        object_drift: metrics.max_drift,
        final_orientation_error: metrics.final_errors.1,
        final_position_error: metrics.final_errors.0,
        model_update: controller.model_update,
        outcome,
        sim_time: sim.time(),
        wall_time,
    })
}
