//! Simulator settings: physics step, control rate, actuator and sensor models, seed.
//!
//! Every field says its unit and default. Defaults follow `shared/data/dragon_quad.json`
//! (`simulation` block: Gazebo's 1 ms step, ground-truth noise, mocap at 100 Hz, the rotor lag
//! `f ← 0.9 f + 0.1 f_cmd` per ms) and the paper (40 Hz control loop, Sec. 5.1 / `loop_rates`).

use crate::SimError;

/// Smallest physics step [`SimConfig::validate`] accepts \[s\] (10 µs; the default is 1 ms).
pub const MIN_PHYSICS_DT: f64 = 1e-5;
/// Largest physics step [`SimConfig::validate`] accepts \[s\] (10 ms).
pub const MAX_PHYSICS_DT: f64 = 0.01;
/// Largest gimbal servo P gain k_p of eq. 13–14 [`SimConfig::validate`] accepts \[1/s²\]
/// (ω_n = 1000 rad/s, 40 × the default; beyond it the servo is a step response within one
/// physics step).
pub const MAX_SERVO_KP: f64 = 1e6;
/// Largest gimbal servo D gain k_d of eq. 13–14 [`SimConfig::validate`] accepts \[1/s\].
pub const MAX_SERVO_KD: f64 = 1e4;
/// Most physics steps of one run ([`SimConfig::check_duration`]): 10⁸, 27.8 simulated hours at
/// the default 1 ms step.
pub const MAX_STEPS: u64 = 100_000_000;

/// Second-order PD servo of the vectoring apparatus, eq. 13–14 in acceleration form:
/// `φ̈ = k_p (φ_des − φ) − k_d φ̇`. The torque applied between the link and the gimbal is this
/// acceleration times the gimbal's actual inertia about the axis, so with the link held fixed the
/// angle follows eq. 13 exactly; in flight the reaction acts on the body (eq. 22).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GimbalServoConfig {
    /// k_φ,p of eq. 13 [1/s²], default 625 (the core's assumed ω_n = 25 rad/s; the paper gives
    /// no value).
    pub roll_kp: f64,
    /// k_φ,d of eq. 13 [1/s], default 35 (ζ = 0.7).
    pub roll_kd: f64,
    /// k_θ,p of eq. 14 [1/s²], default 625.
    pub pitch_kp: f64,
    /// k_θ,d of eq. 14 [1/s], default 35.
    pub pitch_kd: f64,
}

impl Default for GimbalServoConfig {
    fn default() -> Self {
        let defaults = aerolink_core::control::actuators::ServoParams::default();
        Self {
            roll_kp: defaults.kp,
            roll_kd: defaults.kd,
            pitch_kp: defaults.kp,
            pitch_kd: defaults.kd,
        }
    }
}

/// Which model of the gimbal servos (roll φ and pitch θ of every link) the simulator applies
/// (issue 15 item 6: the servo region of DRAGON Sec. 3.1.3, App. C–D). The default is the
/// paper's eq. 13–14, unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum GimbalServoModel {
    /// DRAGON (13)–(14) in acceleration form with the gains of [`SimConfig::gimbal_servo`],
    /// the torque scaled by the gimbal's actual inertia. Default.
    #[default]
    Pd,
    /// The source simulator's servo (Gazebo `effort_controllers/JointPositionController`
    /// plus the URDF joint damping): a torque applied directly, not scaled by the inertia.
    SourcePid(SourcePidServoConfig),
    /// A position servo as the real hardware is (Dynamixel XH430-W350R-like): delayed,
    /// quantised goal, internal loop on the quantised encoder, torque and speed limits.
    Position(PositionServoConfig),
}

impl GimbalServoModel {
    /// The source simulator's servo with the values of `dragon_quad.json`
    /// ([`SourcePidServoConfig::default`]).
    pub fn source_pid() -> Self {
        Self::SourcePid(SourcePidServoConfig::default())
    }

    /// The hardware-like position servo with its defaults ([`PositionServoConfig::default`]).
    pub fn position() -> Self {
        Self::Position(PositionServoConfig::default())
    }

