//! The plate scenario's hooks on the one loop: the wrench observer, the controller, metrics from the true state, log channels.

use super::*;

/// Metrics from the true state.
#[derive(Debug, Clone, Default)]
pub(super) struct PlateMetrics {
    pub(super) max_orientation_error: f64,
    pub(super) max_tilt: f64,
    pub(super) max_attitude_error: f64,
    pub(super) min_height: f64,
    pub(super) torque_sum: [f64; 3],
    pub(super) torque_samples: u64,
    pub(super) push_sum: f64,
    pub(super) support_sum: f64,
    pub(super) sliding_samples: u64,
    pub(super) manip_samples: u64,
    pub(super) lost_samples: u64,
    /// The sponge has touched the plate.
    pub(super) touched: bool,
}

pub(super) fn extra_channels(logger: &mut McapLogger) -> Result<(), ScenarioError> {
    logger.add_json_channel(
        "/plate/contact",
        "aerolink.PlateContact",
        "Normal force of the plate on the sponge and of the rails on the plate (world, N), plate pose (x, y, z m, yaw rad), servo torques (N m), phase",
        &["time", "force_end_effector", "force_support", "plate_position", "plate_yaw", "joint_torque", "phase"],
    )?;
    logger.add_json_channel(
        "/plate/wrench_estimate",
        "aerolink.PlateWrench",
        "Momentum observer ŵ_ex (eq. 104: {W}f N, {CoG}τ N m) and the feed-forward of eq. 177 ({W}f_ee N)",
        &["time", "wrench", "feedforward_force"],
    )?;
    logger.add_json_channel(
        "/plate/plan",
        "aerolink.PlatePlan",
        "Eq. 169-172: Δr (m), e_r (m), e_ψ (rad), end-effector goal and measured position (world, m), planner status",
        &["time", "delta", "position_error", "angle_error", "ee_goal", "ee_measured", "planner"],
    )?;
    Ok(())
}

/// Plate speed above which it counts as sliding (for the mean forces) \[m/s\].
pub(super) const SLIDING_SPEED: f64 = 0.02;

/// The plate scenario's hooks on the one loop: the wrench observer, the plate controller
/// (DRAGON (169)–(177) with the planner), metrics and log channels.
pub(super) struct PlateRun<'a> {
    pub(super) controller: PlateController,
    pub(super) probe: WrenchObserverProbe<N>,
    pub(super) balls: EndEffectors,
    pub(super) plate: ObjectHandle,
    pub(super) rails: Vec<SupportHandle>,
    pub(super) metrics: PlateMetrics,
    pub(super) logger: Option<&'a mut McapLogger>,
}

/// A `/plate/contact` log message.
#[derive(Serialize)]
pub(super) struct PlateContactLog {
    pub(super) time: f64,
    pub(super) force_end_effector: [f64; 3],
    pub(super) force_support: [f64; 3],
    pub(super) plate_position: [f64; 3],
    pub(super) plate_yaw: f64,
    pub(super) joint_torque: [[f64; 2]; N],
    pub(super) phase: String,
}

/// A `/plate/wrench_estimate` log message.
#[derive(Serialize)]
pub(super) struct PlateWrenchLog {
    pub(super) time: f64,
    pub(super) wrench: [f64; 6],
    pub(super) feedforward_force: [f64; 3],
}

/// A `/plate/plan` log message.
#[derive(Serialize)]
pub(super) struct PlatePlanLog<'s> {
    pub(super) time: f64,
    pub(super) delta: [f64; 3],
    pub(super) position_error: f64,
    pub(super) angle_error: f64,
    pub(super) ee_goal: [f64; 3],
    pub(super) ee_measured: [f64; 3],
    pub(super) planner: &'s str,
}

