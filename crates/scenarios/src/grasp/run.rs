//! The grasp scenario's hooks on the one loop: the hand that brings and releases the object, metrics from the true state, log channels.

use super::*;

pub(super) fn yaw3(v: &SVector<f64, J>) -> [f64; 3] {
    [v[1], v[3], v[5]]
}

/// Where the balls will be when both touch the object: closes q1, q3 yaw symmetrically until
/// the ball centres are `width + 2 r` apart, with the CoG at `position` and attitude `attitude`;
/// the object's centre sits `grasp_height` below the midpoint of the sponges
/// ([`GraspScenario::grasp_height`]).
pub(super) fn handover_pose(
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
pub(super) fn hand_give_way(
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

pub(super) fn extra_channels(logger: &mut McapLogger) -> Result<(), ScenarioError> {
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

/// The grasp scenario's hooks on the one loop: the hand that brings and releases the object,
/// the wrench observer and Alg. 2, the grasp controller, metrics and log channels.
pub(super) struct GraspRun<'a> {
    pub(super) model: RobotModel<N>,
    pub(super) scenario: GraspScenario,
    pub(super) options: &'a GraspOptions,
    pub(super) controller: GraspController,
    pub(super) object_observer: ObjectObserver,
    pub(super) ee: EndEffectors,
    pub(super) metrics: GraspMetrics,
    pub(super) object: Option<ObjectHandle>,
    /// When the hand starts to give way \[s\].
    pub(super) handover_start: Option<f64>,
    /// Where the hand held the object at the contact.
    pub(super) hand_anchor: Option<Isometry3<f64>>,
    pub(super) hand: Hand,
    pub(super) logger: Option<&'a mut McapLogger>,
}

impl GraspRun<'_> {
    /// The hand puts the object where the balls will touch it, seen from the robot's present
    /// CoG pose (true state: the person sees the robot), and follows the robot until the
    /// contact.
    pub(super) fn hand_over(&mut self, sim: &mut Simulation<N>) -> Result<(), ScenarioError> {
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
                self.options.object_mass_of(self.scenario),
                &pose,
                &self.options.contact,
                Some(self.hand),
            ));
        }
        Ok(())
    }

    pub(super) fn log_control(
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
pub(super) struct ContactLog {
    pub(super) time: f64,
    pub(super) force_1: [f64; 3],
    pub(super) force_2: [f64; 3],
    pub(super) joint_torque: [[f64; 2]; N],
    pub(super) phase: String,
}

/// A `/grasp/wrench_estimate` log message.
#[derive(Serialize)]
pub(super) struct WrenchEstimateLog {
    pub(super) time: f64,
    pub(super) wrench: [f64; 6],
    pub(super) mass_estimate: f64,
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
pub(super) struct GraspMetrics {
    /// Last time ‖e_R‖ ≥ 0.05 rad after the release, before the manoeuvres.
    pub(super) last_unrecovered: Option<f64>,
    /// First time ‖e_R‖ ≥ 0.05 rad after the release, before the manoeuvres.
    pub(super) first_unrecovered: Option<f64>,
    /// When `max_attitude_error` occurred.
    pub(super) max_attitude_error_at: Option<f64>,
    /// First time the mass estimate reached 90 % of the true mass.
    pub(super) mass_rise_time: Option<f64>,
    pub(super) max_attitude_error: f64,
    pub(super) max_position_error: f64,
    pub(super) torque_sum: [f64; 3],
    pub(super) force_sum: [f64; 2],
    pub(super) hold_samples: u64,
    pub(super) lost_contact_samples: u64,
    pub(super) object_reference: Option<Vector3<f64>>,
    pub(super) max_drift: f64,
    pub(super) final_errors: (f64, f64),
}

/// The sponges take the weight within this time after the release \[s\] (slip and hold metrics
/// start then): under the load step the object first sinks a few centimetres into rapier's
/// soft contacts (and the friction creeps), then comes back up within about 1.5 s.
pub(super) const SAG_SETTLE: f64 = 1.5;

/// An object that moves more than this relative to the grasp centre has slipped \[m\].
pub(super) const SLIP_DISTANCE: f64 = 0.03;

/// Recovery bound on ‖e_R‖ \[rad\] (the acceptance).
pub(super) const RECOVERED_ATTITUDE: f64 = 0.05;

impl GraspMetrics {
    pub(super) fn on_control(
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
                if e_rot > self.max_attitude_error {
                    self.max_attitude_error = e_rot;
                    self.max_attitude_error_at = Some(time);
                }
                self.max_position_error = self.max_position_error.max(e_pos);
                if e_rot >= RECOVERED_ATTITUDE {
                    self.last_unrecovered = Some(time);
                    self.first_unrecovered.get_or_insert(time);
                }
            }
            if self.mass_rise_time.is_none()
                && controller.mass_estimate >= 0.9 * sim.world().object_mass(object)
            {
                self.mass_rise_time = Some(time);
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

    pub(super) fn on_step(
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

    pub(super) fn recovery_time(&self, controller: &GraspController) -> f64 {
        match (controller.release_time, self.last_unrecovered) {
            (Some(t_r), Some(t)) => t - t_r,
            _ => 0.0,
        }
    }

    /// First time ‖e_R‖ ≥ 0.05 rad, from the start of the hand-over \[s\].
    pub(super) fn onset(&self, controller: &GraspController) -> Option<f64> {
        controller
            .release_time
            .zip(self.first_unrecovered)
            .map(|(t_r, t)| t - t_r)
    }

    /// When the largest ‖e_R‖ occurred, from the start of the hand-over \[s\] (0 if none).
    pub(super) fn peak_time(&self, controller: &GraspController) -> f64 {
        match (controller.release_time, self.max_attitude_error_at) {
            (Some(t_r), Some(t)) => t - t_r,
            _ => 0.0,
        }
    }

    pub(super) fn slipped(&self) -> bool {
        self.max_drift > SLIP_DISTANCE
            || self.hold_samples == 0
            || self.lost_contact_samples * 10 > self.hold_samples
    }
}
