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
//! * feeds the internal forces f_in of eq. 93 (‖f_c^ref‖ = 10 N, W1 = 4, W2 = 1), recomputed at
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
    contact_joint_torque, internal_wrench, GraspSolution, GraspWeights,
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
use serde_json::{json, Value};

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
/// q1 yaw and q3 yaw the closing motion heads for [rad] (beyond the contact of both objects).
pub const CLOSING_YAW: f64 = 1.5;
/// Contact detection threshold on the q2 yaw joint torque [N m] (Sec. 5.4.2).
pub const CONTACT_TORQUE_THRESHOLD: f64 = 1.8;
/// Desired contact force ‖f_c^ref‖ [N] (Sec. 5.4.2).
pub const CONTACT_FORCE: f64 = 10.0;

/// The two grasping scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraspScenario {
    /// Box, 0.32 kg, 0.2 m wide (Fig. 21–22): grasp, ascend/descend, move.
    Box,
    /// Cylinder, 1.0 kg, Ø 0.125 m (Fig. 23–24): grasp, ascend/descend, move, turn.
    Cylinder,
}

impl GraspScenario {
    /// Every variant, in the registry's order.
    pub const ALL: [GraspScenario; 2] = [GraspScenario::Box, GraspScenario::Cylinder];

    /// Parses a CLI name.
    pub fn from_name(name: &str) -> Option<Self> {
        match crate::registry::find(name)?.id {
            crate::registry::ScenarioId::Grasp(s) => Some(s),
            _ => None,
        }
    }

    /// The CLI name.
    pub fn name(&self) -> &'static str {
        crate::registry::name_of(crate::registry::ScenarioId::Grasp(*self))
    }

    /// One-line description (from the registry).
    pub fn description(&self) -> &'static str {
        crate::registry::info(crate::registry::ScenarioId::Grasp(*self))
            .map_or("", |s| s.description)
    }

    /// Object mass [kg].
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

    /// Width between the grasped surfaces [m].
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

    /// Default duration [s].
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
    /// Simulated duration [s]; `None` = the scenario's default.
    pub duration: Option<f64>,
    /// Simulator settings (physics step, control rate, sensors, seed).
    pub config: SimConfig,
    /// End-effector and contact settings.
    pub contact: ContactSettings,
    /// Use the vectored thrust as internal wrench (eq. 93), default true; false = the joints
    /// squeeze alone.
    pub thrust_grasping: bool,
    /// Desired contact force ‖f_c^ref‖ [N], default 10.
    pub contact_force: f64,
    /// Run Alg. 2 and compensate the object, default true.
    pub estimate_mass: bool,
    /// Do the transport manoeuvres (up/down, move, turn) after the grasp, default true.
    pub manoeuvres: bool,
    /// How long the hand takes to give the object's weight to the robot [s]: its support falls
    /// linearly to zero, then it lets go; default [`HAND_RELEASE_TIME`]. 0 = lets go at once.
    pub hand_release_time: f64,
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
            estimate_mass: true,
            manoeuvres: true,
            hand_release_time: HAND_RELEASE_TIME,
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

/// The closing motion starts [s].
const CLOSING_START: f64 = 1.0;
/// q1 yaw and q3 yaw of the pre-closed form, where the robot waits for the object [rad]
/// (ball centres ≈ 0.45 m apart).
const PRE_CLOSE_YAW: f64 = 1.05;
/// The hand brings the object between the balls, and the slow approach starts [s].
const HANDOVER_TIME: f64 = 4.0;
/// Speed of q1 yaw and q3 yaw during the approach [rad/s] (the paper's "gradually").
const APPROACH_SPEED: f64 = 0.1;
/// Squeeze ramp after contact [s].
const SQUEEZE_RAMP: f64 = 0.3;
/// Contact detection ignores the first seconds of the closing motion [s].
const DETECTION_DELAY: f64 = 0.5;
/// Joint targets stay this far inside the joint limits [rad].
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
const MASS_SMOOTHING: usize = 2;
/// The yaw joints (0-based joint index) that squeeze with their planned torque: q1 yaw and q3
/// yaw. q2 yaw holds its angle: with three torque-controlled yaw joints the chain around a
/// round object is a mechanism and walks around it.
const SQUEEZING_JOINTS: [usize; 2] = [0, 2];
/// How far beyond the contact angle the squeezing yaw servos aim [rad].
const SQUEEZE_REACH: f64 = 0.15;
/// Hand lets go this long after the contact [s].
const RELEASE_DELAY: f64 = 1.5;
/// Default time the hand takes to hand the weight over [s] (see [`GraspOptions`]).
pub const HAND_RELEASE_TIME: f64 = 0.5;
/// Hold after the release before the manoeuvres [s].
const HOLD_AFTER_RELEASE: f64 = 3.0;

/// Grasp geometry and statics at one measured configuration (CoG frame).
#[derive(Debug, Clone, Copy)]
struct GraspStatics {
    solution: GraspSolution<N, J>,
    /// Joint torques of the joint-only grasp, −b [N m].
    joint_only: SVector<f64, J>,
    /// Grasp centre (midpoint of the ball centres), CoG frame [m].
    centre: Vector3<f64>,
}