    /// The model's name on the command line (`pd`, `source-pid`, `position`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Pd => "pd",
            Self::SourcePid(_) => "source-pid",
            Self::Position(_) => "position",
        }
    }
}

/// The gimbal servo of the source simulator (`paper_era_2021.servos.gimbals.sim_pid` and
/// `joints.gimbal{1..4}_roll|pitch` of `dragon_quad.json`): Gazebo's effort PID on the angle
/// error plus the URDF joint damping, the torque applied directly between the link and the
/// gimbal:
/// `τ = clamp(p (φ^des − φ) − d φ̇, ±effort_limit) − c φ̇`.
/// With the link held fixed this is a damped oscillator `I φ̈ + (d + c) φ̇ + p φ = p φ^des`,
/// ω_n = √(p/I), ζ = (d + c)/(2 √(p I)) (with I_φ ≈ 5.7e-3 kg m²: 93.8 rad/s, 0.094), the
/// eq. 13 form with `k_p = p/I`, `k_d = (d + c)/I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourcePidServoConfig {
    /// P gain p [N m/rad], default 50 (`sim_pid.p`).
    pub p: f64,
    /// D gain d on the error's rate [N m s/rad], default 0 (`sim_pid.d`; the command is held
    /// between updates, so the error's rate is −φ̇). The I gain 0.01 has no `i_clamp` in the
    /// source configuration and so no effect; it is left out.
    pub d: f64,
    /// URDF joint damping c [N m s/rad], default 0.1 (`gazebo_damping`), applied by the
    /// physics, not limited.
    pub damping: f64,
    /// Effort limit of the PID's torque [N m], default 3 (URDF `effort`, which
    /// gazebo_ros_control's joint-limits saturation applies to effort commands).
    pub effort_limit: f64,
}

impl Default for SourcePidServoConfig {
    fn default() -> Self {
        Self {
            p: 50.0,
            d: 0.0,
            damping: 0.1,
            effort_limit: 3.0,
        }
    }
}

/// Resolution of the gimbal servos' goal position and encoder [rad/bit]: 0.001534 =
/// 2π/4096 (`servos.gimbals.angle_scale_rad_per_bit`, Dynamixel XH430-W350R).
pub const GIMBAL_SERVO_RESOLUTION: f64 = 0.001534;

/// The Dynamixel X-series default Position P Gain (control table, 800): the duty is
/// `(800 / 128) · e` PWM units for an error of `e` pulses, full scale 885 units.
pub const DYNAMIXEL_DEFAULT_POSITION_P_GAIN: f64 = 800.0;

/// Full-scale PWM of the Dynamixel X series (PWM Limit 885 = 100 %).
pub const DYNAMIXEL_PWM_FULL_SCALE: f64 = 885.0;

