//! The flight scenarios of the DRAGON paper (Sec. 5.2) run in the simulator with the core's
//! controller, and their metrics.
//!
//! * `hover`: the normal form q = [0, π/2, 0, π/2, 0, π/2], 20 s.
//! * `transform`: the aerial transformation of Fig. 12, from the normal form to
//!   [−0.6, −π/2, −0.6, 0, 0, π/2] at the joint speed limit, then hover.
//! * `vertical-rhombus`: hover in the pose of Fig. 6(c)/Fig. 15 (the normal form in a vertical
//!   plane, every link tilted 45°), singularity avoidance on.
//!
//! The controller sees only the sensors (motion capture with noise and latency, gyro, encoders)
//! and runs at the configured rate with a zero-order hold; the metrics use the true state.

use std::time::Instant;

use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::pose::{PoseGains, PoseSetpoint};
use aerolink_core::control::{ControlMethod, FlightController as CoreController};
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde_json::json;

use crate::error::ScenarioError;
use aerolink_sim::config::SimConfig;
use aerolink_sim::controller::{
    ActuatorCommand, ControlDiagnostics, ControllerError, ControllerOutput, FlightController,
};
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::{InitialState, RunOutcome, SimObserver, Simulation};
use gimbal_integral::GimbalIntegral;
pub use gimbal_integral::{GIMBAL_INTEGRAL_GAIN, GIMBAL_INTEGRAL_LIMIT};

pub use crate::registry::Scenario;

pub mod fault_tolerance;
mod gimbal_integral;
mod metrics;
mod summary;
pub use fault_tolerance::{RotorFailureMetrics, RotorFailureSummary};
pub use metrics::{FlightMetrics, MetricsSample, GYRO_BANDS};
pub use summary::ScenarioSummary;

/// The push of the `disturbance` scenario: 20 N sideways (world y) for 0.1 s (2 N s) at the
/// end of link 4, 5 s into the run.
pub const DISTURBANCE_PUSH: aerolink_sim::simulation::ExternalPush =
    aerolink_sim::simulation::ExternalPush {
        link: 3,
        force: Vector3::new(0.0, 20.0, 0.0),
        start: 5.0,
        duration: 0.1,
    };

impl Scenario {
    /// Every variant, in the registry's order.
    pub const ALL: [Scenario; 7] = [
        Scenario::Hover,
        Scenario::Transform,
        Scenario::VerticalRhombus,
        Scenario::Disturbance,
        Scenario::RotorFailure,
        Scenario::RotorFailureTransform,
        Scenario::RotorFailureRhombus,
    ];

    /// Default duration \[s\].
    pub fn default_duration(&self) -> f64 {
        match self {
            Scenario::Transform => 30.0,
            Scenario::Disturbance => 15.0,
            _ => 20.0,
        }
    }

    /// Desired attitude `{W}R_{CoG}` of the scenario.
    pub fn attitude(&self) -> Matrix3<f64> {
        match self {
            Scenario::VerticalRhombus | Scenario::RotorFailureRhombus => fig6c_attitude(),
            _ => Matrix3::identity(),
        }
    }

    /// Joint angles at the start and the end.
    pub fn joints(&self) -> ([f64; 6], [f64; 6]) {
        let end = match self {
            Scenario::Transform | Scenario::RotorFailureTransform => [
                -0.6,
                -core::f64::consts::FRAC_PI_2,
                -0.6,
                0.0,
                0.0,
                core::f64::consts::FRAC_PI_2,
            ],
            _ => NORMAL_FORM,
        };
        (NORMAL_FORM, end)
    }
}