fn ball_centres(kin: &Kinematics<N>, ee: &EndEffectors) -> [Vector3<f64>; 2] {
    [
        kin.link_origins[0] + kin.link_rotations[0] * ee.local_centres[0],
        kin.link_origins[N - 1] + kin.link_rotations[N - 1] * ee.local_centres[1],
    ]
}

/// Eq. 90–97 at `kin`: contact Jacobians at the ball centres, normal from ball 2 to ball 1.
fn grasp_statics(
    model: &RobotModel<N>,
    kin: &Kinematics<N>,
    ee: &EndEffectors,
    force: f64,
) -> Result<GraspStatics, ScenarioError> {
    let axes = JointAxes::new(model.params(), kin);
    let [p1, p2] = ball_centres(kin, ee);
    let jc = [
        axes.point_jacobian::<J>(0, &p1),
        axes.point_jacobian::<J>(N - 1, &p2),
    ];
    let normal = p1 - p2;
    let b = contact_joint_torque(&jc, &normal, force)?;
    let jr: [SMatrix<f64, 3, J>; N] =
        core::array::from_fn(|i| axes.point_jacobian::<J>(i, &kin.rotor_positions[i]));
    let weights = GraspWeights::<M, J>::default();
    let solution = internal_wrench::<N, M, J>(&kin.rotor_positions, &jr, &b, &weights)?;
    Ok(GraspStatics {
        solution,
        joint_only: -b,
        centre: (p1 + p2) * 0.5,
    })
}

fn smoothstep(x: f64) -> (f64, f64) {
    let s = x.clamp(0.0, 1.0);
    let v = if x > 0.0 && x < 1.0 {
        6.0 * s * (1.0 - s)
    } else {
        0.0
    };
    (s * s * (3.0 - 2.0 * s), v)
}

/// The manoeuvre plan after the hold: (offset of the CoG [m], its rate [m/s], yaw [rad], yaw
/// rate [rad/s]) at `t` seconds after the manoeuvres start.
fn manoeuvre(scenario: GraspScenario, t: f64) -> (Vector3<f64>, Vector3<f64>, f64, f64) {
    // Segments: up 0.3 m in 2 s, hold 1 s, down in 2 s, hold 1 s, +0.4 m x in 3 s, hold 1 s,
    // (cylinder) yaw +0.5 rad in 3 s.
    let (up, vup) = smoothstep(t / 2.0);
    let (down, vdown) = smoothstep((t - 3.0) / 2.0);
    let (mx, vmx) = smoothstep((t - 6.0) / 3.0);
    let z = 0.3 * (up - down);
    let vz = 0.3 * (vup - vdown) / 2.0;
    let x = 0.4 * mx;
    let vx = 0.4 * vmx / 3.0;
    let (yaw, vyaw) = match scenario {
        GraspScenario::Box => (0.0, 0.0),
        GraspScenario::Cylinder => {
            let (s, v) = smoothstep((t - 10.0) / 3.0);
            (0.5 * s, 0.5 * v / 3.0)
        }
    };
    (
        Vector3::new(x, 0.0, z),
        Vector3::new(vx, 0.0, vz),
        yaw,
        vyaw,
    )
}

/// The grasp procedure around the core's controller (sensors only).
struct GraspController {
    model: RobotModel<N>,
    options: GraspOptions,
    scenario: GraspScenario,
    inner: CoreFlightController<N>,
    ee: EndEffectors,
    hover_position: Vector3<f64>,
    hover_attitude: Matrix3<f64>,
    phase: Phase,
    contact_time: Option<f64>,
    contact_q: JointAngles<N>,
    release_time: Option<f64>,
    squeeze: SVector<f64, J>,
    planned: Option<GraspStatics>,
    estimator: MassEstimator,
    baseline: Vec<f64>,
    baseline_fz: f64,
    mass_estimate: f64,
    model_update: Option<ObjectModelUpdate>,
    /// Servo torque limits to apply from now on (set at contact).
    torque_limits: Option<[[f64; 2]; N]>,
    /// The hand should bring the object now.
    handover_due: bool,
    /// Last m̂_obj samples of eq. 105 since the release [kg].
    recent_mass_samples: Vec<f64>,
    /// Where the object model sits (grasp centre, CoG frame) [m].
    payload_position: Vector3<f64>,
}

impl GraspController {
    /// True when the hand-over should start now (the robot holds the object since
    /// `RELEASE_DELAY`); the hand then gives way over `hand_release_time`.
    fn hand_should_release(&self, time: f64) -> bool {
        self.phase == Phase::Grasping
            && self.contact_time.is_some_and(|t| time >= t + RELEASE_DELAY)
    }