/// A position servo as the real gimbal servo is (Dynamixel XH430-W350R-like; issue 15 item 6).
///
/// * The controller's angle command (held at the control rate, 40 Hz) reaches the servo
///   `command_delay` later (the bus from the flight computer to the servo) and becomes the
///   goal position, quantised to whole encoder pulses of `resolution`.
/// * Every `internal_period` the servo reads its encoder (quantised to `resolution`) and sets
///   its motor duty `u = clamp((k_p (φ_goal − φ_enc) − k_d Δφ_enc / T_int) / τ_max, −1, 1)`,
///   held until the next tick (the X series' position mode: a PID whose output is the PWM).
/// * The motor (a DC motor through the gearbox) gives
///   `τ = clamp(τ_max (u − φ̇ / ω_max), ±τ_max)`: the torque is limited to τ_max and the back
///   EMF ends its acceleration at the speed limit ω_max (a damping τ_max/ω_max = 0.24 N m s/rad
///   with the defaults). The torque is applied directly, not scaled by the inertia.
///
/// With the defaults and I_φ ≈ 5.7e-3 kg m² the linear part is ω_n = √(k_p/I) ≈ 49 rad/s,
/// ζ = (τ_max/ω_max)/(2 √(k_p I)) ≈ 0.43 (the gear-reflected rotor inertia and friction are
/// left out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionServoConfig {
    /// Delay from the controller's command to the servo's goal register \[s\], rounded to whole
    /// physics steps; default 0.01 (assumption: the serial link from the flight computer to the
    /// servo board plus the servo bus cycle; the paper gives no figure). The 40 Hz zero-order
    /// hold of the command comes on top.
    pub command_delay: f64,
    /// Goal-position and encoder resolution [rad/bit], default [`GIMBAL_SERVO_RESOLUTION`];
    /// 0 = exact.
    pub resolution: f64,
    /// Period of the servo's internal position loop \[s\], a whole number of physics steps;
    /// default 0.001 (1 kHz; assumption, the X series' real-time tick is 1 ms).
    pub internal_period: f64,
    /// Position gain k_p [N m/rad], default τ_max · (800/128) / (885 · resolution) =
    /// 13.8 N m/rad (the X series' default Position P Gain mapped through the full-scale duty
    /// to τ_max; it saturates the duty at 0.22 rad of error).
    pub kp: f64,
    /// Derivative gain k_d on the encoder's difference quotient [N m s/rad], default 0 (the X
    /// series' default Position D Gain).
    pub kd: f64,
    /// Torque limit τ_max [N m], default 3 (URDF `effort` of the gimbal joints).
    pub torque_limit: f64,
    /// Speed limit ω_max [rad/s], default 12.5 (URDF `velocity`): the no-load speed of the
    /// motor model.
    pub velocity_limit: f64,
}

impl Default for PositionServoConfig {
    fn default() -> Self {
        let torque_limit = 3.0;
        Self {
            command_delay: 0.01,
            resolution: GIMBAL_SERVO_RESOLUTION,
            internal_period: 0.001,
            kp: torque_limit * (DYNAMIXEL_DEFAULT_POSITION_P_GAIN / 128.0)
                / (DYNAMIXEL_PWM_FULL_SCALE * GIMBAL_SERVO_RESOLUTION),
            kd: 0.0,
            torque_limit,
            velocity_limit: 12.5,
        }
    }
}

/// Position servo of the link joints: the command is rate-limited to the model's joint speed
/// limit (paper Table 1: 0.31 rad/s) and tracked by an implicit spring-damper (rapier's
/// force-based joint motor) whose torque is clamped at the model's torque limit (7 N m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointServoConfig {
    /// Position stiffness [N m/rad], default 1000 (the core's `SIM_JOINT_SERVO_STIFFNESS`,
    /// which the MJCF export writes too).
    pub stiffness: f64,
    /// Velocity damping [N m s/rad], default 20 (`SIM_JOINT_SERVO_DAMPING`).
    pub damping: f64,
}

impl Default for JointServoConfig {
    fn default() -> Self {
        Self {
            stiffness: aerolink_core::control::actuators::SIM_JOINT_SERVO_STIFFNESS,
            damping: aerolink_core::control::actuators::SIM_JOINT_SERVO_DAMPING,
        }
    }
}

/// First-order rotor model of eq. 11–12: `λ = c_F Ω²`, `Ω̇ = (Ω_des − Ω)/T_Ω`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorConfig {
    /// T_Ω \[s\], default 0.009491 (the Gazebo model's `f ← 0.9 f + 0.1 f_cmd` per 1 ms step is a
    /// lag of −1 ms / ln 0.9). 0 makes λ follow the command at once.
    pub time_constant: f64,
    /// c_F of eq. 11 [N s²/rad²], default 1 (λ is what matters; Ω is then in √N).
    pub thrust_coefficient: f64,
}

impl Default for RotorConfig {
    fn default() -> Self {
        Self {
            time_constant: aerolink_core::control::actuators::SOURCE_SIM_ROTOR_TIME_CONSTANT,
            thrust_coefficient: 1.0,
        }
    }
}