/// Settings of a scenario run.
#[derive(Debug, Clone)]
pub struct ScenarioOptions {
    /// Control method, default [`ControlMethod::Proposed`].
    pub method: ControlMethod,
    /// Simulated duration \[s\]; `None` = the scenario's default.
    pub duration: Option<f64>,
    /// Simulator settings (physics step, control rate, noise, servo gains, seed).
    pub config: SimConfig,
    /// Metrics ignore the first `settle_time` seconds \[s\], default 2.
    pub settle_time: f64,
    /// When the joint motion of `transform` starts \[s\], default 2.
    pub motion_start: f64,
    /// Allocator settings (singularity and large-thrust avoidance, thresholds).
    pub allocator: AllocatorConfig,
    /// Raised (e.g. by Ctrl-C) to stop the run early; the logs stay valid.
    pub stop_flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Faults to inject ([`aerolink_sim::faults`]), besides the scenario's own
    /// ([`Scenario::faults`]).
    pub faults: Vec<aerolink_sim::faults::Fault>,
    /// Rotor-failure detection in the controller (DRAGON (103)–(104) residual,
    /// [`aerolink_core::control::RotorMonitor`]): `None` = the scenario's default (on for the
    /// `rotor-failure` scenarios, off otherwise).
    pub rotor_monitor: Option<bool>,
    /// Settings of the rotor monitor when it is on.
    pub rotor_monitor_config: aerolink_core::control::RotorMonitorConfig,
    /// Once a rotor is found failed, move the joints to the three-rotor form
    /// ([`fault_tolerance::three_rotor_form`]), default true.
    pub reconfigure_on_failure: bool,
    /// Anti-windup for a saturated command
    /// ([`aerolink_core::control::FlightController::set_integrator_hold_on_saturation`]):
    /// `None` = the scenario's default (on for the `rotor-failure` scenarios, whose remaining
    /// rotors run at their limits, off otherwise).
    pub integrator_hold: Option<bool>,
    /// Integral correction of the gimbal commands for the servos' steady-state error
    /// ([`CoreFlightController::set_gimbal_integral`]): `None` = the scenario's default (on for
    /// the `rotor-failure` scenarios, off otherwise).
    pub gimbal_integral: Option<bool>,
    /// Gimbal roll inertia I_φ \[kg m²\] of every gimbal (DRAGON (13), (15), (22), (33)): the
    /// inertia distal to the roll joint about the roll axis at θ = 0, set by moving the rotors
    /// along their arm ([`aerolink_sim::world::with_roll_inertia`]); the simulated world and the
    /// controller's model are both built from the changed robot ([`Self::robot_model`]).
    /// `None` (default) = the robot's own (the quad: 5.68e-3). Accepted range:
    /// [`aerolink_sim::world::roll_inertia_range`] (the quad: [9.8e-4, 1]).
    pub roll_inertia: Option<f64>,
}

impl ScenarioOptions {
    /// The robot a run with these options flies: `model`, with every gimbal's roll inertia set
    /// to [`Self::roll_inertia`] when it is given. Errors (a bad input,
    /// [`aerolink_sim::SimError::RollInertia`]) when the robot cannot take that inertia.
    pub fn robot_model<const N: usize>(
        &self,
        model: RobotModel<N>,
    ) -> Result<RobotModel<N>, ScenarioError> {
        match self.roll_inertia {
            None => Ok(model),
            Some(i_phi) => Ok(RobotModel::new(aerolink_sim::world::with_roll_inertia(
                model.params(),
                i_phi,
            )?)?),
        }
    }
}

impl Default for ScenarioOptions {
    fn default() -> Self {
        Self {
            method: ControlMethod::Proposed,
            duration: None,
            config: SimConfig::default(),
            settle_time: 2.0,
            motion_start: 2.0,
            allocator: AllocatorConfig::default(),
            stop_flag: None,
            faults: Vec::new(),
            rotor_monitor: None,
            rotor_monitor_config: aerolink_core::control::RotorMonitorConfig::default(),
            reconfigure_on_failure: true,
            integrator_hold: None,
            gimbal_integral: None,
            roll_inertia: None,
        }
    }
}