    fn update(
        &mut self,
        time: f64,
        sensors: &aerolink_sim::sensors::SensorReadings<N>,
        servo: &[[f64; 2]; N],
        wrench_fz: f64,
        released: bool,
    ) -> Result<ControllerOutput<N>, ScenarioError> {
        let kin = self
            .model
            .kinematics(&sensors.joints, &sensors.phi, &sensors.theta)?;
        let mut setpoint = PoseSetpoint {
            position: self.hover_position,
            attitude: self.hover_attitude,
            ..PoseSetpoint::default()
        };
        match self.phase {
            Phase::Open if time >= CLOSING_START => {
                let mut goal = JointAngles::<N>::from_slice(&OPEN_FORM)?;
                goal.yaw[0] = PRE_CLOSE_YAW;
                goal.yaw[2] = PRE_CLOSE_YAW;
                self.inner.set_joint_goal(time, goal);
                self.phase = Phase::PreClose;
            }
            Phase::PreClose if time >= HANDOVER_TIME => {
                self.handover_due = true;
                self.phase = Phase::Approach;
            }
            Phase::Approach => {
                let mut goal = JointAngles::<N>::from_slice(&OPEN_FORM)?;
                let yaw =
                    (PRE_CLOSE_YAW + APPROACH_SPEED * (time - HANDOVER_TIME)).min(CLOSING_YAW);
                goal.yaw[0] = yaw;
                goal.yaw[2] = yaw;
                self.inner.set_joint_goal(time, goal);
                // The start of the motion (the reference rate steps up) kicks the q2 yaw torque
                // for a moment: detection waits DETECTION_DELAY.
                if time >= HANDOVER_TIME + DETECTION_DELAY
                    && servo[1][1].abs() > CONTACT_TORQUE_THRESHOLD
                {
                    self.phase = Phase::Grasping;
                    self.contact_time = Some(time);
                    self.contact_q = sensors.joints;
                    let statics =
                        grasp_statics(&self.model, &kin, &self.ee, self.options.contact_force)?;
                    self.squeeze = if self.options.thrust_grasping {
                        statics.solution.joint_torque
                    } else {
                        statics.joint_only
                    };
                    self.planned = Some(statics);
                    // Yaw servos: current-limited at |τ_q|, the target beyond the object
                    // (a torque-controlled squeeze); pitch servos and q2 yaw hold their angle.
                    let mut limits = [[self.model.params().links[0].joint.max_torque; 2]; N];
                    for k in SQUEEZING_JOINTS {
                        if let (Some(l), Some(t)) = (limits.get_mut(k), self.squeeze.get(2 * k + 1))
                        {
                            l[1] = t.abs();
                        }
                    }
                    self.torque_limits = Some(limits);
                }
            }
            _ => {}
        }
        if released && self.release_time.is_none() {
            self.release_time = Some(time);
            self.phase = Phase::Released;
            let n = self.baseline.len().max(1) as f64;
            self.baseline_fz = self.baseline.iter().sum::<f64>() / n;
            if self.options.estimate_mass {
                self.estimator.start(time)?;
            }
        }
        let mut internal = [Vector3::zeros(); N];
        if let Some(t_c) = self.contact_time {
            let ramp = ((time - t_c) / SQUEEZE_RAMP).clamp(0.0, 1.0);
            // Pitch joints hold where they touched; yaw joints squeeze with |τ_q| (their
            // torque limit) toward a target SQUEEZE_REACH beyond the contact angle.
            let mut goal = self.contact_q;
            for (k, link) in self.model.params().links.iter().enumerate().take(N - 1) {
                if !SQUEEZING_JOINTS.contains(&k) {
                    continue;
                }
                let [lo, hi] = link.joint.yaw_limits;
                goal.yaw[k] = (goal.yaw[k] + SQUEEZE_REACH * self.squeeze[2 * k + 1].signum())
                    .clamp(lo + LIMIT_MARGIN, hi - LIMIT_MARGIN);
            }
            self.inner.set_joint_goal(time, goal);
            let statics = grasp_statics(&self.model, &kin, &self.ee, self.options.contact_force)?;
            if self.options.thrust_grasping {
                internal = statics.solution.internal_forces.map(|f| f * ramp);
            }
            // Observer baseline over the last 0.25 s before the release.
            if self.release_time.is_none() && time >= t_c + RELEASE_DELAY - 0.25 - 1e-9 {
                self.baseline.push(wrench_fz);
            }
        }
        self.inner.set_internal_forces(internal);
        if let Some(t_r) = self.release_time {
            if self.options.estimate_mass {
                // Mean of the last MASS_SMOOTHING samples of ŵ_ex,z: the running maximum of
                // Alg. 2 would otherwise pick the motion-capture noise's peaks.
                // Eq. 105 relative to the pre-release baseline, plus the object mass already
                // in the observer's model (the observer shifts ŵ_ex,z by each model update).
                // The observer follows an update with its first-order lag (1/K_w = 0.2 s), so
                // for that long a sample overstates the mass by up to the update, and the
                // running maximum can keep it (measured, seeds 0–7: −5.6 … +6.6 %).
                let g = self.model.gravity();
                self.recent_mass_samples
                    .push(-(wrench_fz - self.baseline_fz) / g + self.mass_estimate);
                if self.recent_mass_samples.len() > MASS_SMOOTHING {
                    self.recent_mass_samples.remove(0);
                }
                let m = self.recent_mass_samples.iter().sum::<f64>()
                    / self.recent_mass_samples.len().max(1) as f64;
                let final_mass = self.estimator.update(time, -m * g, 0.0)?;
                self.mass_estimate = final_mass.unwrap_or(self.estimator.running_max());
            }
            let centre = grasp_statics(&self.model, &kin, &self.ee, self.options.contact_force)
                .map(|s| s.centre)
                .unwrap_or_else(|_| Vector3::zeros());
            if self.mass_estimate > 0.0 {
                // Alg. 2: every new running maximum updates the model (m_Σ, I_Σ, and the
                // weight moment that stands for the shifted p_Fi, eq. 19, 20, 29, 49).
                self.inner.set_payload(Some(Payload {
                    mass: self.mass_estimate,
                    position: centre,
                }))?;
                self.payload_position = centre;
                self.model_update =
                    add_point_mass(kin.total_mass, &kin.inertia, self.mass_estimate, &centre).ok();
            }
            if self.options.manoeuvres {
                let t_m = time - (t_r + HOLD_AFTER_RELEASE);
                if t_m > 0.0 {
                    let (dp, dv, yaw, yaw_rate) = manoeuvre(self.scenario, t_m);
                    setpoint.position += dp;
                    setpoint.velocity = dv;
                    setpoint.attitude = rot_z(yaw) * self.hover_attitude;
                    setpoint.angular_velocity =
                        setpoint.attitude.transpose() * Vector3::new(0.0, 0.0, yaw_rate);
                }
            }
        }
        self.inner.set_setpoint(setpoint);
        let out = self
            .inner
            .update(time, sensors)
            .map_err(|source| ScenarioError::Controller { time, source })?;
        Ok(out)
    }
}

