//! The plate controller: end-effector feedback DRAGON (169)–(172), the whole-body planner DRAGON (173)–(176) and the reaction-force feed-forward DRAGON (177), on the core's flight controller.

use super::*;

/// Phase of the manipulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Phase {
    Hover,
    Manipulating,
    Done,
}

/// `q` clamped into the model's joint limits (encoder readings and QP solutions may pass a
/// limit by a rounding error).
pub(super) fn within_limits(model: &RobotModel<N>, mut q: JointAngles<N>) -> JointAngles<N> {
    for (k, link) in model.params().links.iter().enumerate().take(N - 1) {
        let [lo, hi] = link.joint.pitch_limits;
        q.pitch[k] = q.pitch[k].clamp(lo + 1e-9, hi - 1e-9);
        let [lo, hi] = link.joint.yaw_limits;
        q.yaw[k] = q.yaw[k].clamp(lo + 1e-9, hi - 1e-9);
    }
    q
}

/// The plate's yaw ψ_obj about world z and its centre \[m\].
pub(super) fn plate_pose(pose: &Isometry3<f64>) -> ObjectPose {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    ObjectPose {
        position: pose.translation.vector,
        yaw: m[(1, 0)].atan2(m[(0, 0)]),
    }
}

/// Static geometry of a run.
#[derive(Debug, Clone, Copy)]
pub(super) struct Geometry {
    pub(super) directions: ManipulationDirections,
    pub(super) goal: ObjectPose,
    /// End-effector height goal relative to the plate's centre \[m\].
    pub(super) contact_height: f64,
    /// ‖f_n‖ \[N\] (acts on the robot along −e_z in the bottom case).
    pub(super) normal_force: f64,
    /// f_fric of eq. 177 \[N\].
    pub(super) friction_force: f64,
}

/// The manipulation around the core's flight controller.
pub(super) struct PlateController {
    pub(super) model: RobotModel<N>,
    pub(super) options: PlateOptions,
    pub(super) geometry: Geometry,
    pub(super) ee: EndEffector,
    pub(super) inner: CoreFlightController<N>,
    pub(super) plan: RobotConfiguration<N>,
    pub(super) hover: PoseSetpoint,
    pub(super) phase: Phase,
    pub(super) done_time: Option<f64>,
    /// Last eq. 169–172 step, the end-effector goal and the force of eq. 177 (for logs).
    pub(super) last_step: Option<(Vector3<f64>, f64, f64)>,
    pub(super) ee_goal: Vector3<f64>,
    pub(super) ee_measured: Vector3<f64>,
    pub(super) force_feedforward: Vector3<f64>,
    pub(super) planner_failures: u64,
    pub(super) last_planner_status: String,
    /// Control updates so far.
    pub(super) updates: u64,
    /// The setpoint of the last planning iteration (held between iterations).
    pub(super) last_setpoint: PoseSetpoint,
}

impl PlateController {
    pub(super) fn feedforward_scale(&self, time: f64) -> (f64, f64) {
        if !self.options.feedforward {
            return (0.0, 0.0);
        }
        let up = ((time - START_TIME) / FEEDFORWARD_RAMP).clamp(0.0, 1.0);
        let friction = match self.done_time {
            Some(t) => up * (1.0 - (time - t) / FEEDFORWARD_RAMP).clamp(0.0, 1.0),
            None => up,
        };
        (friction, up)
    }

    pub(super) fn update(
        &mut self,
        time: f64,
        sensors: &aerolink_sim::sensors::SensorReadings<N>,
        object: &ObjectPose,
    ) -> Result<ControllerOutput<N>, ScenarioError> {
        let estimate = sensors.robot_estimate();
        let measured = RobotConfiguration {
            root_rotation: estimate.root_attitude,
            root_position: estimate.root_position,
            q: estimate.q,
        };
        let (r_ee, _) = end_effector_jacobian(&self.model, &measured, &self.ee)?;
        self.ee_measured = r_ee;
        if self.phase == Phase::Hover && time >= START_TIME {
            self.phase = Phase::Manipulating;
        }
        let mut setpoint = self.hover;
        let plan_now = self.updates.is_multiple_of(PLAN_EVERY);
        self.updates += 1;
        if self.phase != Phase::Hover && !plan_now {
            setpoint = self.last_setpoint;
        } else if self.phase != Phase::Hover {
            let step = end_effector_step(
                &self.options.feedback,
                &self.geometry.directions,
                &r_ee,
                object,
                &self.geometry.goal,
            )?;
            if self.phase == Phase::Manipulating && step.position_error <= GOAL_TOLERANCE {
                self.phase = Phase::Done;
                self.done_time = Some(time);
            }
            let delta = if self.phase == Phase::Done {
                Vector3::zeros()
            } else {
                step.delta
            };
            self.last_step = Some((delta, step.position_error, step.angle_error));
            let (friction_scale, normal_scale) = self.feedforward_scale(time);
            let normal = Vector3::new(0.0, 0.0, -self.geometry.normal_force * normal_scale);
            let f_ee = reaction_force(
                &step.delta,
                self.geometry.friction_force * friction_scale,
                &normal,
            )?;
            self.force_feedforward = f_ee;
            // Eq. 169 in the surface plane; the height stays at the contact.
            let mut goal = r_ee + delta;
            if self.phase == Phase::Done {
                goal = self.ee_goal;
            } else {
                goal.z = object.position.z + self.geometry.contact_height;
            }
            self.ee_goal = goal;
            let (planned_ee, _) = end_effector_jacobian(&self.model, &self.plan, &self.ee)?;
            match plan_step(
                &self.model,
                &self.options.planner,
                &self.plan,
                &self.ee,
                &(goal - planned_ee),
                &f_ee,
            ) {
                Ok(p) => {
                    self.plan = p.next;
                    // The QP meets the joint limits to its tolerance: clamp the last hair.
                    self.plan.q = within_limits(&self.model, self.plan.q);
                    self.last_planner_status = p.report.status.clone();
                }
                Err(e) => {
                    // Keep the last plan (a failed QP leaves ξ unchanged).
                    self.planner_failures += 1;
                    self.last_planner_status = e.to_string();
                }
            }
            let kin = self.model.kinematics(&self.plan.q, &[0.0; N], &[0.0; N])?;
            setpoint.position =
                kin.cog_position_in_world(&self.plan.root_position, &self.plan.root_rotation);
            setpoint.attitude = kin.cog_attitude_in_world(&self.plan.root_rotation);
            self.inner.set_joint_goal(time, self.plan.q);
            // Eq. 177 into eq. 25 / 29: the force acts at the end-effector (CoG frame).
            let kin_now = self.model.kinematics(
                &within_limits(&self.model, sensors.joints),
                &sensors.phi,
                &sensors.theta,
            )?;
            let state = estimate.cog_state(&kin_now);
            let p_world = r_ee - state.position;
            let p_cog = state.attitude.transpose() * p_world;
            let (f_world, tau_cog) = external_wrench_feedforward(&f_ee, &p_cog, &state.attitude)?;
            setpoint.external_force_world = f_world;
            setpoint.external_torque_cog = tau_cog;
        }
        self.last_setpoint = setpoint;
        self.inner.set_setpoint(setpoint);
        self.inner
            .update(time, sensors)
            .map_err(|source| ScenarioError::Controller { time, source })
    }
}