/// The joint targets of a scenario: every joint moves from `start` toward `end` at
/// `max_speed`, from time `motion_start` on (the joints' quasi-static motion of DRAGON Sec. 5.1,
/// e.g. the transformation of Fig. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTrajectory<const N: usize> {
    /// Joint angles before the motion \[rad\].
    pub start: JointAngles<N>,
    /// Joint angles at the end of the motion \[rad\].
    pub end: JointAngles<N>,
    /// When the motion starts \[s\].
    pub motion_start: f64,
    /// Speed of every joint while it moves [rad/s].
    pub max_speed: f64,
}

impl<const N: usize> JointTrajectory<N> {
    /// Joint targets at `time` \[s\].
    pub fn at(&self, time: f64) -> JointAngles<N> {
        let travelled = ((time - self.motion_start) * self.max_speed).max(0.0);
        let mut q = self.start;
        let step = |a: f64, b: f64| a + (b - a).clamp(-travelled, travelled);
        for k in 0..N {
            q.pitch[k] = step(self.start.pitch[k], self.end.pitch[k]);
            q.yaw[k] = step(self.start.yaw[k], self.end.yaw[k]);
        }
        q
    }
}

/// The core's controller behind the simulator's controller interface: sensor readings →
/// [`RobotEstimate`](aerolink_core::control::RobotEstimate) → [`CoreController::step`] → actuator command; joint targets follow the
/// scenario at the joint speed limit.
pub struct CoreFlightController<const N: usize> {
    controller: CoreController<N>,
    setpoint: PoseSetpoint,
    joints: JointTrajectory<N>,
    last_time: Option<f64>,
    internal_forces: [Vector3<f64>; N],
    /// The last step's diagnostics, for metrics.
    pub last: Option<aerolink_core::control::StepOutput<N>>,
    /// When each rotor was first reported out \[s\].
    rotors_out_at: [Option<f64>; N],
    /// Move the joints to the three-rotor form once a rotor is out.
    reconfigure: bool,
    /// The three-rotor form chosen (joints, the thrust its hover needs \[N\]).
    form: Option<(JointAngles<N>, Option<f64>)>,
    /// The root state from the last fresh motion-capture sample, propagated with the gyro
    /// while motion capture is lost.
    dead_reckoning: Option<DeadReckoning>,
    /// The gimbal integral when on ([`Self::set_gimbal_integral`]).
    gimbal_integral: Option<GimbalIntegral<N>>,
}

/// How old the motion-capture sample may be before the controller stops trusting it and
/// propagates its last estimate with the gyro \[s\] (five samples at 100 Hz).
pub const MOCAP_TIMEOUT: f64 = 0.05;

/// The root link's state when motion capture is lost: the attitude is integrated with the
/// gyro, the position with the last measured velocity (which is held).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DeadReckoning {
    time: f64,
    sample_time: f64,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    attitude: Matrix3<f64>,
}