/// The momentum observer of eq. 103–104 on the robot **with the object model of Alg. 2**: the
/// estimated object (mass m̂ at the grasp centre p, CoG frame) is part of the observer's model
/// (m_Σ + m̂, I_Σ of [`add_point_mass`], the state and the rotor torque taken about the shifted
/// CoG), as Alg. 2 updates "m_Σ in (19), I_Σ in (20), p_Fi in (49)" before the next estimate. The
/// object's inertial force when the robot tips (m̂ times the grasp point's acceleration) is then
/// in the model, not in ŵ_ex, and the running maximum does not pick it up. Fed by the applied
/// thrust (mean rotor output over the control period, as
/// [`WrenchObserverProbe`](aerolink_sim::wrench_observer::WrenchObserverProbe)).
struct ObjectObserver {
    model: RobotModel<N>,
    observer: ExternalWrenchObserver,
    thrust_sum: [f64; N],
    thrust_samples: u32,
    last_time: Option<f64>,
}

impl ObjectObserver {
    fn new(model: RobotModel<N>) -> Result<Self, ScenarioError> {
        Ok(Self {
            model,
            observer: ExternalWrenchObserver::new(ObserverConfig::default())?,
            thrust_sum: [0.0; N],
            thrust_samples: 0,
            last_time: None,
        })
    }

    fn on_step(&mut self, sim: &Simulation<N>) {
        for (sum, t) in self.thrust_sum.iter_mut().zip(sim.thrust()) {
            *sum += t;
        }
        self.thrust_samples = self.thrust_samples.saturating_add(1);
    }

