//! The simulation loop: physics at `physics_dt`, the controller at `control_rate` with a
//! zero-order hold, actuators and sensors in between, observers (logs, metrics) on the side.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use aerolink_core::multilink::{JointAngles, RobotModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::actuator_bank::ActuatorBank;
use crate::config::SimConfig;
use crate::controller::{ActuatorCommand, ControllerOutput, FlightController};
use crate::faults::{Fault, FaultSchedule, FaultState};
use crate::run::{run_loop, Control, Plant, RunHooks, RunOutcome, RunReport};
use crate::sensors::{RootSample, SensorModel, SensorReadings};
use crate::world::{Actuation, JointState, Momentum, RobotWorld, WorldSettings};
use crate::SimError;

/// Initial state of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState<const N: usize> {
    /// Position of the `{L_1}` origin, world \[m\], default `[0, 0, 1]`.
    pub root_position: Vector3<f64>,
    /// Attitude `{W}R_{L_1}`, default identity.
    pub root_attitude: UnitQuaternion<f64>,
    /// Joint angles q \[rad\], default all zero (a straight line).
    pub q: JointAngles<N>,
    /// Gimbal roll angles φ \[rad\], default 0.
    pub phi: [f64; N],
    /// Gimbal pitch angles θ \[rad\], default 0.
    pub theta: [f64; N],
    /// Thrust the rotors already produce, and the initial command \[N\], default 0.
    pub lambda: [f64; N],
    /// Velocity of the root body's CoG, world [m/s], default 0.
    pub root_velocity: Vector3<f64>,
    /// Angular velocity of the whole robot, world [rad/s], default 0.
    pub root_angular_velocity: Vector3<f64>,
}

impl<const N: usize> Default for InitialState<N> {
    fn default() -> Self {
        Self {
            root_position: Vector3::new(0.0, 0.0, 1.0),
            root_attitude: UnitQuaternion::identity(),
            q: JointAngles::default(),
            phi: [0.0; N],
            theta: [0.0; N],
            lambda: [0.0; N],
            root_velocity: Vector3::zeros(),
            root_angular_velocity: Vector3::zeros(),
        }
    }
}

/// An external force pulse on the end of a link (the `disturbance` scenario).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalPush {
    /// Link index (0 = root link).
    pub link: usize,
    /// Force in the world frame \[N\].
    pub force: Vector3<f64>,
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\].
    pub duration: f64,
}

/// A controller's result as the command to apply, or the outcome that ends the run: the
/// controller's error, or a command that is not finite (no NaN reaches an actuator).
pub fn checked_output<const N: usize, E: std::fmt::Display>(
    result: Result<ControllerOutput<N>, E>,
) -> Result<ControllerOutput<N>, RunOutcome> {
    match result {
        Ok(output) if output.command.is_finite() => Ok(output),
        Ok(_) => Err(RunOutcome::ControllerFailed {
            message: "non-finite command".into(),
        }),
        Err(e) => Err(RunOutcome::ControllerFailed {
            message: e.to_string(),
        }),
    }
}

/// Something that watches a run: a logger, a metrics collector. Every hook defaults to nothing.
/// An error from a hook stops the run and is returned by [`Simulation::run`].
pub trait SimObserver<const N: usize> {
    /// After each controller update (the readings it saw and what it returned).
    fn on_control(
        &mut self,
        _sim: &Simulation<N>,
        _sensors: &SensorReadings<N>,
        _output: &ControllerOutput<N>,
    ) -> Result<(), SimError> {
        Ok(())
    }

    /// After each physics step.
    fn on_step(&mut self, _sim: &Simulation<N>) -> Result<(), SimError> {
        Ok(())
    }

    /// Once at the end of the run, however it ended (finish files here).
    fn on_finish(&mut self, _sim: &Simulation<N>, _report: &RunReport) -> Result<(), SimError> {
        Ok(())
    }
}

/// Records the largest excursion of the CoG and of the root link from where the run started.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExcursionMetrics {
    start_cog: Option<Vector3<f64>>,
    start_root: Option<Vector3<f64>>,
    /// Largest distance of the CoG from its start \[m\].
    pub max_cog_excursion: f64,
    /// Largest distance of the `{L_1}` origin from its start \[m\].
    pub max_root_excursion: f64,
    /// Largest rotation of the root link from its start \[rad\].
    pub max_root_rotation: f64,
    start_attitude: Option<UnitQuaternion<f64>>,
}

