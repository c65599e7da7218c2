//! The grasp controller: the phases of the hand-over, the statics of DRAGON (90)–(97) at the contact, the object's wrench observer and Alg. 2.

use super::*;

/// Grasp geometry and statics at one measured configuration (CoG frame).
#[derive(Debug, Clone, Copy)]
pub(super) struct GraspStatics {
    pub(super) solution: GraspSolution<N, J>,
    /// Joint torques of the joint-only grasp, −b [N m].
    pub(super) joint_only: SVector<f64, J>,
    /// Grasp centre (midpoint of the ball centres), CoG frame \[m\].
    pub(super) centre: Vector3<f64>,
}

pub(super) fn ball_centres(kin: &Kinematics<N>, ee: &EndEffectors) -> [Vector3<f64>; 2] {
    [
        kin.link_origins[0] + kin.link_rotations[0] * ee.local_centres[0],
        kin.link_origins[N - 1] + kin.link_rotations[N - 1] * ee.local_centres[1],
    ]
}

/// DRAGON (90)–(97) at `kin`: contact Jacobians at the ball centres, normal from ball 2 to
/// ball 1, the weights of DRAGON (92) in the reading `reading`.
pub(super) fn grasp_statics(
    model: &RobotModel<N>,
    kin: &Kinematics<N>,
    ee: &EndEffectors,
    force: f64,
    reading: GraspWeightReading,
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
    let weights = GraspWeights::<M, J>::reading(reading);
    let solution = internal_wrench::<N, M, J>(&kin.rotor_positions, &jr, &b, &weights)?;
    Ok(GraspStatics {
        solution,
        joint_only: -b,
        centre: (p1 + p2) * 0.5,
    })
}

pub(super) fn smoothstep(x: f64) -> (f64, f64) {
    let s = x.clamp(0.0, 1.0);
    let v = if x > 0.0 && x < 1.0 {
        6.0 * s * (1.0 - s)
    } else {
        0.0
    };
    (s * s * (3.0 - 2.0 * s), v)
}

/// The manoeuvre plan after the hold: (offset of the CoG \[m\], its rate [m/s], yaw \[rad\], yaw
/// rate [rad/s]) at `t` seconds after the manoeuvres start.
pub(super) fn manoeuvre(scenario: GraspScenario, t: f64) -> (Vector3<f64>, Vector3<f64>, f64, f64) {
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
pub(super) struct GraspController {
    pub(super) model: RobotModel<N>,
    pub(super) options: GraspOptions,
    pub(super) scenario: GraspScenario,
    pub(super) inner: CoreFlightController<N>,
    pub(super) ee: EndEffectors,
    pub(super) hover_position: Vector3<f64>,
    pub(super) hover_attitude: Matrix3<f64>,
    pub(super) phase: Phase,
    pub(super) contact_time: Option<f64>,
    pub(super) contact_q: JointAngles<N>,
    pub(super) release_time: Option<f64>,
    pub(super) squeeze: SVector<f64, J>,
    pub(super) planned: Option<GraspStatics>,
    pub(super) estimator: MassEstimator,
    pub(super) baseline: Vec<f64>,
    pub(super) baseline_fz: f64,
    pub(super) mass_estimate: f64,
    pub(super) model_update: Option<ObjectModelUpdate>,
    /// Servo torque limits to apply from now on (set at contact).
    pub(super) torque_limits: Option<[[f64; 2]; N]>,
    /// The hand should bring the object now.
    pub(super) handover_due: bool,
    /// Last m̂_obj samples of eq. 105 since the release \[kg\].
    pub(super) recent_mass_samples: Vec<f64>,
    /// Where the object model sits (grasp centre, CoG frame) \[m\].
    pub(super) payload_position: Vector3<f64>,
}

impl GraspController {
    /// True when the hand-over should start now (the robot holds the object since
    /// `RELEASE_DELAY`); the hand then gives way over `hand_release_time`.
    pub(super) fn hand_should_release(&self, time: f64) -> bool {
        self.phase == Phase::Grasping
            && self.contact_time.is_some_and(|t| time >= t + RELEASE_DELAY)
    }

    pub(super) fn update(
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
                    let statics = grasp_statics(
                        &self.model,
                        &kin,
                        &self.ee,
                        self.options.contact_force,
                        self.options.weight_reading,
                    )?;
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
            let statics = grasp_statics(
                &self.model,
                &kin,
                &self.ee,
                self.options.contact_force,
                self.options.weight_reading,
            )?;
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
                // Mean of the last `mass_smoothing_samples` samples of ŵ_ex,z: the running maximum of
                // Alg. 2 would otherwise pick the motion-capture noise's peaks.
                // Eq. 105 relative to the pre-release baseline, plus the object mass already
                // in the observer's model (the observer shifts ŵ_ex,z by each model update).
                // The observer follows an update with its first-order lag (1/K_w = 0.2 s), so
                // for that long a sample overstates the mass by up to the update, and the
                // running maximum can keep it (measured, seeds 0–7: −5.6 … +6.6 %).
                let g = self.model.gravity();
                self.recent_mass_samples
                    .push(-(wrench_fz - self.baseline_fz) / g + self.mass_estimate);
                if self.recent_mass_samples.len() > self.options.mass_smoothing_samples {
                    self.recent_mass_samples.remove(0);
                }
                let m = self.recent_mass_samples.iter().sum::<f64>()
                    / self.recent_mass_samples.len().max(1) as f64;
                let final_mass = self.estimator.update(time, -m * g, 0.0)?;
                self.mass_estimate = final_mass.unwrap_or(self.estimator.running_max());
            }
            let centre = grasp_statics(
                &self.model,
                &kin,
                &self.ee,
                self.options.contact_force,
                self.options.weight_reading,
            )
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
pub(super) struct ObjectObserver {
    pub(super) model: RobotModel<N>,
    pub(super) observer: ExternalWrenchObserver,
    pub(super) thrust_sum: [f64; N],
    pub(super) thrust_samples: u32,
    pub(super) last_time: Option<f64>,
}

impl ObjectObserver {
    pub(super) fn new(model: RobotModel<N>, config: ObserverConfig) -> Result<Self, ScenarioError> {
        Ok(Self {
            model,
            observer: ExternalWrenchObserver::new(config)?,
            thrust_sum: [0.0; N],
            thrust_samples: 0,
            last_time: None,
        })
    }

    pub(super) fn on_step(&mut self, sim: &Simulation<N>) {
        for (sum, t) in self.thrust_sum.iter_mut().zip(sim.thrust()) {
            *sum += t;
        }
        self.thrust_samples = self.thrust_samples.saturating_add(1);
    }

    /// One update at a control step; `payload` = (m̂ \[kg\], p [m, CoG frame]) in the model.
    /// Returns ŵ_ex (eq. 104).
    pub(super) fn on_control(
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