/// What the controller sees: motion capture of the root link, the gyro, the encoders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Motion-capture sample rate \[Hz\], default 100 (`simulation.mocap.rate_s` = 0.01).
    pub mocap_rate: f64,
    /// Motion-capture latency \[s\], default 0.01.
    pub mocap_latency: f64,
    /// Motion-capture position noise, standard deviation per axis \[m\], default 0.001.
    pub mocap_position_noise: f64,
    /// Motion-capture attitude noise, standard deviation per axis of a small rotation \[rad\],
    /// default 0.001.
    pub mocap_rotation_noise: f64,
    /// Noise of the mocap-derived linear velocity, per axis [m/s], default 0.005
    /// (`ground_truth_noise.vel`).
    pub mocap_velocity_noise: f64,
    /// Noise of the mocap-derived angular velocity, per axis [rad/s], default 0.005.
    pub mocap_angular_velocity_noise: f64,
    /// Gyro white noise, per axis [rad/s], default 0.005 (`ground_truth_noise.angular`).
    pub gyro_noise: f64,
    /// Joint encoder resolution [rad/bit], default 0.00076699 (`servos.joints`); 0 = exact.
    pub joint_encoder_resolution: f64,
    /// Gimbal encoder resolution [rad/bit], default 0.001534 (`servos.gimbals`); 0 = exact.
    pub gimbal_encoder_resolution: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            mocap_rate: 100.0,
            mocap_latency: 0.01,
            mocap_position_noise: 0.001,
            mocap_rotation_noise: 0.001,
            mocap_velocity_noise: 0.005,
            mocap_angular_velocity_noise: 0.005,
            gyro_noise: 0.005,
            joint_encoder_resolution: 0.00076699,
            gimbal_encoder_resolution: 0.001534,
        }
    }
}

impl SensorConfig {
    /// Perfect sensors: no noise, no latency, no quantisation, mocap at every physics step.
    pub fn ideal() -> Self {
        Self {
            mocap_rate: 0.0,
            mocap_latency: 0.0,
            mocap_position_noise: 0.0,
            mocap_rotation_noise: 0.0,
            mocap_velocity_noise: 0.0,
            mocap_angular_velocity_noise: 0.0,
            gyro_noise: 0.0,
            joint_encoder_resolution: 0.0,
            gimbal_encoder_resolution: 0.0,
        }
    }
}

/// Bounds past which a run is declared diverged (and stopped, leaving a valid log).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DivergenceConfig {
    /// Largest distance of the root link from its start \[m\], default 100.
    pub max_distance: f64,
    /// Largest angular rate [rad/s] (bounded by `|ω_root| + Σ|q̇|`, see
    /// `RobotWorld::max_angular_rate`), default 100.
    pub max_angular_rate: f64,
}

impl Default for DivergenceConfig {
    fn default() -> Self {
        Self {
            max_distance: 100.0,
            max_angular_rate: 100.0,
        }
    }
}

/// Friction model of rapier's contacts between two rigid bodies (an object on a fixed
/// support, e.g. the plate on its rails). Contacts with the robot's links (multibodies, e.g. the
/// sponge balls) always use per-point Coulomb friction, whatever this says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionModel {
    /// rapier's default (`FrictionModel::Simplified`): one friction cone of limit μ Σ N_i at the
    /// centre of each contact manifold plus one "twist" constraint about the normal with its own
    /// limit μ Σ N_i d_i (d_i: distance of point i from that centre). Translation and twist are
    /// bounded separately, so a face contact that slides still resists turning with its full
    /// static torque μ Σ N_i d_i; real (Coulomb) friction over an area does not: once the
    /// face slides, a small torque turns it.
    #[default]
    Simplified,
    /// rapier's `FrictionModel::Coulomb`: one Coulomb cone per contact point, so the sliding
    /// and turning of a face contact share each point's μ N_i (slower to solve).
    Coulomb,
}