impl<const N: usize> SimObserver<N> for ExcursionMetrics {
    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        let (cog, _) = sim.world().cog();
        let root = sim.world().root_pose();
        let c0 = *self.start_cog.get_or_insert(cog);
        let r0 = *self.start_root.get_or_insert(root.translation.vector);
        let a0 = *self.start_attitude.get_or_insert(root.rotation);
        self.max_cog_excursion = self.max_cog_excursion.max((cog - c0).norm());
        self.max_root_excursion = self
            .max_root_excursion
            .max((root.translation.vector - r0).norm());
        self.max_root_rotation = self.max_root_rotation.max(root.rotation.angle_to(&a0));
        Ok(())
    }
}

/// The simulated robot: world, actuators, sensors, clock.
pub struct Simulation<const N: usize> {
    model: RobotModel<N>,
    config: SimConfig,
    world: RobotWorld<N>,
    sensors: SensorModel<N>,
    time: f64,
    steps: u64,
    control_period_steps: u64,
    command: ActuatorCommand<N>,
    actuators: ActuatorBank<N>,
    actuation: Actuation<N>,
    push: Option<ExternalPush>,
    start_root: Vector3<f64>,
    stop_flag: Option<Arc<AtomicBool>>,
    last_output: Option<ControllerOutput<N>>,
    faults: Option<FaultState<N>>,
    fault_events: Vec<Fault>,
}

impl<const N: usize> Simulation<N> {
    /// A simulation of `model` from the default [`InitialState`].
    pub fn new(model: RobotModel<N>, config: SimConfig) -> Result<Self, SimError> {
        Self::with_initial_state(model, config, &InitialState::default())
    }

    /// A simulation of `model` from `initial`.
    pub fn with_initial_state(
        model: RobotModel<N>,
        config: SimConfig,
        initial: &InitialState<N>,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let root = Isometry3::from_parts(
            Translation3::from(initial.root_position),
            initial.root_attitude,
        );
        let gravity = if config.gravity_enabled {
            model.gravity()
        } else {
            0.0
        };
        let mut world = RobotWorld::new(
            &model,
            &root,
            &initial.q,
            &initial.phi,
            &initial.theta,
            &WorldSettings {
                dt: config.physics_dt,
                substeps: config.solver_substeps,
                gravity,
                fixed_root: config.fixed_root,
                friction_model: config.friction_model,
            },
        )?;
        if !config.fixed_root {
            world.set_root_velocity(&initial.root_velocity, &initial.root_angular_velocity);
        }
        let actuators = ActuatorBank::with_gimbals(
            model.params(),
            &config,
            &initial.lambda,
            &initial.q,
            &initial.phi,
            &initial.theta,
        )?;
        let control_period_steps = ((1.0 / config.control_rate) / config.physics_dt)
            .round()
            .max(1.0) as u64;
        let mut sim = Self {
            model,
            config,
            world,
            sensors: SensorModel::new(config.sensors, config.seed),
            time: 0.0,
            steps: 0,
            control_period_steps,
            command: ActuatorCommand {
                joints: initial.q,
                lambda: initial.lambda,
                phi: initial.phi,
                theta: initial.theta,
            },
            actuators,
            actuation: Actuation::default(),
            push: None,
            start_root: initial.root_position,
            stop_flag: None,
            last_output: None,
            faults: None,
            fault_events: Vec::new(),
        };
        sim.record_sample();
        Ok(sim)
    }

    fn record_sample(&mut self) {
        let pose = self.world.root_pose();
        let (velocity, angular_velocity) = self.world.root_twist();
        self.sensors.record(RootSample {
            time: self.time,
            pose,
            velocity,
            angular_velocity,
        });
    }

    /// A flag that stops [`Self::run`] when raised (a Ctrl-C handler sets it); the run then
    /// ends with [`RunOutcome::Interrupted`] after finishing every observer.
    pub fn set_stop_flag(&mut self, flag: Arc<AtomicBool>) {
        self.stop_flag = Some(flag);
    }

