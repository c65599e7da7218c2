//! The full control step (DESIGN.md "hot path"): kinematics → pose control → allocation, the
//! `FlightController` and `Step` classes.

use aerolink_analysis::model_file::AnyRobot;
use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::pose::{PoseGains, PoseSetpoint};
use aerolink_core::control::{ControlMethod, FlightController as CoreFlightController};
use aerolink_core::control::{RobotEstimate, StepOutput};
use aerolink_core::multilink::JointAngles;
use nalgebra::{Matrix3, Vector3};
use numpy::PyArray1;
use pyo3::prelude::*;

use super::core_error;
use super::pose::{setpoint_of, wrenches_object, Wrenches};
use super::robot::Robot;
use crate::arrays::{array1, choice, fixed, scalar, vector};

/// One full control step: kinematics → pose control → allocation (DESIGN.md "hot path").
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Step {
    /// Thrusts λ \[N\], shape (N,).
    pub lambda_: Py<PyArray1<f64>>,
    /// Gimbal roll commands φ \[rad\], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch commands θ \[rad\], shape (N,).
    pub theta: Py<PyArray1<f64>>,
    /// The pose controller's wrenches.
    pub wrenches: Py<Wrenches>,
    /// Allocation residual ‖w − Q λ‖.
    pub residual: f64,
    /// Allocation status.
    pub status: String,
    /// CoG position the controller used (world) \[m\], shape (3,).
    pub cog_position: Py<PyArray1<f64>>,
    /// ‖λ − λ_tr‖∞ of this step: the refined thrusts against stage 1's rough ones \[N\]
    /// (what Alg. 1 of DRAGON Sec. 3.6.1 bounds by Δλ).
    pub thrust_gap: f64,
    /// Whether the large-thrust avoidance (Alg. 1) engaged in this step.
    pub large_thrust_engaged: bool,
}

/// A flight controller of any supported link count.
#[allow(clippy::large_enum_variant)] // reason: each variant holds its controller inline, as the core does
#[derive(Debug, Clone)]
enum AnyFlight {
    L2(CoreFlightController<2>),
    L3(CoreFlightController<3>),
    L4(CoreFlightController<4>),
    L5(CoreFlightController<5>),
    L6(CoreFlightController<6>),
    L7(CoreFlightController<7>),
    L8(CoreFlightController<8>),
}

macro_rules! with_flight {
    ($f:expr, $c:ident => $body:expr) => {
        match $f {
            AnyFlight::L2($c) => $body,
            AnyFlight::L3($c) => $body,
            AnyFlight::L4($c) => $body,
            AnyFlight::L5($c) => $body,
            AnyFlight::L6($c) => $body,
            AnyFlight::L7($c) => $body,
            AnyFlight::L8($c) => $body,
        }
    };
}

/// The full control step of the robot (core `FlightController`): kinematics → pose control →
/// allocation, with the integrators, warm start and hysteresis kept between calls.
#[pyclass(module = "aerolink.dragon")]
pub struct FlightController {
    inner: AnyFlight,
}

fn control_method(name: &str) -> PyResult<ControlMethod> {
    Ok(
        match choice(name, "method", &["proposed", "conventional", "paper"])? {
            "conventional" => ControlMethod::Conventional,
            "paper" => ControlMethod::PaperLiteral,
            _ => ControlMethod::Proposed,
        },
    )
}