impl<const N: usize> CoreFlightController<N> {
    /// A controller hovering at `position` (CoG, world) with `attitude`, moving the joints from
    /// `start` to `end` from time `motion_start` at `max_speed`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: RobotModel<N>,
        method: ControlMethod,
        allocator: AllocatorConfig,
        position: Vector3<f64>,
        attitude: Matrix3<f64>,
        start: JointAngles<N>,
        end: JointAngles<N>,
        motion_start: f64,
        max_speed: f64,
    ) -> Result<Self, ScenarioError> {
        // The log records τ'_min of every command (`allocation.tau_min_fixed_phi`).
        let allocator = AllocatorConfig {
            report_fixed_phi_feasibility: true,
            ..allocator
        };
        let controller = CoreController::new(model, method, PoseGains::default(), allocator)?;
        Ok(Self {
            controller,
            setpoint: PoseSetpoint {
                position,
                attitude,
                ..PoseSetpoint::default()
            },
            joints: JointTrajectory {
                start,
                end,
                motion_start,
                max_speed,
            },
            last_time: None,
            internal_forces: [Vector3::zeros(); N],
            last: None,
            rotors_out_at: [None; N],
            reconfigure: false,
            form: None,
            dead_reckoning: None,
            gimbal_integral: None,
        })
    }

    /// Turns on rotor-failure detection ([`CoreController::enable_rotor_monitor`]); with
    /// `reconfigure`, a rotor found out sends the joints to the three-rotor form
    /// ([`fault_tolerance::three_rotor_form`]) from where they are.
    pub fn enable_rotor_monitor(
        &mut self,
        config: aerolink_core::control::RotorMonitorConfig,
        reconfigure: bool,
    ) -> Result<(), ScenarioError> {
        self.controller.enable_rotor_monitor(Some(config))?;
        self.reconfigure = reconfigure;
        Ok(())
    }

    /// Anti-windup for a saturated command
    /// ([`aerolink_core::control::FlightController::set_integrator_hold_on_saturation`]).
    pub fn set_integrator_hold_on_saturation(&mut self, on: bool) {
        self.controller.set_integrator_hold_on_saturation(on);
    }

    /// Turns the gimbal integral on or off (off by default; turning it on starts from zero).
    /// A gimbal servo holding its angle against a load (the gimbal module's weight at a large
    /// roll, the thrust's reaction) settles off its command; the allocation's thrust directions
    /// are then not the ones flown, and the pose controller's slow integrators (Table 2) leave
    /// the resulting wrench error as a lasting pose offset. When on, each gimbal command gets a
    /// correction `c += k dt (allocated_prev − encoder)` (the allocation's angle of the last
    /// step against what the encoder reads now), k = [`GIMBAL_INTEGRAL_GAIN`], `|c|` ≤
    /// [`GIMBAL_INTEGRAL_LIMIT`], the sum kept within the gimbal's limits.
    pub fn set_gimbal_integral(&mut self, on: bool) {
        self.gimbal_integral = on.then(GimbalIntegral::new);
    }

    /// When each rotor was first reported out \[s\] (`None`: never).
    pub fn rotors_out_at(&self) -> &[Option<f64>; N] {
        &self.rotors_out_at
    }

    /// The three-rotor form the joints were sent to and the thrust its hover needs \[N\].
    pub fn three_rotor_form(&self) -> Option<&(JointAngles<N>, Option<f64>)> {
        self.form.as_ref()
    }

    /// The estimate the controller uses: the sensors' while motion capture is fresh; when its
    /// sample is older than [`MOCAP_TIMEOUT`], the last fresh one propagated (attitude by
    /// the gyro, position by the held velocity).
    fn estimate(
        &mut self,
        time: f64,
        sensors: &SensorReadings<N>,
    ) -> aerolink_core::control::RobotEstimate<N> {
        let mut estimate = sensors.robot_estimate();
        let age = time - sensors.mocap.sample_time;
        match &mut self.dead_reckoning {
            Some(dr) if age > MOCAP_TIMEOUT && sensors.mocap.sample_time <= dr.sample_time => {
                let dt = (time - dr.time).max(0.0);
                let turn = nalgebra::Rotation3::new(sensors.gyro * dt);
                dr.attitude *= turn.matrix();
                dr.position += dr.velocity * dt;
                dr.time = time;
                estimate.root_position = dr.position;
                estimate.root_velocity = dr.velocity;
                estimate.root_attitude = dr.attitude;
            }
            _ => {
                self.dead_reckoning = Some(DeadReckoning {
                    time,
                    sample_time: sensors.mocap.sample_time,
                    position: estimate.root_position,
                    velocity: estimate.root_velocity,
                    attitude: estimate.root_attitude,
                });
            }
        }
        estimate
    }

    /// The gimbal commands sent to the servos: the allocation's, plus the gimbal integral's
    /// corrections when it is on ([`Self::set_gimbal_integral`]), within the gimbal limits.
    fn gimbal_commands(
        &mut self,
        dt: f64,
        sensors: &SensorReadings<N>,
        command: &aerolink_core::control::allocation::Command<N>,
    ) -> ([f64; N], [f64; N]) {
        match self.gimbal_integral.as_mut() {
            Some(integral) => {
                integral.apply(dt, sensors, command, self.controller.model().params())
            }
            None => (command.phi, command.theta),
        }
    }

    /// Replaces the CoG setpoint (e.g. with one received from another process).
    pub fn set_setpoint(&mut self, setpoint: PoseSetpoint) {
        self.setpoint = setpoint;
    }

    /// Replaces the internal forces handed to the allocator (default zero).
    pub fn set_internal_forces(&mut self, forces: [Vector3<f64>; N]) {
        self.internal_forces = forces;
    }

    /// Takes a grasped object into the control model, or removes it with `None` (Sec. 4.3; see
    /// [`CoreController::set_payload`]).
    pub fn set_payload(
        &mut self,
        payload: Option<aerolink_core::control::Payload>,
    ) -> Result<(), ScenarioError> {
        self.controller
            .set_payload(payload)
            .map_err(ScenarioError::from)
    }

    /// From `time` on, the joints move from their current targets to `goal` at the speed limit.
    pub fn set_joint_goal(&mut self, time: f64, goal: JointAngles<N>) {
        if goal != self.joints.end {
            self.joints.start = self.joint_targets(time);
            self.joints.end = goal;
            self.joints.motion_start = time;
        }
    }

    /// The CoG setpoint.
    pub fn setpoint(&self) -> &PoseSetpoint {
        &self.setpoint
    }

    /// Joint targets at `time`: every joint moves at `max_speed` toward its end value.
    pub fn joint_targets(&self, time: f64) -> JointAngles<N> {
        self.joints.at(time)
    }
}

