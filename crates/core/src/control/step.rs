//! The control step (DESIGN.md, "hot path"): estimate → kinematics → pose control → allocation.
//!
//! ```text
//! RobotModel::kinematics(q, φ, θ) → Kinematics<N>
//! PoseController::update(&kin, &estimate, &setpoint, dt) → DesiredWrench { full, truncated }
//! Allocator::allocate(&kin, &desired, internal) → Command { λ, φ, θ } + diagnostics
//! ```
//!
//! Everything is on the stack; nothing allocates; every failure is an `Err`, never a NaN command.

use nalgebra::{Matrix3, Vector3};

use super::allocation::{
    AllocationMethod, AllocationReport, AllocationRequest, Allocator, AllocatorConfig, Command,
};
use super::pose::{
    ControlMode, DesiredWrench, PoseController, PoseGains, PoseSetpoint, RigidState,
};
use super::probe::StageMark;
use super::rotor_health::{RotorMonitor, RotorMonitorConfig};
use crate::multilink::{JointAngles, Kinematics, RobotModel};
use crate::Error;

/// Which control method a [`FlightController`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlMethod {
    /// Splitted control (eq. 40–44) with the two-stage allocation to the constrained minimum.
    Proposed,
    /// Splitted control with the paper's literal two-stage iterations (eq. 60–63).
    PaperLiteral,
    /// Conventional full-pose control (eq. 23–30) with single-stage allocation (eq. 31–32).
    Conventional,
}

/// What the robot measures: the root link's pose and twist (motion capture, gyro) and the
/// encoders. The CoG state follows by forward kinematics with q̇ ≈ 0 (Sec. 2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotEstimate<const N: usize> {
    /// Root link position `{W}r_{L_1}` \[m\].
    pub root_position: Vector3<f64>,
    /// Root link velocity in the world frame [m/s].
    pub root_velocity: Vector3<f64>,
    /// Root link attitude `{W}R_{L_1}`.
    pub root_attitude: Matrix3<f64>,
    /// Root link angular velocity in its own frame [rad/s] (gyro).
    pub root_angular_velocity: Vector3<f64>,
    /// Joint angles (encoders) \[rad\].
    pub q: JointAngles<N>,
    /// Gimbal roll angles (encoders) \[rad\].
    pub phi: [f64; N],
    /// Gimbal pitch angles (encoders) \[rad\].
    pub theta: [f64; N],
}

impl<const N: usize> RobotEstimate<N> {
    /// The CoG frame's state from the root link's (eq. 19–20 with q̇ ≈ 0).
    pub fn cog_state(&self, kin: &Kinematics<N>) -> RigidState {
        let r = self.root_attitude;
        let offset = r * kin.cog_in_root;
        RigidState {
            position: self.root_position + offset,
            velocity: self.root_velocity + (r * self.root_angular_velocity).cross(&offset),
            attitude: r * kin.cog_rotation_in_root,
            angular_velocity: kin.cog_rotation_in_root.transpose() * self.root_angular_velocity,
        }
    }
}

/// One control step's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput<const N: usize> {
    /// The actuator command.
    pub command: Command<N>,
    /// The desired wrenches of the pose controller.
    pub desired: DesiredWrench,
    /// Allocation diagnostics.
    pub report: AllocationReport,
    /// The CoG state the controller used.
    pub state: RigidState,
    /// The rotors allocated no thrust this step (marked out by the rotor monitor,
    /// [`FlightController::enable_rotor_monitor`], or by the caller through the allocator).
    pub rotors_out: [bool; N],
}

/// A grasped object taken into the control model as a point mass (DRAGON paper, Sec. 4.3 and
/// Alg. 2: m_Σ of eq. 19, I_Σ of eq. 20; the shifted p_Fi of eq. 49 enter through the object's
/// weight moment of eq. 29, which is the same statics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Object mass \[kg\] (> 0).
    pub mass: f64,
    /// Object position relative to the robot's CoG, CoG axes \[m\].
    pub position: Vector3<f64>,
}