    /// One update at a control step; `payload` = (m̂ [kg], p [m, CoG frame]) in the model.
    /// Returns ŵ_ex (eq. 104).
    fn on_control(
        &mut self,
        sim: &Simulation<N>,
        sensors: &aerolink_sim::sensors::SensorReadings<N>,
        payload: Option<(f64, Vector3<f64>)>,
    ) -> Result<nalgebra::Vector6<f64>, ScenarioError> {
        let lambda = if self.thrust_samples == 0 {
            sim.command().lambda
        } else {
            let n = f64::from(self.thrust_samples);
            self.thrust_sum.map(|s| s / n)
        };
        self.thrust_sum = [0.0; N];
        self.thrust_samples = 0;
        let kin = self
            .model
            .kinematics(&sensors.joints, &sensors.phi, &sensors.theta)?;
        let mut state = sensors.robot_estimate().cog_state(&kin);
        let mut applied = achieved_wrench(&kin, &lambda);
        let (mass, inertia) = match payload {
            Some((m, p)) if m > 0.0 => {
                let update = add_point_mass(kin.total_mass, &kin.inertia, m, &p)?;
                let c = update.cog_shift;
                state.position += state.attitude * c;
                state.velocity += state.attitude * state.angular_velocity.cross(&c);
                let force = applied.fixed_rows::<3>(0).into_owned();
                let torque = applied.fixed_rows::<3>(3).into_owned() - c.cross(&force);
                applied.fixed_rows_mut::<3>(3).copy_from(&torque);
                (update.total_mass, update.inertia)
            }
            _ => (kin.total_mass, kin.inertia),
        };
        let time = sensors.time;
        let g = self.model.gravity();
        let dt = match self.last_time {
            Some(t) if time > t => time - t,
            _ => {
                // The first update only records the sample (t0 of eq. 104).
                self.last_time = Some(time);
                self.observer.reset();
                self.observer
                    .update(mass, &inertia, &state, &applied, g, 1.0)?;
                return Ok(self.observer.estimate());
            }
        };
        self.last_time = Some(time);
        Ok(self
            .observer
            .update(mass, &inertia, &state, &applied, g, dt)?)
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
    /// True object mass [kg].
    pub object_mass: f64,
    /// Alg. 2 result m_max [kg]: the final value after t_max, the running maximum if the run
    /// ended inside the window, 0 before the hand-over or with estimation off (null in JSON).
    pub mass_estimate: f64,
    /// When the q2 yaw torque crossed the threshold [s] (None: no contact detected).
    pub contact_time: Option<f64>,
    /// When the hand-over started [s]: the hand begins to give the weight to the robot and lets
    /// go [`GraspOptions::hand_release_time`] later.
    pub release_time: Option<f64>,
    /// Joint angles at contact `[pitch_1, yaw_1, …]` [rad].
    pub contact_joints: [f64; J],
    /// Time from the start of the hand-over until ‖e_R‖ stays below 0.05 rad (before the
    /// manoeuvres) [s]; 0 if it never left; the hold duration if it never came back; 0 (null in
    /// JSON) if the run ended before the hand-over.
    pub recovery_time: f64,
    /// Largest ‖e_R‖ after the release, before the manoeuvres [rad].
    pub max_attitude_error_after_release: f64,
    /// Largest CoG position error after the release, before the manoeuvres [m].
    pub max_position_error_after_release: f64,
    /// Mean |τ| of the yaw joints (servo model, true state) while holding the object after the
    /// release [N m].
    pub joint_torque_mean: [f64; 3],
    /// Planned yaw joint torques of eq. 90 at contact: with the thrust grasp and joint-only
    /// [N m].
    pub planned_joint_torque: ([f64; 3], [f64; 3]),
    /// Mean normal contact force on each ball while holding (after the release) [N].
    pub contact_force_mean: [f64; 2],
    /// The object moved more than 3 cm relative to the grasp centre (midpoint of the two
    /// sponges, root-link axes; from 1.5 s after the release), or a sponge lost contact for
    /// more than a tenth of the hold.
    pub object_slipped: bool,
    /// Largest object displacement relative to the grasp centre from 1.5 s after the release
    /// [m].
    pub object_drift: f64,
    /// ‖e_R‖ at the end [rad] (true attitude vs the final setpoint).
    pub final_orientation_error: f64,
    /// ‖e_r‖ at the end [m] (true CoG vs the final setpoint).
    pub final_position_error: f64,
    /// Robot mass with the estimated object and the CoG shift of the model update (eq. 19, 49).
    pub model_update: Option<ObjectModelUpdate>,
    /// How the run ended.
    pub outcome: String,
    /// Simulated time [s].
    pub sim_time: f64,
    /// Wall time [s].
    pub wall_time: f64,
}

impl GraspSummary {
    /// The summary as JSON (the `aerolink sim grasp-… --json` output). `mass_estimate`,
    /// `mass_estimate_error` and `recovery_time` are null when the run ended before the
    /// hand-over (or, for the mass, when no estimate was made).
    pub fn to_json(&self) -> Value {
        let estimate =
            (self.release_time.is_some() && self.mass_estimate > 0.0).then_some(self.mass_estimate);
        json!({
            "scenario": self.scenario,
            "controller": self.controller,
            "thrust_grasping": self.thrust_grasping,
            "object_mass": self.object_mass,
            "mass_estimate": estimate,
            "mass_estimate_error": estimate.map(|m| m - self.object_mass),
            "contact_time": self.contact_time,
            "release_time": self.release_time,
            "contact_joints": self.contact_joints,
            "recovery_time": self.release_time.map(|_| self.recovery_time),
            "max_attitude_error_after_release": self.max_attitude_error_after_release,
            "max_position_error_after_release": self.max_position_error_after_release,
            "joint_torque_mean": self.joint_torque_mean,
            "planned_joint_torque_thrust": self.planned_joint_torque.0,
            "planned_joint_torque_joint_only": self.planned_joint_torque.1,
            "contact_force_mean": self.contact_force_mean,
            "object_slipped": self.object_slipped,
            "object_drift": self.object_drift,
            "final_orientation_error": self.final_orientation_error,
            "final_position_error": self.final_position_error,
            "model_total_mass": self.model_update.map(|u| u.total_mass),
            "model_cog_shift": self.model_update.map(|u| [u.cog_shift.x, u.cog_shift.y, u.cog_shift.z]),
            "outcome": self.outcome,
            "diverged": self.outcome.starts_with("diverged") || self.outcome.starts_with("controller"),
            "sim_time": self.sim_time,
            "wall_time": self.wall_time,
        })
    }
}

fn yaw3(v: &SVector<f64, J>) -> [f64; 3] {
    [v[1], v[3], v[5]]
}

/// Where the balls will be when both touch the object: closes q1, q3 yaw symmetrically until
/// the ball centres are `width + 2 r` apart, with the CoG at `position` and attitude `attitude`;
/// the object's centre sits `grasp_height` below the midpoint of the sponges
/// ([`GraspScenario::grasp_height`]).
fn handover_pose(
    model: &RobotModel<N>,
    ee: &EndEffectors,
    settings: &ContactSettings,
    width: f64,
    grasp_height: f64,
    position: &Vector3<f64>,
    attitude: &Matrix3<f64>,
) -> Result<Isometry3<f64>, ScenarioError> {
    let target = width + 2.0 * settings.radius;
    let centres = |yaw: f64| -> Result<[Vector3<f64>; 2], SimError> {
        let mut q = JointAngles::<N>::from_slice(&OPEN_FORM)?;
        q.yaw[0] = yaw;
        q.yaw[2] = yaw;
        let kin = model.kinematics(&q, &[0.0; N], &[0.0; N])?;
        Ok(ball_centres(&kin, ee))
    };
    let (mut lo, mut hi) = (OPEN_FORM[1], CLOSING_YAW);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let [a, b] = centres(mid)?;
        if (a - b).norm() > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let [a, b] = centres(0.5 * (lo + hi))?;
    // The object's centre `grasp_height` below the line between the sponges (world vertical).
    let centre = position + attitude * ((a + b) * 0.5) - Vector3::new(0.0, 0.0, grasp_height);
    let d = attitude * (a - b);
    // Box: its x axis (the 0.2 m side) along the line between the balls, in the horizontal plane.
    let yaw = d.y.atan2(d.x);
    Ok(Isometry3::from_parts(
        Translation3::from(centre),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ))
}

/// The hand gives the object's weight to the robot over `ramp` seconds from `start`: its
/// support force falls linearly from m g to zero (its spring anchor is put, every physics step,
/// below the object by the part of the weight it no longer carries, `s m g / k`, and level with
/// it, so that the hand neither pulls nor pushes sideways), then it lets go. `anchor` keeps the
/// hand's orientation. `ramp` = 0: lets go at once.
fn hand_give_way(
    sim: &mut Simulation<N>,
    object: &ObjectHandle,
    hand: &Hand,
    start: f64,
    ramp: f64,
    anchor: &mut Option<Isometry3<f64>>,
) {
    if !sim.world().object_is_held(object) {
        return;
    }
    let s = if ramp > 0.0 {
        ((sim.time() - start) / ramp).clamp(0.0, 1.0)
    } else {
        1.0
    };
    match anchor.as_ref() {
        Some(a) if s < 1.0 => {
            let mut pose = *a;
            let object_pose = sim.world().object_pose(object);
            pose.translation.vector = object_pose.translation.vector;
            pose.translation.vector.z -=
                s * sim.world().object_mass(object) * sim.model().gravity()
                    / hand.stiffness.max(1e-9);
            sim.world_mut().move_hand(object, &pose);
        }
        _ => {
            sim.world_mut().release_object(object);
            *anchor = None;
        }
    }
}

fn extra_channels(logger: &mut McapLogger) -> Result<(), ScenarioError> {
    logger.add_json_channel(
        "/grasp/contact",
        "aerolink.GraspContact",
        "Contact forces on the two end-effector balls (world, N), servo torques (N m), phase",
        &["time", "force_1", "force_2", "joint_torque", "phase"],
    )?;
    logger.add_json_channel(
        "/grasp/wrench_estimate",
        "aerolink.WrenchEstimate",
        "Momentum observer ŵ_ex (eq. 104, the Alg. 2 object in its model: {W}f in N, {CoG}τ in N m) and the Alg. 2 mass estimate",
        &["time", "wrench", "mass_estimate"],
    )?;
    Ok(())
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
    let object_observer = ObjectObserver::new(model)?;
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
        ..
    } = run;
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
        object_mass: scenario.object_mass(),
        mass_estimate: controller
            .estimator
            .result()
            .unwrap_or(controller.estimator.running_max()),
        contact_time: controller.contact_time,
        release_time: controller.release_time,
        contact_joints,
        recovery_time: metrics.recovery_time(&controller),
        max_attitude_error_after_release: metrics.max_attitude_error,
        max_position_error_after_release: metrics.max_position_error,
        joint_torque_mean: metrics.torque_sum.map(|s| s / hold),
        planned_joint_torque: planned,
        contact_force_mean: metrics.force_sum.map(|s| s / hold),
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

/// The grasp scenario's hooks on the one loop: the hand that brings and releases the object,
/// the wrench observer and Alg. 2, the grasp controller, metrics and log channels.
struct GraspRun<'a> {
    model: RobotModel<N>,
    scenario: GraspScenario,
    options: &'a GraspOptions,
    controller: GraspController,
    object_observer: ObjectObserver,
    ee: EndEffectors,
    metrics: GraspMetrics,
    object: Option<ObjectHandle>,
    /// When the hand starts to give way [s].
    handover_start: Option<f64>,
    /// Where the hand held the object at the contact.
    hand_anchor: Option<Isometry3<f64>>,
    hand: Hand,
    logger: Option<&'a mut McapLogger>,
}