/// All simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Physics step \[s\], default 0.001 (Gazebo's `max_step_size`).
    pub physics_dt: f64,
    /// rapier solver substeps per physics step (`num_solver_iterations`), default 1, so the
    /// integrator step is `physics_dt`.
    pub solver_substeps: usize,
    /// Friction model of rigid-body contacts (objects on supports), default
    /// [`FrictionModel::Simplified`] (rapier's).
    pub friction_model: FrictionModel,
    /// Control loop rate \[Hz\], default 40 (the original robot's ROS loop). The command is held
    /// (zero-order hold) between control updates.
    pub control_rate: f64,
    /// Gravity on, default true (9.80665 m/s² from the model, along world −z).
    pub gravity_enabled: bool,
    /// Rotor thrust on, default true.
    pub thrust_enabled: bool,
    /// Hold the root link fixed in the world (bench tests), default false.
    pub fixed_root: bool,
    /// Seed of every random draw (sensor noise), default 0. Same seed, same run.
    pub seed: u64,
    /// Gains of the eq. 13–14 gimbal servo (used by [`GimbalServoModel::Pd`]).
    pub gimbal_servo: GimbalServoConfig,
    /// Which gimbal servo model acts, default [`GimbalServoModel::Pd`] (eq. 13–14 with
    /// `gimbal_servo`).
    pub gimbal_servo_model: GimbalServoModel,
    /// Joint servo model.
    pub joint_servo: JointServoConfig,
    /// Rotor model (eq. 11–12).
    pub rotor: RotorConfig,
    /// Sensor model.
    pub sensors: SensorConfig,
    /// Divergence bounds.
    pub divergence: DivergenceConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            physics_dt: 0.001,
            solver_substeps: 1,
            friction_model: FrictionModel::Simplified,
            control_rate: 40.0,
            gravity_enabled: true,
            thrust_enabled: true,
            fixed_root: false,
            seed: 0,
            gimbal_servo: GimbalServoConfig::default(),
            gimbal_servo_model: GimbalServoModel::Pd,
            joint_servo: JointServoConfig::default(),
            rotor: RotorConfig::default(),
            sensors: SensorConfig::default(),
            divergence: DivergenceConfig::default(),
        }
    }
}

/// Errors unless `v` is finite and > 0, naming `what`.
pub fn positive(what: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(crate::error::invalid(what, v, "finite and > 0"))
    }
}

/// Errors unless `v` is finite and >= 0, naming `what`.
pub fn non_negative(what: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(crate::error::invalid(what, v, "finite and >= 0"))
    }
}

impl SimConfig {
    /// Checks every value (positive steps and rates, non-negative gains and noise levels).
    pub fn validate(&self) -> Result<(), SimError> {
        positive("physics_dt", self.physics_dt)?;
        if !(MIN_PHYSICS_DT..=MAX_PHYSICS_DT).contains(&self.physics_dt) {
            return Err(crate::error::invalid(
                "physics_dt",
                self.physics_dt,
                "in [1e-5, 0.01] s (MIN_PHYSICS_DT, MAX_PHYSICS_DT)",
            ));
        }
        positive("control_rate", self.control_rate)?;
        if self.solver_substeps == 0 {
            return Err(crate::error::invalid(
                "solver_substeps",
                self.solver_substeps as f64,
                ">= 1",
            ));
        }
        if 1.0 / self.control_rate < self.physics_dt * 0.999 {
            return Err(crate::error::invalid(
                "control_rate",
                self.control_rate,
                "at most 1 / physics_dt (a control period shorter than the physics step)",
            ));
        }
        let g = &self.gimbal_servo;
        non_negative("gimbal roll_kp", g.roll_kp)?;
        non_negative("gimbal roll_kd", g.roll_kd)?;
        non_negative("gimbal pitch_kp", g.pitch_kp)?;
        non_negative("gimbal pitch_kd", g.pitch_kd)?;
        for (what, v, max) in [
            ("gimbal roll_kp", g.roll_kp, MAX_SERVO_KP),
            ("gimbal pitch_kp", g.pitch_kp, MAX_SERVO_KP),
            ("gimbal roll_kd", g.roll_kd, MAX_SERVO_KD),
            ("gimbal pitch_kd", g.pitch_kd, MAX_SERVO_KD),
        ] {
            if v > max {
                return Err(crate::error::invalid(
                    what,
                    v,
                    "at most MAX_SERVO_KP = 1e6 1/s² (k_p) or MAX_SERVO_KD = 1e4 1/s (k_d)",
                ));
            }
        }
        match &self.gimbal_servo_model {
            GimbalServoModel::Pd => {}
            GimbalServoModel::SourcePid(s) => s.validate()?,
            GimbalServoModel::Position(s) => s.validate(self.physics_dt)?,
        }
        non_negative("joint stiffness", self.joint_servo.stiffness)?;
        non_negative("joint damping", self.joint_servo.damping)?;
        non_negative("rotor time constant", self.rotor.time_constant)?;
        positive("rotor thrust coefficient", self.rotor.thrust_coefficient)?;
        let s = &self.sensors;
        non_negative("mocap_rate", s.mocap_rate)?;
        non_negative("mocap_latency", s.mocap_latency)?;
        non_negative("mocap_position_noise", s.mocap_position_noise)?;
        non_negative("mocap_rotation_noise", s.mocap_rotation_noise)?;
        non_negative("mocap_velocity_noise", s.mocap_velocity_noise)?;
        non_negative(
            "mocap_angular_velocity_noise",
            s.mocap_angular_velocity_noise,
        )?;
        non_negative("gyro_noise", s.gyro_noise)?;
        non_negative("joint_encoder_resolution", s.joint_encoder_resolution)?;
        non_negative("gimbal_encoder_resolution", s.gimbal_encoder_resolution)?;
        positive("divergence max_distance", self.divergence.max_distance)?;
        positive(
            "divergence max_angular_rate",
            self.divergence.max_angular_rate,
        )?;
        Ok(())
    }
}