/// Kinematics + pose control + allocation of one robot, with all their state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightController<const N: usize> {
    model: RobotModel<N>,
    method: ControlMethod,
    pose: PoseController,
    allocator: Allocator<N>,
    payload: Option<Payload>,
    /// The payload's point inertia m_o (|p|² E − p pᵀ) about the robot CoG (eq. 20), computed
    /// once in [`Self::set_payload`] (zero without a payload).
    payload_inertia: Matrix3<f64>,
    /// The last step's kinematics, whose q-dependent part the next step reuses when the
    /// encoders read the same q ([`RobotModel::update_kinematics`]; exact).
    kinematics: Option<Kinematics<N>>,
    /// Rotor-failure detection (off unless [`Self::enable_rotor_monitor`]) and the thrusts
    /// commanded in the last period, which it compares with the observer's residual.
    rotor_monitor: Option<(RotorMonitor<N>, Option<[f64; N]>)>,
    /// Hold the pose integrators' growth after a clamped command
    /// ([`Self::set_integrator_hold_on_saturation`]).
    integrator_hold_on_saturation: bool,
    /// Whether the last command was clamped at a thrust or gimbal limit.
    last_clamped: bool,
}

impl<const N: usize> FlightController<N> {
    /// A controller for `model` running `method` with `gains` and allocator settings `config`
    /// (its `method` field is overridden to match `method`).
    pub fn new(
        model: RobotModel<N>,
        method: ControlMethod,
        gains: PoseGains,
        config: AllocatorConfig,
    ) -> Result<Self, Error> {
        let (mode, allocation) = match method {
            ControlMethod::Proposed => (ControlMode::Splitted, AllocationMethod::TwoStage),
            ControlMethod::PaperLiteral => (ControlMode::Splitted, AllocationMethod::Paper),
            ControlMethod::Conventional => {
                (ControlMode::Conventional, AllocationMethod::Conventional)
            }
        };
        Ok(Self {
            model,
            method,
            pose: PoseController::new(gains, mode)?,
            allocator: Allocator::new(AllocatorConfig {
                method: allocation,
                ..config
            }),
            payload: None,
            payload_inertia: Matrix3::zeros(),
            kinematics: None,
            rotor_monitor: None,
            integrator_hold_on_saturation: false,
            last_clamped: false,
        })
    }

    /// Turns on rotor-failure detection ([`RotorMonitor`], DRAGON (103)–(104)): from then on
    /// every step compares the observer's residual with the thrusts of the last command, and
    /// a rotor found failed is allocated no thrust from the same step on
    /// ([`Allocator::set_rotors_out`]). `None` turns it off (rotors marked out stay out until
    /// `allocator_mut().set_rotors_out`). Off by default: it costs a second observer and a
    /// small least-squares fit per step.
    pub fn enable_rotor_monitor(
        &mut self,
        config: Option<RotorMonitorConfig>,
    ) -> Result<(), Error> {
        self.rotor_monitor = match config {
            Some(c) => Some((RotorMonitor::new(c)?, None)),
            None => None,
        };
        Ok(())
    }

    /// Anti-windup for a saturated command (off by default): when on, after a step whose
    /// command was clamped at the thrust or gimbal limits (`AllocationReport::thrust_clamped`,
    /// `gimbal_clamped`) the next step's pose integrators may shrink but not grow
    /// ([`PoseController::hold_integral_growth`]). Meant for flight with rotors out, where the
    /// remaining rotors run at their limits for seconds (issue 18: the RMS position error from
    /// 3 s after a rotor failure falls from 0.215 to 0.181 m in hover, 0.119 to 0.064 m in the
    /// Fig. 6(c) pose and 0.230 to 0.103 m in the transformation, docs/src/results/scenarios.md).
    /// Off by default so that the simulated reproductions of the paper's figures stay as
    /// measured. [`Self::reset`] forgets the last command.
    pub fn set_integrator_hold_on_saturation(&mut self, on: bool) {
        self.integrator_hold_on_saturation = on;
        if !on {
            self.pose.hold_integral_growth(false);
        }
    }