impl GraspRun<'_> {
    /// The hand puts the object where the balls will touch it, seen from the robot's present
    /// CoG pose (true state: the person sees the robot), and follows the robot until the
    /// contact.
    fn hand_over(&mut self, sim: &mut Simulation<N>) -> Result<(), ScenarioError> {
        let js = sim.joint_state();
        let kin_now = self.model.kinematics(&js.q, &js.phi, &js.theta)?;
        let r = sim.root_pose().rotation.to_rotation_matrix().into_inner()
            * kin_now.cog_rotation_in_root;
        let (c, _) = sim.cog();
        let pose = handover_pose(
            &self.model,
            &self.ee,
            &self.options.contact,
            self.scenario.width(),
            self.scenario.grasp_height(),
            &c,
            &r,
        )?;
        self.hand_anchor = Some(pose);
        if let Some(o) = self.object.as_ref() {
            sim.world_mut().move_hand(o, &pose);
        } else {
            self.object = Some(sim.world_mut().add_object(
                self.scenario.shape(),
                self.scenario.object_mass(),
                &pose,
                &self.options.contact,
                Some(self.hand),
            ));
        }
        Ok(())
    }

    fn log_control(
        &mut self,
        sim: &Simulation<N>,
        readings: &SensorReadings<N>,
        output: &ControllerOutput<N>,
        wrench: &Vector6<f64>,
    ) -> Result<(), ScenarioError> {
        let Some(l) = self.logger.as_deref_mut() else {
            return Ok(());
        };
        let time = sim.time();
        l.on_control(sim, readings, output)?;
        let forces = self.object.as_ref().map_or([Vector3::zeros(); 2], |o| {
            sim.world().contact_forces(&self.ee, o)
        });
        let contact = ContactLog {
            time,
            force_1: forces[0].into(),
            force_2: forces[1].into(),
            joint_torque: sim.joint_servo_torques(),
            phase: format!("{:?}", self.controller.phase),
        };
        l.write_json("/grasp/contact", time, &contact)?;
        let estimate = WrenchEstimateLog {
            time,
            wrench: (*wrench).into(),
            mass_estimate: self.controller.mass_estimate,
        };
        l.write_json("/grasp/wrench_estimate", time, &estimate)?;
        Ok(())
    }
}