impl SimConfig {
    /// The physics steps of a run of `duration` \[s\]: errors unless the duration is finite,
    /// > 0 and at most [`MAX_STEPS`] steps of `physics_dt` long (a run that would not end).
    pub fn check_duration(&self, duration: f64) -> Result<u64, SimError> {
        positive("duration", duration)?;
        let steps = (duration / self.physics_dt).round();
        if steps > MAX_STEPS as f64 {
            return Err(crate::error::invalid(
                "duration",
                duration,
                "at most MAX_STEPS = 1e8 physics steps (27.8 h at the 1 ms step)",
            ));
        }
        Ok(steps.max(0.0) as u64)
    }
}

impl SourcePidServoConfig {
    /// Checks `p > 0`, `d, damping ≥ 0`, `effort_limit > 0` (finite), naming the bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("source-pid servo p", self.p)?;
        non_negative("source-pid servo d", self.d)?;
        non_negative("source-pid servo damping", self.damping)?;
        positive("source-pid servo effort_limit", self.effort_limit)
    }
}

impl PositionServoConfig {
    /// Checks the delay and resolution (≥ 0), the gains (`k_p > 0`, `k_d ≥ 0`), the limits
    /// (> 0) and that `internal_period` is a whole number ≥ 1 of physics steps `physics_dt`,
    /// naming the bad field.
    pub fn validate(&self, physics_dt: f64) -> Result<(), SimError> {
        non_negative("position servo command_delay", self.command_delay)?;
        non_negative("position servo resolution", self.resolution)?;
        positive("position servo internal_period", self.internal_period)?;
        positive("position servo kp", self.kp)?;
        non_negative("position servo kd", self.kd)?;
        positive("position servo torque_limit", self.torque_limit)?;
        positive("position servo velocity_limit", self.velocity_limit)?;
        let ratio = self.internal_period / physics_dt;
        if !(ratio.round() >= 1.0 && (ratio - ratio.round()).abs() <= 1e-6 * ratio.max(1.0)) {
            return Err(crate::error::invalid(
                "position servo internal_period",
                self.internal_period,
                "a whole number (>= 1) of physics steps",
            ));
        }
        Ok(())
    }

    /// Physics steps per internal period (`internal_period / physics_dt`, rounded, ≥ 1).
    pub fn internal_steps(&self, physics_dt: f64) -> u64 {
        (self.internal_period / physics_dt).round().max(1.0) as u64
    }

    /// Physics steps of the command delay (`command_delay / physics_dt`, rounded).
    pub fn delay_steps(&self, physics_dt: f64) -> usize {
        (self.command_delay / physics_dt).round().max(0.0) as usize
    }
}
