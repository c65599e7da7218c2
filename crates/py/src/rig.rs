//! `aerolink.sim.ScenarioRig`: everything of a flight scenario of the rapier simulator except the
//! physics, for flying the same scenario in another engine (`aerolink.mujoco`): the scenario's
//! initial state, CoG setpoint, attitude, joint trajectory and push
//! (`aerolink_scenarios::flight`), the sensor model with its seed
//! (`aerolink_sim::sensors::SensorModel`), the actuator models (`aerolink_sim::ActuatorBank`:
//! rotor lag, speed-limited joint references, gimbal servo torques) and the flight metrics
//! (`FlightMetrics`, `ThrustJumpMetrics`, `scenario_summary`): the same Rust code the rapier run
//! calls, so both engines feed the controller and are scored alike. Also `open_loop_hover`, the
//! rapier side of the open-loop cross-check.

use std::time::Instant;

use aerolink_analysis::model_file::dragon_quad;
use aerolink_analysis::urdf::{to_mjcf, MjcfOptions};
use aerolink_core::control::actuators::ServoParams;
use aerolink_core::multilink::{JointAngles, RobotModel};
use aerolink_scenarios::flight::{
    hover_initial_state, method_name, scenario_summary, FlightMetrics, JointTrajectory,
    MetricsSample, Scenario, ScenarioOptions, ThrustJumpMetrics, DISTURBANCE_PUSH,
};
use aerolink_sim::actuator_bank::ActuatorBank;
use aerolink_sim::controller::ActuatorCommand;
use aerolink_sim::sensors::{RootSample, SensorModel};
use aerolink_sim::world::JointState;
use aerolink_sim::{HoldController, InitialState, RunOutcome, Simulation};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array1, array2_rows, fixed, mat3_array, matrix, scalar};
use crate::sim::scenario_options;

/// The quad's 4 links; `sim.run` flies the built-in quad.
const N: usize = 4;

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