/// A `/grasp/contact` log message.
#[derive(Serialize)]
struct ContactLog {
    time: f64,
    force_1: [f64; 3],
    force_2: [f64; 3],
    joint_torque: [[f64; 2]; N],
    phase: String,
}

/// A `/grasp/wrench_estimate` log message.
#[derive(Serialize)]
struct WrenchEstimateLog {
    time: f64,
    wrench: [f64; 6],
    mass_estimate: f64,
}

impl RunHooks<Simulation<N>> for GraspRun<'_> {
    type Error = ScenarioError;

    fn control(&mut self, sim: &mut Simulation<N>) -> Result<Control, ScenarioError> {
        let time = sim.time();
        let tracking = self.object.is_some() && self.controller.contact_time.is_none();
        if (self.controller.handover_due && self.object.is_none()) || tracking {
            self.hand_over(sim)?;
        }
        if self.object.is_some()
            && self.controller.hand_should_release(time)
            && self.handover_start.is_none()
        {
            self.handover_start = Some(time);
        }
        let readings = sim.read_sensors();
        let payload = (self.controller.mass_estimate > 0.0).then_some((
            self.controller.mass_estimate,
            self.controller.payload_position,
        ));
        let wrench = self.object_observer.on_control(sim, &readings, payload)?;
        let servo = sim.joint_servo_torques();
        let output = match checked_output(self.controller.update(
            time,
            &readings,
            &servo,
            wrench[2],
            self.handover_start.is_some(),
        )) {
            Ok(o) => o,
            Err(failed) => return Ok(Control::Stop(failed)),
        };
        sim.set_command(output.command);
        if let Some(limits) = self.controller.torque_limits.take() {
            for (i, l) in limits.iter().enumerate() {
                for (k, v) in l.iter().enumerate() {
                    sim.world_mut().set_joint_torque_limit(i, k, *v);
                }
            }
        }
        self.metrics
            .on_control(sim, &self.controller, &self.ee, self.object.as_ref())?;
        self.log_control(sim, &readings, &output, &wrench)?;
        Ok(Control::Applied)
    }

    fn before_step(&mut self, sim: &mut Simulation<N>) -> Result<(), ScenarioError> {
        if let (Some(t0), Some(obj)) = (self.handover_start, self.object.as_ref()) {
            hand_give_way(
                sim,
                obj,
                &self.hand,
                t0,
                self.options.hand_release_time,
                &mut self.hand_anchor,
            );
        }
        Ok(())
    }

    fn after_step(&mut self, sim: &mut Simulation<N>) -> Result<(), ScenarioError> {
        self.object_observer.on_step(sim);
        if let Some(o) = self.object.as_ref() {
            self.metrics.on_step(sim, &self.controller, &self.ee, o)?;
        }
        if let Some(l) = self.logger.as_deref_mut() {
            l.on_step(sim)?;
        }
        Ok(())
    }

    fn finish(&mut self, sim: &Simulation<N>, report: &RunReport) -> Result<(), ScenarioError> {
        match self.logger.as_deref_mut() {
            Some(l) => Ok(l.on_finish(sim, report)?),
            None => Ok(()),
        }
    }
}