impl<const N: usize> FlightController<N> for CoreFlightController<N> {
    fn update(
        &mut self,
        time: f64,
        sensors: &SensorReadings<N>,
    ) -> Result<ControllerOutput<N>, ControllerError> {
        let dt = match self.last_time {
            Some(t) if time > t => time - t,
            _ => 0.025,
        };
        self.last_time = Some(time);
        let estimate = self.estimate(time, sensors);
        let out = self
            .controller
            .step(&estimate, &self.setpoint, &self.internal_forces, dt)?;
        for i in 0..N {
            let newly_out = out.rotors_out.get(i).copied().unwrap_or(false)
                && self.rotors_out_at.get(i).is_some_and(|at| at.is_none());
            if !newly_out {
                continue;
            }
            if let Some(at) = self.rotors_out_at.get_mut(i) {
                *at = Some(time);
            }
            if self.reconfigure && self.form.is_none() {
                let from = self.joint_targets(time);
                let form = fault_tolerance::reconfiguration_form(
                    self.controller.model(),
                    &from,
                    &self.setpoint.attitude,
                    i,
                );
                self.set_joint_goal(time, form.0);
                self.form = Some(form);
            }
        }
        let (phi, theta) = self.gimbal_commands(dt, sensors, &out.command);
        let command = ActuatorCommand {
            joints: self.joint_targets(time),
            lambda: out.command.lambda,
            phi,
            theta,
        };
        let w = |v: &nalgebra::Vector6<f64>| [v[0], v[1], v[2], v[3], v[4], v[5]];
        let diagnostics = ControlDiagnostics {
            setpoint: Some(json!({
                "position": self.setpoint.position.as_slice(),
                "joints_pitch": &command.joints.pitch[..N.saturating_sub(1)],
                "joints_yaw": &command.joints.yaw[..N.saturating_sub(1)],
            })),
            estimate: Some(json!({
                "position": out.state.position.as_slice(),
                "velocity": out.state.velocity.as_slice(),
                "angular_velocity": out.state.angular_velocity.as_slice(),
            })),
            errors: Some(json!({
                "e_r": out.desired.position_error.as_slice(),
                "e_R": out.desired.attitude_error.as_slice(),
            })),
            desired_wrench: Some(w(&out.desired.full)),
            truncated_wrench: Some(w(&out.desired.truncated)),
            allocation: Some(json!({
                "status": out.report.status.as_str(),
                "residual": out.report.residual,
                "iterations": out.report.iterations,
                "singularity_avoidance": out.report.singularity_avoidance,
                "tau_min_fixed_phi": out.report.tau_min_fixed_phi,
                "rotors_out": out.rotors_out.as_slice(),
                "rotor_loss": self.controller.rotor_monitor().map(|m| m.loss().to_vec()),
            })),
        };
        self.last = Some(out);
        Ok(ControllerOutput {
            command,
            diagnostics,
        })
    }
}

