//! The interface between the simulated robot and a flight controller.
//!
//! The loop calls [`FlightController::update`] at the control rate with what the real robot
//! would see ([`SensorReadings`]) and holds the returned [`ActuatorCommand`] until the next call
//! (zero-order hold). The core's pose controller and allocator plug in behind this trait.

use aerolink_core::multilink::JointAngles;

use crate::sensors::SensorReadings;

/// What the actuators are told to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorCommand<const N: usize> {
    /// Joint angle targets q \[rad\] (tracked at no more than the joint speed limit).
    pub joints: JointAngles<N>,
    /// Thrust commands λ \[N\] (clamped to the thrust limits by the rotor model).
    pub lambda: [f64; N],
    /// Gimbal roll targets φ \[rad\].
    pub phi: [f64; N],
    /// Gimbal pitch targets θ \[rad\].
    pub theta: [f64; N],
}

impl<const N: usize> ActuatorCommand<N> {
    /// Joints at `joints`, gimbals at zero, no thrust.
    pub fn at_joints(joints: JointAngles<N>) -> Self {
        Self {
            joints,
            lambda: [0.0; N],
            phi: [0.0; N],
            theta: [0.0; N],
        }
    }

    /// True when every value is finite.
    pub fn is_finite(&self) -> bool {
        self.joints
            .pitch
            .iter()
            .chain(self.joints.yaw.iter())
            .all(|v| v.is_finite())
            && self.lambda.iter().all(|v| v.is_finite())
            && self.phi.iter().all(|v| v.is_finite())
            && self.theta.iter().all(|v| v.is_finite())
    }
}

/// Optional diagnostics a controller hands to the logs (free-form JSON where the shape belongs
/// to the controller; wrenches as `[f_x, f_y, f_z, τ_x, τ_y, τ_z]` in the CoG frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ControlDiagnostics {
    /// The setpoint being tracked (e.g. CoG pose, joint targets).
    pub setpoint: Option<serde_json::Value>,
    /// The controller's state estimate (e.g. CoG position, velocity, attitude, rates).
    pub estimate: Option<serde_json::Value>,
    /// Tracking errors (e.g. e_r, e_R).
    pub errors: Option<serde_json::Value>,
    /// Desired wrench w^des [N, N m].
    pub desired_wrench: Option<[f64; 6]>,
    /// Truncated desired wrench w_tr^des [N, N m].
    pub truncated_wrench: Option<[f64; 6]>,
    /// Allocation status (mode, residual, iterations, saturation, ...).
    pub allocation: Option<serde_json::Value>,
}

/// One controller update: the command and what to log about it.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerOutput<const N: usize> {
    /// The command, held until the next update.
    pub command: ActuatorCommand<N>,
    /// Diagnostics for the logs.
    pub diagnostics: ControlDiagnostics,
}

/// Error a controller may return; the run then stops (leaving a valid log).
pub type ControllerError = Box<dyn std::error::Error + Send + Sync>;

/// A flight controller driven by the simulator at the control rate.
pub trait FlightController<const N: usize> {
    /// Computes the command from the sensor readings at simulated time `time` \[s\].
    fn update(
        &mut self,
        time: f64,
        sensors: &SensorReadings<N>,
    ) -> Result<ControllerOutput<N>, ControllerError>;
}

/// A controller that always sends the same command (controller off, open loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldController<const N: usize> {
    /// The command sent at every update.
    pub command: ActuatorCommand<N>,
}

impl<const N: usize> FlightController<N> for HoldController<N> {
    fn update(
        &mut self,
        _time: f64,
        _sensors: &SensorReadings<N>,
    ) -> Result<ControllerOutput<N>, ControllerError> {
        Ok(ControllerOutput {
            command: self.command,
            diagnostics: ControlDiagnostics::default(),
        })
    }
}

impl<const N: usize, F> FlightController<N> for F
where
    F: FnMut(f64, &SensorReadings<N>) -> Result<ControllerOutput<N>, ControllerError>,
{
    fn update(
        &mut self,
        time: f64,
        sensors: &SensorReadings<N>,
    ) -> Result<ControllerOutput<N>, ControllerError> {
        self(time, sensors)
    }
}