/// Metrics from the true state.
#[derive(Debug, Clone, Default)]
struct GraspMetrics {
    /// Last time ‖e_R‖ ≥ 0.05 rad after the release, before the manoeuvres.
    last_unrecovered: Option<f64>,
    max_attitude_error: f64,
    max_position_error: f64,
    torque_sum: [f64; 3],
    force_sum: [f64; 2],
    hold_samples: u64,
    lost_contact_samples: u64,
    object_reference: Option<Vector3<f64>>,
    max_drift: f64,
    final_errors: (f64, f64),
}

/// The sponges take the weight within this time after the release [s] (slip and hold metrics
/// start then): under the load step the object first sinks a few centimetres into rapier's
/// soft contacts (and the friction creeps), then comes back up within about 1.5 s.
const SAG_SETTLE: f64 = 1.5;
/// An object that moves more than this relative to the grasp centre has slipped [m].
const SLIP_DISTANCE: f64 = 0.03;
/// Recovery bound on ‖e_R‖ [rad] (the acceptance).
const RECOVERED_ATTITUDE: f64 = 0.05;

impl GraspMetrics {
    fn on_control(
        &mut self,
        sim: &Simulation<N>,
        controller: &GraspController,
        ee: &EndEffectors,
        object: Option<&ObjectHandle>,
    ) -> Result<(), ScenarioError> {
        let js = sim.joint_state();
        let kin = sim.model().kinematics(&js.q, &js.phi, &js.theta)?;
        let root = sim.root_pose();
        let r = root.rotation.to_rotation_matrix().into_inner() * kin.cog_rotation_in_root;
        let sp = controller.inner.setpoint();
        let (cog, _) = sim.cog();
        let e_rot = attitude_error(&r, &sp.attitude).norm();
        let e_pos = (cog - sp.position).norm();
        self.final_errors = (e_pos, e_rot);
        if let (Some(t_r), Some(object)) = (controller.release_time, object) {
            let time = sim.time();
            if time < t_r + HOLD_AFTER_RELEASE {
                self.max_attitude_error = self.max_attitude_error.max(e_rot);
                self.max_position_error = self.max_position_error.max(e_pos);
                if e_rot >= RECOVERED_ATTITUDE {
                    self.last_unrecovered = Some(time);
                }
            }
            // Relative to the grasp centre, from SAG_SETTLE after the release (once the
            // sponges have taken the weight).
            if time >= t_r + SAG_SETTLE {
                let [a, b] = sim.world().end_effector_centres(ee);
                let rel = root.rotation.inverse()
                    * (sim.world().object_pose(object).translation.vector - (a + b) * 0.5);
                let reference = *self.object_reference.get_or_insert(rel);
                self.max_drift = self.max_drift.max((rel - reference).norm());
            }
        }
        Ok(())
    }

    fn on_step(
        &mut self,
        sim: &Simulation<N>,
        controller: &GraspController,
        ee: &EndEffectors,
        object: &ObjectHandle,
    ) -> Result<(), ScenarioError> {
        let Some(t_r) = controller.release_time else {
            return Ok(());
        };
        if sim.time() < t_r + SAG_SETTLE {
            return Ok(());
        }
        let tau = sim.joint_servo_torques();
        for (s, t) in self.torque_sum.iter_mut().zip(tau.iter()) {
            *s += t[1].abs();
        }
        let forces = sim.world().contact_forces(ee, object);
        for (s, f) in self.force_sum.iter_mut().zip(forces.iter()) {
            *s += f.norm();
        }
        if forces.iter().any(|f| f.norm() < 0.5) {
            self.lost_contact_samples += 1;
        }
        self.hold_samples += 1;
        Ok(())
    }

    fn recovery_time(&self, controller: &GraspController) -> f64 {
        match (controller.release_time, self.last_unrecovered) {
            (Some(t_r), Some(t)) => t - t_r,
            _ => 0.0,
        }
    }

    fn slipped(&self) -> bool {
        self.max_drift > SLIP_DISTANCE
            || self.hold_samples == 0
            || self.lost_contact_samples * 10 > self.hold_samples
    }
}