#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn step_n<const N: usize>(
    py: Python<'_>,
    controller: &mut CoreFlightController<N>,
    root_position: &Bound<'_, PyAny>,
    root_velocity: &Bound<'_, PyAny>,
    root_attitude: &Bound<'_, PyAny>,
    root_angular_velocity: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    phi: &Bound<'_, PyAny>,
    theta: &Bound<'_, PyAny>,
    dt: f64,
    setpoint: &PoseSetpoint,
) -> PyResult<Step> {
    let qv = vector(q, "q", 2 * (N - 1))?;
    let estimate = RobotEstimate {
        root_position: Vector3::from(fixed::<3>(root_position, "root_position")?),
        root_velocity: Vector3::from(fixed::<3>(root_velocity, "root_velocity")?),
        root_attitude: Matrix3::from_row_slice(&crate::arrays::matrix(
            root_attitude,
            "root_attitude",
            3,
            3,
        )?),
        root_angular_velocity: Vector3::from(fixed::<3>(
            root_angular_velocity,
            "root_angular_velocity",
        )?),
        q: JointAngles::<N>::from_slice(&qv).map_err(|e| core_error("q", e))?,
        phi: fixed::<N>(phi, "phi")?,
        theta: fixed::<N>(theta, "theta")?,
    };
    let out: StepOutput<N> = controller
        .step(
            &estimate,
            setpoint,
            &[Vector3::zeros(); N],
            scalar(dt, "dt")?,
        )
        .map_err(|e| core_error("FlightController.step", e))?;
    Ok(Step {
        lambda_: array1(py, &out.command.lambda),
        phi: array1(py, &out.command.phi),
        theta: array1(py, &out.command.theta),
        wrenches: Py::new(py, wrenches_object(py, &out.desired))?,
        residual: out.report.residual,
        status: out.report.status.as_str().to_string(),
        cog_position: array1(py, out.state.position.as_slice()),
        thrust_gap: out.report.thrust_gap,
        large_thrust_engaged: out.report.sr_damping.is_some(),
    })
}

#[pymethods]
impl FlightController {
    /// A controller for `robot`: `method` = `"proposed"` (splitted control + two-stage
    /// allocation, Sec. 3.2–3.3), `"conventional"` (Sec. 3.1) or `"paper"` (literal
    /// iterations). Table 2 gains, default allocator settings (singularity avoidance on),
    /// with the large-thrust avoidance of Alg. 1 on when `large_thrust_avoidance`.
    #[new]
    #[pyo3(signature = (robot, method="proposed", *, large_thrust_avoidance=false))]
    fn new(robot: &Robot, method: &str, large_thrust_avoidance: bool) -> PyResult<Self> {
        let method = control_method(method)?;
        let err = |e| core_error("FlightController", e);
        let allocator = AllocatorConfig {
            large_thrust_avoidance,
            ..AllocatorConfig::default()
        };
        let inner = match &robot.robot {
            AnyRobot::L2(m) => AnyFlight::L2(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L3(m) => AnyFlight::L3(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L4(m) => AnyFlight::L4(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L5(m) => AnyFlight::L5(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L6(m) => AnyFlight::L6(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L7(m) => AnyFlight::L7(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
            AnyRobot::L8(m) => AnyFlight::L8(
                CoreFlightController::new(*m, method, PoseGains::default(), allocator)
                    .map_err(err)?,
            ),
        };
        Ok(Self { inner })
    }

    /// One control step from the measured root link state (`root_position` \[m\],
    /// `root_velocity` [m/s] in the world frame, `root_attitude` {W}R_{L_1} (3, 3),
    /// `root_angular_velocity` gyro [rad/s] in {L_1}), encoders `q`, `phi`, `theta` \[rad\] and
    /// the CoG setpoint; `dt` \[s\]. Returns λ, φ, θ and the wrenches.
    #[pyo3(signature = (root_position, root_velocity, root_attitude, root_angular_velocity, q, phi, theta, dt, *, position_des=None, velocity_des=None, attitude_des=None, angular_velocity_des=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn step(
        &mut self,
        py: Python<'_>,
        root_position: &Bound<'_, PyAny>,
        root_velocity: &Bound<'_, PyAny>,
        root_attitude: &Bound<'_, PyAny>,
        root_angular_velocity: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        phi: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        dt: f64,
        position_des: Option<&Bound<'_, PyAny>>,
        velocity_des: Option<&Bound<'_, PyAny>>,
        attitude_des: Option<&Bound<'_, PyAny>>,
        angular_velocity_des: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Step> {
        let setpoint = setpoint_of(
            position_des,
            velocity_des,
            attitude_des,
            angular_velocity_des,
            None,
            None,
        )?;
        with_flight!(&mut self.inner, c => step_n(
            py, c, root_position, root_velocity, root_attitude, root_angular_velocity,
            q, phi, theta, dt, &setpoint,
        ))
    }

    /// Clears integrators, warm start and hysteresis.
    fn reset(&mut self) {
        with_flight!(&mut self.inner, c => c.reset())
    }
}
