//! The full control step (DESIGN.md "hot path"): kinematics → pose control → allocation, the
//! `FlightController` and `Step` classes.

use aerolink_analysis::model_file::AnyRobot;
use aerolink_core::control::allocation::AllocatorConfig;
use aerolink_core::control::pose::{PoseGains, PoseSetpoint};
use aerolink_core::control::{ControlMethod, FlightController as CoreFlightController};
use aerolink_core::control::{RobotEstimate, StepOutput};
use aerolink_core::multilink::JointAngles;
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyReadonlyArray1, PyReadwriteArray1};
use pyo3::exceptions::PyValueError;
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

/// The link count of a controller.
fn links_of<const N: usize>(_: &CoreFlightController<N>) -> usize {
    N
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

/// Fields of `step_into`'s input buffer in order, with their lengths for N links: the estimate
/// (root link state in the world frame, attitude row-major), the encoders, dt, the setpoint.
fn input_fields(n: usize) -> [(&'static str, usize); 12] {
    [
        ("root_position", 3),
        ("root_velocity", 3),
        ("root_attitude", 9),
        ("root_angular_velocity", 3),
        ("q", 2 * (n - 1)),
        ("phi", n),
        ("theta", n),
        ("dt", 1),
        ("position_des", 3),
        ("velocity_des", 3),
        ("attitude_des", 9),
        ("angular_velocity_des", 3),
    ]
}

/// Fields of `step_into`'s output buffer in order, with their lengths for N links.
fn output_fields(n: usize) -> [(&'static str, usize); 8] {
    [
        ("lambda_", n),
        ("phi", n),
        ("theta", n),
        ("residual", 1),
        ("status", 1),
        ("thrust_gap", 1),
        ("large_thrust_engaged", 1),
        ("cog_position", 3),
    ]
}

/// The allocation status codes of `step_into`'s `status` output, in order.
const STATUS_NAMES: [&str; 4] = [
    "converged",
    "large_thrust_avoidance",
    "saturated",
    "not_converged",
];

/// Takes the next `len` values of `values` (the layout has been length-checked).
fn take<'a>(values: &mut &'a [f64], len: usize) -> &'a [f64] {
    let (head, rest) = values.split_at(len.min(values.len()));
    *values = rest;
    head
}

fn vec3(values: &[f64]) -> Vector3<f64> {
    Vector3::from_iterator(
        values
            .iter()
            .copied()
            .chain(core::iter::repeat(0.0))
            .take(3),
    )
}

fn mat3(values: &[f64]) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for (k, v) in values.iter().take(9).enumerate() {
        if let Some(slot) = m.get_mut((k / 3, k % 3)) {
            *slot = *v;
        }
    }
    m
}

fn array_of<const N: usize>(values: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(values.iter()) {
        *o = *v;
    }
    out
}