impl PlateRun<'_> {
    pub(super) fn log_control(
        &mut self,
        sim: &Simulation<N>,
        readings: &SensorReadings<N>,
        output: &ControllerOutput<N>,
        object: &ObjectPose,
    ) -> Result<(), ScenarioError> {
        let Some(l) = self.logger.as_deref_mut() else {
            return Ok(());
        };
        let time = sim.time();
        l.on_control(sim, readings, output)?;
        let [_, f_ee] = sim.world().contact_forces(&self.balls, &self.plate);
        let f_support: Vector3<f64> = self
            .rails
            .iter()
            .map(|r| sim.world().support_force(r, &self.plate))
            .sum();
        let c = &self.controller;
        l.write_json(
            "/plate/contact",
            time,
            &PlateContactLog {
                time,
                force_end_effector: f_ee.into(),
                force_support: f_support.into(),
                plate_position: object.position.into(),
                plate_yaw: object.yaw,
                joint_torque: sim.joint_servo_torques(),
                phase: format!("{:?}", c.phase),
            },
        )?;
        let wrench: [f64; 6] = self.probe.estimate().into();
        l.write_json(
            "/plate/wrench_estimate",
            time,
            &PlateWrenchLog {
                time,
                wrench,
                feedforward_force: c.force_feedforward.into(),
            },
        )?;
        let (delta, e_r, e_psi) = c.last_step.unwrap_or((Vector3::zeros(), 0.0, 0.0));
        l.write_json(
            "/plate/plan",
            time,
            &PlatePlanLog {
                time,
                delta: delta.into(),
                position_error: e_r,
                angle_error: e_psi,
                ee_goal: c.ee_goal.into(),
                ee_measured: c.ee_measured.into(),
                planner: &c.last_planner_status,
            },
        )?;
        Ok(())
    }
}

impl RunHooks<Simulation<N>> for PlateRun<'_> {
    type Error = ScenarioError;

    fn control(&mut self, sim: &mut Simulation<N>) -> Result<Control, ScenarioError> {
        let time = sim.time();
        let readings = sim.read_sensors();
        let placeholder = ControllerOutput {
            command: *sim.command(),
            diagnostics: ControlDiagnostics::default(),
        };
        self.probe.on_control(sim, &readings, &placeholder)?;
        let object = plate_pose(&sim.world().object_pose(&self.plate));
        let output = match checked_output(self.controller.update(time, &readings, &object)) {
            Ok(o) => o,
            Err(failed) => return Ok(Control::Stop(failed)),
        };
        sim.set_command(output.command);
        on_control_metrics(
            &mut self.metrics,
            sim,
            &self.controller,
            &self.balls,
            &self.plate,
            &self.rails,
        )?;
        self.log_control(sim, &readings, &output, &object)?;
        Ok(Control::Applied)
    }

    fn after_step(&mut self, sim: &mut Simulation<N>) -> Result<(), ScenarioError> {
        self.probe.on_step(sim)?;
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

pub(super) fn on_control_metrics(
    m: &mut PlateMetrics,
    sim: &Simulation<N>,
    controller: &PlateController,
    balls: &EndEffectors,
    plate: &ObjectHandle,
    rails: &[SupportHandle],
) -> Result<(), ScenarioError> {
    let world = sim.world();
    let pose = world.object_pose(plate);
    let object = plate_pose(&pose);
    let e_psi = wrap_angle(object.yaw - controller.geometry.goal.yaw).abs();
    m.max_orientation_error = m.max_orientation_error.max(e_psi);
    let up = pose.rotation * Vector3::z();
    m.max_tilt = m.max_tilt.max(up.z.clamp(-1.0, 1.0).acos());
    m.min_height = m.min_height.min(pose.translation.vector.z);
    if controller.phase == Phase::Hover {
        return Ok(());
    }
    let js = sim.joint_state();
    let kin = sim
        .model()
        .kinematics(&within_limits(sim.model(), js.q), &js.phi, &js.theta)?;
    let r = sim.root_pose().rotation.to_rotation_matrix().into_inner() * kin.cog_rotation_in_root;
    let sp = controller.inner.setpoint();
    m.max_attitude_error = m
        .max_attitude_error
        .max(attitude_error(&r, &sp.attitude).norm());
    let tau = sim.joint_servo_torques();
    for (s, t) in m.torque_sum.iter_mut().zip(tau.iter()) {
        *s += t[1].abs();
    }
    m.torque_samples += 1;
    let [_, f_ee] = world.contact_forces(balls, plate);
    if f_ee.norm() >= CONTACT_FORCE_MIN {
        m.touched = true;
    }
    if controller.phase == Phase::Manipulating && m.touched {
        m.manip_samples += 1;
        if f_ee.norm() < CONTACT_FORCE_MIN {
            m.lost_samples += 1;
        }
    }
    let v = world.object_velocity(plate);
    if v.xy().norm() > SLIDING_SPEED {
        m.sliding_samples += 1;
        m.push_sum += f_ee.norm();
        m.support_sum += rails
            .iter()
            .map(|r| world.support_force(r, plate))
            .sum::<Vector3<f64>>()
            .norm();
    }
    Ok(())
}