    /// The model.
    pub fn model(&self) -> &RobotModel<N> {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The physics world (true state accessors: poses, twist, CoG, momentum, joint state).
    pub fn world(&self) -> &RobotWorld<N> {
        &self.world
    }

    /// The physics world, mutable: for scenario set-up between steps (end-effectors, objects,
    /// a hand letting go); the robot's own bodies should not be touched.
    pub fn world_mut(&mut self) -> &mut RobotWorld<N> {
        &mut self.world
    }

    /// Torque each joint servo applies now, `[pitch_i, yaw_i]` [N m], from the servo model:
    /// `k_s (q_ref − q) + d_s (q̇_ref − q̇)` clamped to the servo's torque limit (what a
    /// current-based torque estimate reports).
    pub fn joint_servo_torques(&self) -> [[f64; 2]; N] {
        let js = self.world.joint_state();
        let limits = self.world.joint_torque_limits();
        let s = &self.config.joint_servo;
        let mut out = [[0.0; 2]; N];
        for (i, o) in out.iter_mut().enumerate().take(N.saturating_sub(1)) {
            let q = [
                (js.q.pitch[i], js.q_rate.pitch[i]),
                (js.q.yaw[i], js.q_rate.yaw[i]),
            ];
            for (k, (angle, rate)) in q.iter().enumerate() {
                let r = self.actuators.joint_reference()[i][k];
                let limit = limits.get(i).map_or(0.0, |l| l[k]);
                o[k] = (s.stiffness * (r.position - angle) + s.damping * (r.velocity - rate))
                    .clamp(-limit, limit);
            }
        }
        out
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Physics steps taken since the start.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The command currently held.
    pub fn command(&self) -> &ActuatorCommand<N> {
        &self.command
    }

    /// Sets the command held from now on (what a controller update does).
    pub fn set_command(&mut self, command: ActuatorCommand<N>) {
        self.command = command;
    }

    /// The thrust each rotor produces now (after the lag and the limits) \[N\].
    pub fn thrust(&self) -> &[f64; N] {
        self.actuators.thrust()
    }

    /// The faults' cap on each rotor's thrust now \[N\]: ∞ when healthy, 0 for a rotor that
    /// is out (`rotor-out`, `rotor-weak` with k = 0), k λ_max for a weak one.
    pub fn thrust_cap(&self) -> &[f64; N] {
        self.actuators.thrust_cap()
    }

    /// The last controller output (for loggers), if any.
    pub fn last_output(&self) -> Option<&ControllerOutput<N>> {
        self.last_output.as_ref()
    }

    /// Schedules the faults of a run ([`crate::faults`]; an empty schedule for none).
    pub fn set_faults(&mut self, schedule: FaultSchedule) {
        self.faults = (!schedule.is_empty()).then(|| FaultState::new(schedule));
    }

    /// The faults scheduled, if any.
    pub fn faults(&self) -> Option<&FaultSchedule> {
        self.faults.as_ref().map(|f| f.schedule())
    }

    /// The faults that have started so far, in the order they started.
    pub fn fault_events(&self) -> &[Fault] {
        &self.fault_events
    }

    /// Schedules an external force pulse (or none).
    pub fn set_push(&mut self, push: Option<ExternalPush>) {
        self.push = push;
    }

    /// The forces and torques applied in the last step.
    pub fn actuation(&self) -> &Actuation<N> {
        &self.actuation
    }

    /// True root pose `{W}T_{L_1}`.
    pub fn root_pose(&self) -> Isometry3<f64> {
        self.world.root_pose()
    }

    /// True root twist (velocity of the `{L_1}` origin, angular velocity; world) [m/s, rad/s].
    pub fn root_twist(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.world.root_twist()
    }

    /// True system CoG position and velocity, world [m, m/s].
    pub fn cog(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.world.cog()
    }

    /// True total momentum.
    pub fn momentum(&self) -> Momentum {
        self.world.momentum()
    }

    /// True joint and gimbal state.
    pub fn joint_state(&self) -> JointState<N> {
        self.world.joint_state()
    }

    /// Reads the sensors now (draws noise: each call advances the random stream).
    pub fn read_sensors(&mut self) -> SensorReadings<N> {
        let js = self.world.joint_state();
        self.sensors.read(self.time, &js)
    }

    /// One physics step with the held command: joint references advance at the speed limit,
    /// rotors follow eq. 12, gimbal servos apply eq. 13–14 ([`ActuatorBank::actuate`]), then
    /// rapier steps.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.config.physics_dt;
        let js = self.world.joint_state();
        let mut command = self.command;
        if let Some(state) = &mut self.faults {
            let params = self.model.params();
            let thrust_max =
                core::array::from_fn(|i| params.links.get(i).map_or(0.0, |l| l.gimbal.thrust_max));
            let (effects, started) = state.effects(self.time, &js.phi, &js.theta, &thrust_max);
            self.fault_events.extend(started);
            self.actuators.set_faults(effects.thrust_cap, effects.stuck);
            self.sensors.set_mocap_blocked(effects.mocap_blocked);
            if let Some((phi, theta)) =
                state.delayed_targets(self.time, &command.phi, &command.theta, effects.servo_delay)
            {
                command.phi = phi;
                command.theta = theta;
            }
        }
        let mut act = self
            .actuators
            .actuate(self.model.params(), &self.config, &command, &js)?;
        if let Some(push) = &self.push {
            if self.time >= push.start && self.time < push.start + push.duration {
                if let Some(f) = act.external_force.get_mut(push.link) {
                    *f = push.force;
                }
            }
        }
        self.world.step(&act, &self.config.joint_servo);
        self.actuation = act;
        self.steps += 1;
        self.time = self.steps as f64 * dt;
        self.record_sample();
        self.check_divergence()
    }

    /// Physics steps between control updates (the control rate's period, at least 1).
    pub fn control_period_steps(&self) -> u64 {
        self.control_period_steps
    }

    /// Physics steps that make up `duration` \[s\] (rounded, 0 for none).
    pub fn steps_for(&self, duration: f64) -> u64 {
        (duration / self.config.physics_dt).round().max(0.0) as u64
    }

    fn check_divergence(&self) -> Result<(), SimError> {
        let root = self.world.root_pose();
        let p = root.translation.vector;
        let what = if !p.iter().all(|v| v.is_finite())
            || !root.rotation.coords.iter().all(|v| v.is_finite())
        {
            Some("non-finite root pose".to_string())
        } else if (p - self.start_root).norm() > self.config.divergence.max_distance {
            Some(format!(
                "root link {:.1} m from its start (limit {} m)",
                (p - self.start_root).norm(),
                self.config.divergence.max_distance
            ))
        } else {
            let w = self.world.max_angular_rate();
            if !w.is_finite() || w > self.config.divergence.max_angular_rate {
                Some(format!(
                    "angular rate {w:.1} rad/s (limit {} rad/s)",
                    self.config.divergence.max_angular_rate
                ))
            } else {
                None
            }
        };
        match what {
            Some(what) => Err(SimError::Diverged {
                time: self.time,
                what,
            }),
            None => Ok(()),
        }
    }

    /// Runs for `duration` \[s\] of simulated time through the one loop ([`run_loop`]): the
    /// controller is called every control period (at t = 0 first) and its command held;
    /// observers see every control update and step and are finished at the end however the
    /// run ends (divergence, controller error, stop flag). Errors are only those of the
    /// observers (e.g. a log that cannot be written).
    pub fn run(
        &mut self,
        duration: f64,
        controller: &mut dyn FlightController<N>,
        observers: &mut [&mut dyn SimObserver<N>],
    ) -> Result<RunReport, SimError> {
        let steps = self.steps_for(duration);
        let stop = self.stop_flag.clone();
        let mut hooks = ControllerHooks {
            controller,
            observers,
        };
        run_loop(self, steps, &mut hooks, stop.as_deref())
    }
}

impl<const N: usize> Plant for Simulation<N> {
    fn time(&self) -> f64 {
        self.time
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn control_period_steps(&self) -> u64 {
        self.control_period_steps
    }

    fn step(&mut self) -> Result<(), SimError> {
        Simulation::step(self)
    }
}

/// Reads the sensors, runs `controller` and holds its command: the control hook of every
/// robot scenario. The controller's error or a non-finite command ends the run.
pub fn control_with<const N: usize>(
    sim: &mut Simulation<N>,
    controller: &mut dyn FlightController<N>,
) -> (SensorReadings<N>, Result<ControllerOutput<N>, RunOutcome>) {
    let readings = sim.read_sensors();
    let output = checked_output(controller.update(sim.time, &readings));
    if let Ok(o) = &output {
        sim.command = o.command;
        sim.last_output = Some(o.clone());
    }
    (readings, output)
}

/// The hooks of [`Simulation::run`]: a controller and observers.
struct ControllerHooks<'a, 'o, const N: usize> {
    controller: &'a mut dyn FlightController<N>,
    observers: &'a mut [&'o mut dyn SimObserver<N>],
}

impl<const N: usize> RunHooks<Simulation<N>> for ControllerHooks<'_, '_, N> {
    type Error = SimError;

    fn control(&mut self, sim: &mut Simulation<N>) -> Result<Control, SimError> {
        let (readings, output) = control_with(sim, self.controller);
        match output {
            Ok(output) => {
                for o in self.observers.iter_mut() {
                    o.on_control(sim, &readings, &output)?;
                }
                Ok(Control::Applied)
            }
            Err(failed) => Ok(Control::Stop(failed)),
        }
    }

    fn after_step(&mut self, sim: &mut Simulation<N>) -> Result<(), SimError> {
        for o in self.observers.iter_mut() {
            o.on_step(sim)?;
        }
        Ok(())
    }

    fn finish(&mut self, sim: &Simulation<N>, report: &RunReport) -> Result<(), SimError> {
        let mut first_error = None;
        for o in self.observers.iter_mut() {
            if let Err(e) = o.on_finish(sim, report) {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}