fn joints_of(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<JointAngles<N>> {
    let q = fixed::<{ 2 * (N - 1) }>(obj, name)?;
    JointAngles::<N>::from_slice(&q).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

fn joints_vec(q: &JointAngles<N>) -> [f64; 2 * (N - 1)] {
    let mut out = [0.0; 2 * (N - 1)];
    q.write_slice(&mut out);
    out
}

fn rotation_of(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    Ok(Matrix3::from_row_slice(&matrix(obj, name, 3, 3)?))
}

/// A flight scenario of `aerolink.sim.run` without its physics: the scenario's set-up, the
/// sensor model with the run's seed, the actuator models and the metrics, stepped by another
/// engine (see the module doc of `aerolink.mujoco`).
///
/// Per physics step the engine calls, in the rapier loop's order: at each control instant
/// (`read` → controller → `set_command`), then `actuate` with the
/// true joint state, its own step, `record` and `sample` with the true state
/// after the step. `summary` gives the summary of `sim.run`.
#[pyclass(module = "aerolink.sim")]
pub struct ScenarioRig {
    scenario: Scenario,
    options: ScenarioOptions,
    model: RobotModel<N>,
    initial: InitialState<N>,
    cog: Vector3<f64>,
    trajectory: JointTrajectory<N>,
    sensors: SensorModel<N>,
    actuators: ActuatorBank<N>,
    command: ActuatorCommand<N>,
    metrics: FlightMetrics,
    thrust: ThrustJumpMetrics<N>,
}

#[pymethods]
impl ScenarioRig {
    /// The rig of `scenario` with the arguments of `aerolink.sim.run` (controller, duration
    /// \[s\], noise seed, gimbal roll servo gains `servo_kp` [1/s²] / `servo_kd` [1/s], control
    /// `rate` \[Hz\], `large_thrust_avoidance`), checked the same way.
    #[new]
    #[pyo3(signature = (scenario, controller="proposed", duration=None, seed=0, *, servo_kp=None, servo_kd=None, rate=None, large_thrust_avoidance=false))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn new(
        scenario: &str,
        controller: &str,
        duration: Option<f64>,
        seed: u64,
        servo_kp: Option<f64>,
        servo_kd: Option<f64>,
        rate: Option<f64>,
        large_thrust_avoidance: bool,
    ) -> PyResult<Self> {
        let (scenario, options) = scenario_options(
            scenario,
            controller,
            duration,
            seed,
            servo_kp,
            servo_kd,
            rate,
            large_thrust_avoidance,
        )?;
        let model = dragon_quad().map_err(runtime)?;
        let (start, end) = scenario.joints();
        let q0 = JointAngles::<N>::from_slice(&start).map_err(runtime)?;
        let q1 = JointAngles::<N>::from_slice(&end).map_err(runtime)?;
        let attitude = scenario.attitude();
        let initial = hover_initial_state(&model, q0, &attitude, Vector3::new(0.0, 0.0, 1.0))
            .map_err(runtime)?;
        // The CoG setpoint: the CoG of the initial state from the core's kinematics (rapier's
        // run takes its world's CoG, the same point to f32 precision).
        let kin = model
            .kinematics(&initial.q, &initial.phi, &initial.theta)
            .map_err(runtime)?;
        let cog = initial.root_position + initial.root_attitude * kin.cog_in_root;
        let trajectory = JointTrajectory {
            start: q0,
            end: q1,
            motion_start: options.motion_start,
            max_speed: model.params().links[0].joint.max_speed,
        };
        let actuators = ActuatorBank::new(model.params(), &options.config, &initial.lambda, &q0)
            .map_err(runtime)?;
        let sensors = SensorModel::new(options.config.sensors, options.config.seed);
        let command = ActuatorCommand {
            joints: initial.q,
            lambda: initial.lambda,
            phi: initial.phi,
            theta: initial.theta,
        };
        let metrics = FlightMetrics::new(options.settle_time, cog, attitude);
        Ok(Self {
            scenario,
            options,
            model,
            initial,
            cog,
            trajectory,
            sensors,
            actuators,
            command,
            metrics,
            thrust: ThrustJumpMetrics::default(),
        })
    }

    /// Scenario name.
    #[getter]
    fn scenario(&self) -> &'static str {
        self.scenario.name()
    }

    /// Control method name (`proposed`, `conventional`, `paper`), for `dragon.FlightController`.
    #[getter]
    fn controller(&self) -> &'static str {
        method_name(self.options.method)
    }

    /// Whether Alg. 1 (large-thrust avoidance) is on, for `dragon.FlightController`.
    #[getter]
    fn large_thrust_avoidance(&self) -> bool {
        self.options.allocator.large_thrust_avoidance
    }

    /// Simulated duration \[s\] (the given one or the scenario's default).
    #[getter]
    fn duration(&self) -> f64 {
        self.options
            .duration
            .unwrap_or(self.scenario.default_duration())
    }

    /// Physics step \[s\].
    #[getter]
    fn physics_dt(&self) -> f64 {
        self.options.config.physics_dt
    }

    /// Physics steps between control updates (the control period, rounded as rapier does).
    #[getter]
    fn control_period_steps(&self) -> u64 {
        ((1.0 / self.options.config.control_rate) / self.options.config.physics_dt)
            .round()
            .max(1.0) as u64
    }

    /// Metrics ignore the first `settle_time` seconds \[s\].
    #[getter]
    fn settle_time(&self) -> f64 {
        self.options.settle_time
    }

    /// The scenario's desired CoG attitude {W}R_{CoG}, shape (3, 3).
    #[getter]
    fn attitude(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        mat3_array(py, &self.scenario.attitude())
    }

    /// The CoG setpoint (world) \[m\], shape (3,): the CoG of the initial state.
    #[getter]
    fn cog_setpoint(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        array1(py, self.cog.as_slice())
    }

    /// The initial state (the robot at rest at the hover allocation of DRAGON (45)):
    /// `root_position` \[m\] (3,), `root_attitude` {W}R_{L_1} (3, 3), `q` (6,), `phi`, `theta`
    /// (4,) \[rad\], `lambda` (4,) \[N\].
    #[getter]
    fn initial_state(&self, py: Python<'_>) -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        let s = &self.initial;
        d.set_item("root_position", array1(py, s.root_position.as_slice()))?;
        d.set_item(
            "root_attitude",
            mat3_array(py, s.root_attitude.to_rotation_matrix().matrix()),
        )?;
        d.set_item("q", array1(py, &joints_vec(&s.q)))?;
        d.set_item("phi", array1(py, &s.phi))?;
        d.set_item("theta", array1(py, &s.theta))?;
        d.set_item("lambda", array1(py, &s.lambda))?;
        Ok(d.unbind())
    }

    /// The push of the `disturbance` scenario, None for the others: `link` (0 = root link),
    /// `force` (world) \[N\] (3,), `start`, `duration` \[s\], `point` (where it acts, in the
    /// link's frame \[m\], (3,): the link's end, `joint.pitch_origin`).
    #[getter]
    fn push(&self, py: Python<'_>) -> PyResult<Option<Py<PyDict>>> {
        if self.scenario != Scenario::Disturbance {
            return Ok(None);
        }
        let p = DISTURBANCE_PUSH;
        let d = PyDict::new(py);
        d.set_item("link", p.link)?;
        d.set_item("force", array1(py, p.force.as_slice()))?;
        d.set_item("start", p.start)?;
        d.set_item("duration", p.duration)?;
        d.set_item(
            "point",
            array1(py, &self.model.params().links[p.link].joint.pitch_origin),
        )?;
        Ok(Some(d.unbind()))
    }

    /// Joint servo `(stiffness [N m/rad], damping [N m s/rad])` and its torque limit per joint
    /// \[N m\], shape (6,) (joint order).
    #[getter]
    fn joint_servo(&self, py: Python<'_>) -> (f64, f64, Py<PyArray1<f64>>) {
        let s = &self.options.config.joint_servo;
        let mut limits = [0.0; 2 * (N - 1)];
        for (i, l) in self.model.params().links.iter().take(N - 1).enumerate() {
            limits[2 * i] = l.joint.max_torque;
            limits[2 * i + 1] = l.joint.max_torque;
        }
        (s.stiffness, s.damping, array1(py, &limits))
    }

    /// Divergence bounds `(max_distance [m], max_angular_rate [rad/s])` (rapier's: the root's
    /// distance from its start, `|ω_root| + Σ|q̇|` over joints and gimbals).
    #[getter]
    fn divergence(&self) -> (f64, f64) {
        let d = &self.options.config.divergence;
        (d.max_distance, d.max_angular_rate)
    }

    /// The robot as MuJoCo MJCF with this scenario's settings: time step = the physics step,
    /// the gimbal roll servo gains, the joint servo (see `aerolink dragon export`).
    #[pyo3(signature = (name="robot"))]
    fn mjcf(&self, name: &str) -> PyResult<String> {
        let c = &self.options.config;
        let options = MjcfOptions {
            timestep: c.physics_dt,
            servo: ServoParams {
                kp: c.gimbal_servo.roll_kp,
                kd: c.gimbal_servo.roll_kd,
                ..ServoParams::default()
            },
            joint_kp: c.joint_servo.stiffness,
            joint_kd: c.joint_servo.damping,
            start_height: self.initial.root_position.z,
        };
        to_mjcf(self.model.params(), name, &options)
            .map_err(|e| PyValueError::new_err(format!("mjcf: {e}")))
    }

    /// The scenario's joint targets at `time` \[s\], shape (6,) (the transformation of Fig. 12
    /// for `transform`, the start pose otherwise).
    fn joint_targets(&self, py: Python<'_>, time: f64) -> PyResult<Py<PyArray1<f64>>> {
        let q = self.trajectory.at(scalar(time, "time")?);
        Ok(array1(py, &joints_vec(&q)))
    }

    /// Records the true root state at `time` \[s\] for the sensors' latency buffer (once per
    /// physics step, in order, and once at t = 0): `root_position` of the `{L_1}` origin
    /// \[m\], `root_attitude` {W}R_{L_1} (3, 3), `root_velocity` of the `{L_1}` origin [m/s] and
    /// `root_angular_velocity` [rad/s], both in the world frame.
    fn record(
        &mut self,
        time: f64,
        root_position: &Bound<'_, PyAny>,
        root_attitude: &Bound<'_, PyAny>,
        root_velocity: &Bound<'_, PyAny>,
        root_angular_velocity: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let r = rotation_of(root_attitude, "root_attitude")?;
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::from(fixed::<3>(root_position, "root_position")?)),
            UnitQuaternion::from_matrix(&r),
        );
        self.sensors.record(RootSample {
            time: scalar(time, "time")?,
            pose,
            velocity: Vector3::from(fixed::<3>(root_velocity, "root_velocity")?),
            angular_velocity: Vector3::from(fixed::<3>(
                root_angular_velocity,
                "root_angular_velocity",
            )?),
        });
        Ok(())
    }

    /// Reads every sensor at `time` \[s\] with the true encoder angles `q` (6,), `phi`, `theta`
    /// (4,) \[rad\] (draws noise: one call per control update, as the rapier loop does). Returns
    /// what the controller sees, the arguments of `dragon.FlightController.step`:
    /// `root_position`, `root_velocity` (motion capture, world), `root_attitude` (3, 3),
    /// `root_angular_velocity` (gyro, `{L_1}` axes), `q`, `phi`, `theta` (quantised).
    fn read(
        &mut self,
        py: Python<'_>,
        time: f64,
        q: &Bound<'_, PyAny>,
        phi: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyDict>> {
        let zeros = JointAngles::<N>::default();
        let js = JointState {
            q: joints_of(q, "q")?,
            q_rate: zeros,
            phi: fixed::<N>(phi, "phi")?,
            phi_rate: [0.0; N],
            theta: fixed::<N>(theta, "theta")?,
            theta_rate: [0.0; N],
        };
        let e = self
            .sensors
            .read(scalar(time, "time")?, &js)
            .robot_estimate();
        let d = PyDict::new(py);
        d.set_item("root_position", array1(py, e.root_position.as_slice()))?;
        d.set_item("root_velocity", array1(py, e.root_velocity.as_slice()))?;
        d.set_item("root_attitude", mat3_array(py, &e.root_attitude))?;
        d.set_item(
            "root_angular_velocity",
            array1(py, e.root_angular_velocity.as_slice()),
        )?;
        d.set_item("q", array1(py, &joints_vec(&e.q)))?;
        d.set_item("phi", array1(py, &e.phi))?;
        d.set_item("theta", array1(py, &e.theta))?;
        Ok(d.unbind())
    }

    /// Holds a new command (a controller update): thrusts `lambda_` \[N\], gimbal targets `phi`,
    /// `theta` (4,) and joint targets `q` (6,) \[rad\]; `thrust_gap` \[N\] and
    /// `large_thrust_engaged` of the controller's step feed the Alg. 1 metrics. A non-finite
    /// value raises `ValueError` (rapier's run ends such a command as a controller failure).
    #[pyo3(signature = (lambda_, phi, theta, q, thrust_gap=0.0, large_thrust_engaged=false))]
    fn set_command(
        &mut self,
        lambda_: &Bound<'_, PyAny>,
        phi: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        thrust_gap: f64,
        large_thrust_engaged: bool,
    ) -> PyResult<()> {
        let command = ActuatorCommand {
            joints: joints_of(q, "q")?,
            lambda: fixed::<N>(lambda_, "lambda_")?,
            phi: fixed::<N>(phi, "phi")?,
            theta: fixed::<N>(theta, "theta")?,
        };
        self.thrust.sample(
            &command.lambda,
            scalar(thrust_gap, "thrust_gap")?,
            large_thrust_engaged,
        );
        self.command = command;
        Ok(())
    }

    /// Advances the actuators over the physics step that starts at `time` \[s\] with the held
    /// command and the true joint state at that instant (`q`, `q_rate` (6,), `phi`, `phi_rate`,
    /// `theta`, `theta_rate` (4,) [rad, rad/s]). Returns `(thrust (4,) [N], roll_torque (4,),
    /// pitch_torque (4,) [N m], joint_position (6,) [rad], joint_velocity (6,) [rad/s],
    /// push (4, 3) [N])`: the thrust each rotor gives in this step (eq. 11–12), the gimbal
    /// servo torques of eq. 13–14 (on the gimbal body, reaction on its parent), the joint
    /// servos' reference, and the external force on the end of each link (world).
    #[allow(clippy::too_many_arguments)] // reason: the joint state's six arrays
    #[allow(clippy::type_complexity)] // reason: the tuple Python unpacks
    fn actuate(
        &mut self,
        py: Python<'_>,
        time: f64,
        q: &Bound<'_, PyAny>,
        q_rate: &Bound<'_, PyAny>,
        phi: &Bound<'_, PyAny>,
        phi_rate: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        theta_rate: &Bound<'_, PyAny>,
    ) -> PyResult<(
        Py<PyArray1<f64>>,
        Py<PyArray1<f64>>,
        Py<PyArray1<f64>>,
        Py<PyArray1<f64>>,
        Py<PyArray1<f64>>,
        Py<PyArray2<f64>>,
    )> {
        let time = scalar(time, "time")?;
        let js = JointState {
            q: joints_of(q, "q")?,
            q_rate: joints_of(q_rate, "q_rate")?,
            phi: fixed::<N>(phi, "phi")?,
            phi_rate: fixed::<N>(phi_rate, "phi_rate")?,
            theta: fixed::<N>(theta, "theta")?,
            theta_rate: fixed::<N>(theta_rate, "theta_rate")?,
        };
        let act = self
            .actuators
            .actuate(
                self.model.params(),
                &self.options.config,
                &self.command,
                &js,
            )
            .map_err(runtime)?;
        let mut position = [0.0; 2 * (N - 1)];
        let mut velocity = [0.0; 2 * (N - 1)];
        for (i, r) in act.joint_reference.iter().take(N - 1).enumerate() {
            for (k, axis) in r.iter().enumerate() {
                position[2 * i + k] = axis.position;
                velocity[2 * i + k] = axis.velocity;
            }
        }
        let mut push = [[0.0; 3]; N];
        if self.scenario == Scenario::Disturbance {
            let p = DISTURBANCE_PUSH;
            if time >= p.start && time < p.start + p.duration {
                push[p.link] = [p.force.x, p.force.y, p.force.z];
            }
        }
        Ok((
            array1(py, &act.thrust),
            array1(py, &act.roll_torque),
            array1(py, &act.pitch_torque),
            array1(py, &position),
            array1(py, &velocity),
            array2_rows(py, &push, 3),
        ))
    }

    /// Samples the flight metrics after physics step number `steps` (1 for the first) with the
    /// true state then: system `cog` (world) \[m\], `root_attitude` {W}R_{L_1} (3, 3),
    /// `root_angular_velocity` (world) [rad/s], gimbal roll rates `phi_rate` (4,) [rad/s]
    /// (the thrusts are the actuators' own).
    fn sample(
        &mut self,
        steps: u64,
        cog: &Bound<'_, PyAny>,
        root_attitude: &Bound<'_, PyAny>,
        root_angular_velocity: &Bound<'_, PyAny>,
        phi_rate: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let dt = self.options.config.physics_dt;
        let phi_rate = fixed::<N>(phi_rate, "phi_rate")?;
        let limits = self.model.thrust_limits();
        self.metrics.sample(&MetricsSample {
            time: steps as f64 * dt,
            steps,
            physics_dt: dt,
            cog: Vector3::from(fixed::<3>(cog, "cog")?),
            root_attitude: rotation_of(root_attitude, "root_attitude")?,
            root_angular_velocity: Vector3::from(fixed::<3>(
                root_angular_velocity,
                "root_angular_velocity",
            )?),
            phi_rate: &phi_rate,
            thrust: self.actuators.thrust(),
            thrust_limits: &limits,
            thrust_cap: self.actuators.thrust_cap(),
        });
        Ok(())
    }

    /// The run's summary, the keys of `sim.run(...).metrics` (`aerolink sim --json`), for a run
    /// that ended with `outcome` (`completed`, `interrupted`, `diverged: …` or
    /// `controller failed: …`) at simulated time `end_time` after `wall_time` \[s\].
    fn summary(
        &self,
        py: Python<'_>,
        outcome: &str,
        end_time: f64,
        wall_time: f64,
    ) -> PyResult<Py<PyDict>> {
        let outcome = if outcome == "completed" {
            RunOutcome::Completed
        } else if outcome == "interrupted" {
            RunOutcome::Interrupted
        } else if let Some(what) = outcome.strip_prefix("diverged: ") {
            RunOutcome::Diverged { what: what.into() }
        } else if let Some(message) = outcome.strip_prefix("controller failed: ") {
            RunOutcome::ControllerFailed {
                message: message.into(),
            }
        } else {
            return Err(PyValueError::new_err(format!(
                "outcome: expected \"completed\", \"interrupted\", \"diverged: …\" or \"controller failed: …\", got {outcome:?}"
            )));
        };
        let s = scenario_summary(
            self.scenario,
            self.options.method,
            &self.metrics,
            &self.thrust,
            &outcome,
            scalar(end_time, "end_time")?,
            scalar(wall_time, "wall_time")?,
        );
        crate::sim::json_dict(py, s.to_json().to_string())
    }
}