/// Name of a control method on the command line.
pub fn method_name(method: ControlMethod) -> &'static str {
    match method {
        ControlMethod::Proposed => "proposed",
        ControlMethod::PaperLiteral => "paper",
        ControlMethod::Conventional => "conventional",
    }
}

/// Where a scenario's setpoints come from when they are not the scenario's own (e.g. another
/// process, see `ipc`): called before every control update with the controller to update.
pub trait SetpointSource<const N: usize> {
    /// Updates `controller`'s setpoint and joint goal at simulated time `time` \[s\]; an error
    /// stops the run (outcome "controller failed").
    fn before_control(
        &mut self,
        time: f64,
        controller: &mut CoreFlightController<N>,
    ) -> Result<(), ControllerError>;
}

/// The scenario's controller with its setpoints taken from a [`SetpointSource`], and the
/// thrust metrics of Alg. 1 (DRAGON Sec. 3.6.1) from the allocator's report.
struct SourcedController<'c, 's, const N: usize> {
    controller: &'c mut CoreFlightController<N>,
    source: Option<&'s mut dyn SetpointSource<N>>,
    thrust: ThrustJumpMetrics<N>,
}

/// What Alg. 1 (DRAGON Sec. 3.6.1, eq. 75–76) bounds, measured at every control update.
#[derive(Debug, Clone, Copy, Default)]
pub struct ThrustJumpMetrics<const N: usize> {
    /// Largest ‖λ − λ_tr‖∞ of a control cycle \[N\] (the refined thrusts against the rough ones
    /// of the same cycle; Alg. 1 keeps it ≤ Δλ).
    max_gap: f64,
    /// Largest ‖λ(k) − λ(k − 1)‖∞ between consecutive control cycles \[N\].
    max_step: f64,
    /// Control cycles in which Alg. 1 engaged.
    engaged: u64,
    /// Control cycles.
    cycles: u64,
    last: Option<[f64; N]>,
}

impl<const N: usize> ThrustJumpMetrics<N> {
    /// Records one control cycle: the commanded thrusts `lambda` \[N\], the allocator's
    /// ‖λ − λ_tr‖∞ `thrust_gap` \[N\] and whether Alg. 1 engaged.
    pub fn sample(&mut self, lambda: &[f64; N], thrust_gap: f64, engaged: bool) {
        self.max_gap = self.max_gap.max(thrust_gap);
        self.engaged += u64::from(engaged);
        if let Some(last) = self.last {
            let jump = lambda
                .iter()
                .zip(last.iter())
                .fold(0.0_f64, |j, (a, b)| j.max((a - b).abs()));
            self.max_step = self.max_step.max(jump);
        }
        self.last = Some(*lambda);
        self.cycles += 1;
    }
}

impl<const N: usize> FlightController<N> for SourcedController<'_, '_, N> {
    fn update(
        &mut self,
        time: f64,
        sensors: &SensorReadings<N>,
    ) -> Result<ControllerOutput<N>, ControllerError> {
        if let Some(source) = self.source.as_mut() {
            source.before_control(time, self.controller)?;
        }
        let out = self.controller.update(time, sensors)?;
        let (gap, engaged) = self.controller.last.as_ref().map_or((0.0, false), |s| {
            (s.report.thrust_gap, s.report.sr_damping.is_some())
        });
        self.thrust.sample(&out.command.lambda, gap, engaged);
        Ok(out)
    }
}