    /// The pose controller (its gains and integrators, DRAGON (23)–(30), (40)–(44)).
    pub fn pose(&self) -> &PoseController {
        &self.pose
    }

    /// Whether [`Self::set_integrator_hold_on_saturation`] is on.
    pub fn integrator_hold_on_saturation(&self) -> bool {
        self.integrator_hold_on_saturation
    }

    /// The rotor monitor, when on (its per-rotor health, loss estimates and residual).
    pub fn rotor_monitor(&self) -> Option<&RotorMonitor<N>> {
        self.rotor_monitor.as_ref().map(|(m, _)| m)
    }

    /// Takes a grasped object into the control model (`Some`) or removes it on release
    /// (`None`), Sec. 4.3. The pose controller then uses `m_Σ + m_o` (eq. 19, 23) and
    /// `I_Σ + m_o (|p|² E − p pᵀ)` about the robot's CoG (eq. 20, 26), and adds the object's
    /// weight moment `p × Rᵀ(−m_o g e_z)` to the setpoint's external moment (eq. 29); the
    /// controlled point stays the robot's own CoG. Errors (payload unchanged) if the mass is not
    /// finite and > 0 or the position is not finite.
    pub fn set_payload(&mut self, payload: Option<Payload>) -> Result<(), Error> {
        if let Some(p) = &payload {
            crate::error::check_positive("payload mass", 0, p.mass)?;
            crate::error::check_finite("payload position", p.position.as_slice())?;
        }
        self.payload_inertia = payload.map_or(Matrix3::zeros(), |p| {
            let r = &p.position;
            (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * p.mass
        });
        self.payload = payload;
        Ok(())
    }

    /// The object in the control model, if any.
    pub fn payload(&self) -> Option<Payload> {
        self.payload
    }

    /// A controller with Table 2 gains and default allocator settings.
    pub fn with_defaults(model: RobotModel<N>, method: ControlMethod) -> Result<Self, Error> {
        Self::new(
            model,
            method,
            PoseGains::default(),
            AllocatorConfig::default(),
        )
    }

    /// The model.
    pub fn model(&self) -> &RobotModel<N> {
        &self.model
    }

    /// The method.
    pub fn method(&self) -> ControlMethod {
        self.method
    }

    /// The allocator, e.g. to change its settings (`allocator_mut().config`) between steps.
    pub fn allocator_mut(&mut self) -> &mut Allocator<N> {
        &mut self.allocator
    }

    /// Resets integrators, warm start and hysteresis, and forgets whether the last command was
    /// clamped ([`Self::set_integrator_hold_on_saturation`]).
    pub fn reset(&mut self) {
        self.pose.reset();
        self.pose.hold_integral_growth(false);
        self.last_clamped = false;
        self.allocator.reset();
    }

    /// One control step: `estimate` and `setpoint` (CoG pose) → command. `internal_forces` are
    /// the internal wrench's vectored forces in the CoG frame (eq. 70–74), zero for none.
    pub fn step(
        &mut self,
        estimate: &RobotEstimate<N>,
        setpoint: &PoseSetpoint,
        internal_forces: &[Vector3<f64>; N],
        dt: f64,
    ) -> Result<StepOutput<N>, Error> {
        self.step_probed(estimate, setpoint, internal_forces, dt, &mut |_| {})
    }

    /// [`Self::step`], calling `probe` each time a stage has finished (see [`StageMark`]; used by
    /// the firmware to count instructions per stage). The result is the same as `step`'s.
    pub fn step_probed<P: FnMut(StageMark)>(
        &mut self,
        estimate: &RobotEstimate<N>,
        setpoint: &PoseSetpoint,
        internal_forces: &[Vector3<f64>; N],
        dt: f64,
        probe: &mut P,
    ) -> Result<StepOutput<N>, Error> {
        let kin = match &mut self.kinematics {
            Some(kin) => {
                let updated =
                    self.model
                        .update_kinematics(kin, &estimate.q, &estimate.phi, &estimate.theta);
                if let Err(e) = updated {
                    self.kinematics = None;
                    return Err(e);
                }
                kin
            }
            cache @ None => cache.insert(self.model.kinematics(
                &estimate.q,
                &estimate.phi,
                &estimate.theta,
            )?),
        };
        let state = estimate.cog_state(kin);
        probe(StageMark::Kinematics);
        // The setpoint with a payload's weight moment; without a payload the caller's, not copied.
        let with_payload: PoseSetpoint;
        let (mass, inertia, setpoint, payload_weight_cog) = match &self.payload {
            None => (kin.total_mass, kin.inertia, setpoint, Vector3::zeros()),
            Some(p) => {
                let weight_cog = state.attitude.transpose()
                    * Vector3::new(0.0, 0.0, -p.mass * self.model.gravity());
                let mut sp = *setpoint;
                sp.external_torque_cog += p.position.cross(&weight_cog);
                with_payload = sp;
                (
                    kin.total_mass + p.mass,
                    kin.inertia + self.payload_inertia,
                    &with_payload,
                    weight_cog,
                )
            }
        };
        if self.rotor_monitor.is_some() {
            monitor_rotors(
                &mut self.rotor_monitor,
                &mut self.allocator,
                kin,
                &state,
                mass,
                &inertia,
                self.model.gravity(),
                dt,
            )?;
        }
        self.pose
            .hold_integral_growth(self.integrator_hold_on_saturation && self.last_clamped);
        let desired =
            self.pose
                .update(mass, &inertia, self.model.gravity(), &state, setpoint, dt)?;
        probe(StageMark::PoseControl);
        let request = AllocationRequest {
            full: desired.full,
            truncated: desired.truncated,
            // The object's weight acts at a point fixed to the links: its moment about the CoG
            // moves with the CoG like any external force's (Sec. 3.5.1). The pose controller
            // carries it in the mass, so it is not in `external_force_cog`.
            external_force: desired.external_force_cog + payload_weight_cog,
            internal_forces: *internal_forces,
        };
        let mut command = Command::default();
        // A step that fails commands nothing: the next one is not held for it.
        self.last_clamped = false;
        // The kinematics are not needed after the allocation: it works on them in place (only
        // their gimbal part, which the next step recomputes).
        let report =
            self.allocator
                .allocate_in_place(&self.model, kin, &request, &mut command, probe)?;
        if let Some((_, last)) = &mut self.rotor_monitor {
            *last = Some(command.lambda);
        }
        self.last_clamped = report.thrust_clamped || report.gimbal_clamped;
        Ok(StepOutput {
            command,
            desired,
            report,
            state,
            rotors_out: self.allocator.rotors_out(),
        })
    }
}

/// The rotor monitor's update of one step and the rotors it marks out added to the
/// allocator's ([`FlightController::enable_rotor_monitor`]). Out of line: a step without a
/// monitor does not pay for it.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn monitor_rotors<const N: usize>(
    monitor: &mut Option<(RotorMonitor<N>, Option<[f64; N]>)>,
    allocator: &mut Allocator<N>,
    kin: &Kinematics<N>,
    state: &RigidState,
    mass: f64,
    inertia: &Matrix3<f64>,
    gravity: f64,
    dt: f64,
) -> Result<(), Error> {
    let Some((monitor, Some(commanded))) = monitor else {
        return Ok(());
    };
    let out = monitor.update(kin, state, mass, inertia, commanded, gravity, dt)?;
    // Only newly failed rotors are added: rotors the caller marked stay marked.
    let mut marked = allocator.rotors_out();
    for (m, o) in marked.iter_mut().zip(out.iter()) {
        *m |= *o;
    }
    allocator.set_rotors_out(marked);
    Ok(())
}