/// [`FlightController::step_into`] for N links: reads the estimate, dt and setpoint from
/// `inputs` (layout [`input_fields`]), steps, writes the command and diagnostics into
/// `outputs` (layout [`output_fields`]).
fn step_into_n<const N: usize>(
    controller: &mut CoreFlightController<N>,
    inputs: &[f64],
    outputs: &mut [f64],
) -> PyResult<()> {
    let expected_in: usize = input_fields(N).iter().map(|f| f.1).sum();
    let expected_out: usize = output_fields(N).iter().map(|f| f.1).sum();
    if inputs.len() != expected_in {
        return Err(PyValueError::new_err(format!(
            "inputs: {expected_in} values expected for {N} links (FlightController.input_layout()), got {}",
            inputs.len()
        )));
    }
    if outputs.len() != expected_out {
        return Err(PyValueError::new_err(format!(
            "outputs: {expected_out} values expected for {N} links (FlightController.output_layout()), got {}",
            outputs.len()
        )));
    }
    let mut rest = inputs;
    let root_position = vec3(take(&mut rest, 3));
    let root_velocity = vec3(take(&mut rest, 3));
    let root_attitude = mat3(take(&mut rest, 9));
    let root_angular_velocity = vec3(take(&mut rest, 3));
    let q = JointAngles::<N>::from_slice(take(&mut rest, 2 * (N - 1)))
        .map_err(|e| core_error("inputs q", e))?;
    let phi = array_of::<N>(take(&mut rest, N));
    let theta = array_of::<N>(take(&mut rest, N));
    let dt = take(&mut rest, 1).first().copied().unwrap_or(f64::NAN);
    let setpoint = PoseSetpoint {
        position: vec3(take(&mut rest, 3)),
        velocity: vec3(take(&mut rest, 3)),
        attitude: mat3(take(&mut rest, 9)),
        angular_velocity: vec3(take(&mut rest, 3)),
        external_force_world: Vector3::zeros(),
        external_torque_cog: Vector3::zeros(),
    };
    let estimate = RobotEstimate {
        root_position,
        root_velocity,
        root_attitude,
        root_angular_velocity,
        q,
        phi,
        theta,
    };
    let out = controller
        .step(&estimate, &setpoint, &[Vector3::zeros(); N], dt)
        .map_err(|e| core_error("FlightController.step_into", e))?;
    let status = STATUS_NAMES
        .iter()
        .position(|s| *s == out.report.status.as_str())
        .unwrap_or(STATUS_NAMES.len()) as f64;
    let values = out
        .command
        .lambda
        .iter()
        .chain(out.command.phi.iter())
        .chain(out.command.theta.iter())
        .copied()
        .chain([
            out.report.residual,
            status,
            out.report.thrust_gap,
            f64::from(u8::from(out.report.sr_damping.is_some())),
        ])
        .chain(out.state.position.iter().copied());
    for (o, v) in outputs.iter_mut().zip(values) {
        *o = v;
    }
    Ok(())
}

fn layout_dict<'py>(
    py: Python<'py>,
    fields: &[(&'static str, usize)],
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let dict = pyo3::types::PyDict::new(py);
    let mut start = 0;
    for (name, len) in fields {
        dict.set_item(*name, (start, start + len))?;
        start += len;
    }
    Ok(dict)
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

    /// One control step without per-call conversion (issue 19): reads the estimate, dt and the
    /// setpoint from the float64 array `inputs` and writes λ, φ, θ, the residual, the status
    /// code, the thrust gap, whether Alg. 1 engaged and the CoG position into the float64 array
    /// `outputs`, both 1-D and contiguous, laid out as [`Self::input_layout`] /
    /// [`Self::output_layout`] say (`aerolink.dragon.StepBuffers` names the parts). The same
    /// step as [`Self::step`] (no external or internal wrench); the status code indexes
    /// `STATUS_NAMES`.
    fn step_into(
        &mut self,
        inputs: PyReadonlyArray1<'_, f64>,
        mut outputs: PyReadwriteArray1<'_, f64>,
    ) -> PyResult<()> {
        let inputs = inputs.as_slice().map_err(|e| {
            PyValueError::new_err(format!("inputs: {e} (a contiguous float64 array)"))
        })?;
        let outputs = outputs.as_slice_mut().map_err(|e| {
            PyValueError::new_err(format!("outputs: {e} (a contiguous float64 array)"))
        })?;
        with_flight!(&mut self.inner, c => step_into_n(c, inputs, outputs))
    }

    /// The input buffer of [`Self::step_into`]: field name → (start, stop) indices.
    fn input_layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let n = with_flight!(&self.inner, c => links_of(c));
        layout_dict(py, &input_fields(n))
    }

    /// The output buffer of [`Self::step_into`]: field name → (start, stop) indices.
    fn output_layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let n = with_flight!(&self.inner, c => links_of(c));
        layout_dict(py, &output_fields(n))
    }

    /// The names of [`Self::step_into`]'s status codes, in order.
    #[classattr]
    #[allow(non_snake_case)] // reason: a Python class constant
    fn STATUS_NAMES() -> Vec<&'static str> {
        STATUS_NAMES.to_vec()
    }

    /// Clears integrators, warm start and hysteresis.
    fn reset(&mut self) {
        with_flight!(&mut self.inner, c => c.reset())
    }
}