/// The robot at rest in hover at joint angles `q0` with its CoG frame at `attitude`: the
/// allocation of gravity (eq. 45) sets φ, θ and λ, the root link `{L_1}` is at `root_position`.
pub fn hover_initial_state(
    model: &RobotModel<4>,
    q0: JointAngles<4>,
    attitude: &Matrix3<f64>,
    root_position: Vector3<f64>,
) -> Result<InitialState<4>, ScenarioError> {
    let kin = model.kinematics(&q0, &[0.0; 4], &[0.0; 4])?;
    let mut allocator =
        aerolink_core::control::allocation::Allocator::new(AllocatorConfig::default());
    let mut hover = aerolink_core::control::allocation::Command::default();
    allocator.allocate(
        model,
        &kin,
        &aerolink_core::control::allocation::AllocationRequest::wrench(
            model.gravity_wrench(attitude),
        ),
        &mut hover,
    )?;
    let root_attitude = attitude * kin.cog_rotation_in_root.transpose();
    Ok(InitialState {
        root_position,
        root_attitude: UnitQuaternion::from_matrix(&root_attitude),
        q: q0,
        phi: hover.phi,
        theta: hover.theta,
        lambda: hover.lambda,
        ..InitialState::default()
    })
}

/// Runs `scenario` for the quad `model` with extra observers (e.g. an MCAP logger).
pub fn run_scenario(
    model: RobotModel<4>,
    scenario: Scenario,
    options: &ScenarioOptions,
    extra: &mut [&mut dyn SimObserver<4>],
) -> Result<ScenarioSummary, ScenarioError> {
    run_scenario_with_source(model, scenario, options, extra, None)
}