/// The rapier side of the open-loop cross-check: the robot at rest at the hover allocation of
/// `scenario`'s start (`"hover"`: level; `"vertical-rhombus"`: the Fig. 6(c) attitude), its
/// thrusts, gimbal and joint targets held (no controller) for `duration` \[s\] with the
/// simulator's actuator models. Returns a dict: `drift` (root position change \[m\], (3,)),
/// `tilt` (root attitude change \[rad\]), `q` (joint angles at the end \[rad\], (6,)), `steps`,
/// `steps_per_second` (wall clock), `outcome`.
#[pyfunction]
#[pyo3(signature = (scenario="hover", duration=0.5))]
pub fn open_loop_hover(py: Python<'_>, scenario: &str, duration: f64) -> PyResult<Py<PyDict>> {
    let (scenario, options) = scenario_options(
        scenario,
        "proposed",
        Some(duration),
        0,
        None,
        None,
        None,
        false,
    )?;
    let model = dragon_quad().map_err(runtime)?;
    let (start, _) = scenario.joints();
    let q0 = JointAngles::<N>::from_slice(&start).map_err(runtime)?;
    let initial = hover_initial_state(
        &model,
        q0,
        &scenario.attitude(),
        Vector3::new(0.0, 0.0, 1.0),
    )
    .map_err(runtime)?;
    let mut hold = HoldController {
        command: ActuatorCommand {
            joints: initial.q,
            lambda: initial.lambda,
            phi: initial.phi,
            theta: initial.theta,
        },
    };
    let (report, start_pose, end_pose, q_end, wall) = py
        .detach(|| -> Result<_, aerolink_sim::SimError> {
            let mut sim = Simulation::with_initial_state(model, options.config, &initial)?;
            let start_pose = sim.root_pose();
            let t0 = Instant::now();
            let report = sim.run(duration, &mut hold, &mut [])?;
            let wall = t0.elapsed().as_secs_f64();
            Ok((
                report,
                start_pose,
                sim.root_pose(),
                sim.joint_state().q,
                wall,
            ))
        })
        .map_err(|e| PyRuntimeError::new_err(format!("simulation failed: {e}")))?;
    let d = PyDict::new(py);
    let drift = end_pose.translation.vector - start_pose.translation.vector;
    d.set_item("drift", array1(py, drift.as_slice()))?;
    d.set_item("tilt", end_pose.rotation.angle_to(&start_pose.rotation))?;
    d.set_item("q", array1(py, &joints_vec(&q_end)))?;
    d.set_item("steps", report.steps)?;
    d.set_item(
        "steps_per_second",
        if wall > 0.0 {
            report.steps as f64 / wall
        } else {
            f64::INFINITY
        },
    )?;
    d.set_item("outcome", report.outcome.to_string())?;
    Ok(d.unbind())
}

/// Adds the rig and the open-loop run to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ScenarioRig>()?;
    m.add_function(wrap_pyfunction!(open_loop_hover, m)?)?;
    Ok(())
}