/// [`run_scenario`] with the setpoints of a [`SetpointSource`] (the scenario's own when `None`).
pub fn run_scenario_with_source(
    model: RobotModel<4>,
    scenario: Scenario,
    options: &ScenarioOptions,
    extra: &mut [&mut dyn SimObserver<4>],
    source: Option<&mut dyn SetpointSource<4>>,
) -> Result<ScenarioSummary, ScenarioError> {
    // One robot for the world and the controller (the roll inertia of the options).
    let model = options.robot_model(model)?;
    let (start, end) = scenario.joints();
    let q0 = JointAngles::<4>::from_slice(&start)?;
    let q1 = JointAngles::<4>::from_slice(&end)?;
    let attitude = scenario.attitude();
    let initial = hover_initial_state(&model, q0, &attitude, Vector3::new(0.0, 0.0, 1.0))?;
    let mut sim = Simulation::with_initial_state(model, options.config, &initial)?;
    let mut faults = scenario.faults();
    faults.extend(options.faults.iter().copied());
    sim.set_faults(aerolink_sim::faults::FaultSchedule::new(faults, 4)?);
    if let Some(flag) = &options.stop_flag {
        sim.set_stop_flag(flag.clone());
    }
    if scenario == Scenario::Disturbance {
        sim.set_push(Some(DISTURBANCE_PUSH));
    }
    let (cog, _) = sim.cog();
    let max_speed = model.params().links[0].joint.max_speed;
    let mut controller = CoreFlightController::new(
        model,
        options.method,
        options.allocator,
        cog,
        attitude,
        q0,
        q1,
        options.motion_start,
        max_speed,
    )?;
    if options
        .rotor_monitor
        .unwrap_or(scenario.expects_rotor_failure())
    {
        controller
            .enable_rotor_monitor(options.rotor_monitor_config, options.reconfigure_on_failure)?;
    }
    let integrator_hold = options
        .integrator_hold
        .unwrap_or(scenario.expects_rotor_failure());
    controller.set_integrator_hold_on_saturation(integrator_hold);
    let gimbal_integral = options
        .gimbal_integral
        .unwrap_or(scenario.expects_rotor_failure());
    controller.set_gimbal_integral(gimbal_integral);
    let mut metrics = FlightMetrics::new(options.settle_time, cog, attitude);
    let mut failure = RotorFailureMetrics::new(cog);
    let duration = options.duration.unwrap_or(scenario.default_duration());
    let started = Instant::now();
    let thrust;
    let report = {
        let mut observers: Vec<&mut dyn SimObserver<4>> = vec![&mut metrics, &mut failure];
        for o in extra.iter_mut() {
            observers.push(&mut **o);
        }
        let mut sourced = SourcedController {
            controller: &mut controller,
            source,
            thrust: ThrustJumpMetrics::default(),
        };
        let report = sim.run(duration, &mut sourced, &mut observers)?;
        thrust = sourced.thrust;
        report
    };
    let wall_time = started.elapsed().as_secs_f64();
    let mut summary = scenario_summary(
        scenario,
        options.method,
        &metrics,
        &thrust,
        &report.outcome,
        report.end_time,
        wall_time,
    );
    summary.faults = sim
        .faults()
        .map(|f| f.faults().to_vec())
        .unwrap_or_default();
    let out_at = controller.rotors_out_at();
    summary.rotors_out = (0..4)
        .filter(|&i| out_at[i].is_some())
        .map(|i| i + 1)
        .collect();
    let failed = sim.fault_events().iter().find_map(|f| match f.kind {
        aerolink_sim::faults::FaultKind::RotorOut { rotor } => Some(rotor),
        _ => None,
    });
    let form = controller.three_rotor_form().map(|(q, thrust)| {
        let mut flat = Vec::new();
        for k in 0..3 {
            flat.push(q.pitch[k]);
            flat.push(q.yaw[k]);
        }
        (flat, *thrust)
    });
    summary.rotor_failure =
        failure.summary(failed.and_then(|r| out_at.get(r).copied().flatten()), form);
    summary.roll_inertia = aerolink_sim::world::roll_inertias(model.params()).to_vec();
    summary.integrator_hold = integrator_hold;
    summary.gimbal_integral = gimbal_integral;
    Ok(summary)
}

/// The summary of a run of `scenario` with `method` that ended with `outcome` at `end_time`
/// \[s\] after `wall_time` \[s\], from its metrics (whatever engine produced them).
pub fn scenario_summary<const N: usize>(
    scenario: Scenario,
    method: ControlMethod,
    metrics: &FlightMetrics,
    thrust: &ThrustJumpMetrics<N>,
    outcome: &RunOutcome,
    end_time: f64,
    wall_time: f64,
) -> ScenarioSummary {
    let diverged = match outcome {
        RunOutcome::Diverged { .. } | RunOutcome::ControllerFailed { .. } => Some(end_time),
        RunOutcome::Completed | RunOutcome::Interrupted => None,
    };
    ScenarioSummary {
        scenario: scenario.name(),
        controller: method_name(method),
        rms_e_r: metrics.rms_e_r(),
        rms_e_rot: metrics.rms_e_rot(),
        gimbal_rate_rms: metrics.gimbal_rate_rms(),
        gyro_band_power: metrics.gyro_band_power(),
        max_thrust: metrics.max_thrust,
        max_thrust_gap: thrust.max_gap,
        max_thrust_step: thrust.max_step,
        large_thrust_cycles: (thrust.engaged, thrust.cycles),
        saturation_time: metrics.saturation_time,
        max_position_error: metrics.max_position_error,
        final_error: metrics.final_error,
        diverged,
        outcome: outcome.to_string(),
        sim_time: end_time,
        wall_time,
        metric_samples: metrics.samples(),
        faults: Vec::new(),
        rotors_out: Vec::new(),
        rotor_failure: None,
        roll_inertia: Vec::new(),
        integrator_hold: false,
        gimbal_integral: false,
    }
}
