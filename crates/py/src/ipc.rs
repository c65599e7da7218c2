//! `aerolink.sim` over iceoryx2: publish pose setpoints to a running robot (`aerolink serve`,
//! service `aerolink/<robot>/setpoint`) and receive them (a monitor, or a test), with the
//! message layout of `aerolink_core::messages::PoseSetpointMsg` (eq. 23–29 setpoint fields).
//! `aerolink.sim.publish_setpoint` (Python) keeps one [`SetpointSender`] per robot name alive:
//! samples of a dropped publisher are lost to its subscribers, and the receiver's gate wants
//! increasing sequence numbers. The RVM bar's equivalents ([`RvmSetpointSender`],
//! [`RvmSetpointReceiver`]) use `aerolink/<robot>/rvm-setpoint` (`aerolink serve rvm-…`) with
//! the layout of `aerolink_core::messages::RvmSetpoint`.

use std::time::Duration;

use aerolink_core::control::pose::{PoseSetpoint, ROTATION_TOLERANCE};
use aerolink_core::messages::{
    MessageHeader, MessageKind, PoseSetpointMsg, RvmSetpoint, MAX_MODES, MAX_MODULES,
};
use aerolink_core::multilink::JointAngles;
use aerolink_ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber};
use aerolink_ipc::{RvmSetpointPublisher, RvmSetpointSubscriber};
use nalgebra::Matrix3;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array1, choice, fixed, mat3_or, real_array, shape_text, vec3_or_zero};
use crate::dragon::core_error;

fn ipc_error(e: aerolink_ipc::IpcError) -> PyErr {
    PyRuntimeError::new_err(format!("iceoryx2: {e}"))
}

/// `timeout` \[s\] as a duration: finite and ≥ 0.
fn timeout_arg(timeout: f64) -> PyResult<Duration> {
    if timeout.is_finite() && timeout >= 0.0 {
        Ok(Duration::from_secs_f64(timeout))
    } else {
        Err(PyValueError::new_err(format!(
            "timeout: must be a number >= 0 [s], got {timeout}"
        )))
    }
}

fn robot_name(robot: &str) -> PyResult<()> {
    aerolink_ipc::check_robot_name(robot).map_err(|e| PyValueError::new_err(format!("robot: {e}")))
}

/// Builds and validates a setpoint message for the quad (4 links).
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn message(
    position: &Bound<'_, PyAny>,
    attitude: Option<&Bound<'_, PyAny>>,
    velocity: Option<&Bound<'_, PyAny>>,
    angular_velocity: Option<&Bound<'_, PyAny>>,
    joints: Option<&Bound<'_, PyAny>>,
    sequence: u64,
) -> PyResult<PoseSetpointMsg> {
    let setpoint = PoseSetpoint {
        position: nalgebra::Vector3::from(fixed::<3>(position, "position")?),
        velocity: vec3_or_zero(velocity, "velocity")?,
        attitude: mat3_or(attitude, "attitude", Matrix3::identity())?,
        angular_velocity: vec3_or_zero(angular_velocity, "angular_velocity")?,
        ..PoseSetpoint::default()
    };
    let r = &setpoint.attitude;
    let orthogonality = (r.transpose() * r - Matrix3::identity()).norm();
    if orthogonality > ROTATION_TOLERANCE || (r.determinant() - 1.0).abs() > ROTATION_TOLERANCE {
        return Err(PyValueError::new_err(format!(
            "attitude: not a rotation matrix (‖RᵀR − I‖ = {orthogonality:.2e}, det = {:.6})",
            r.determinant()
        )));
    }
    let mut msg = PoseSetpointMsg::from_pose_setpoint::<4>(&setpoint, sequence, monotonic_ns());
    if let Some(j) = joints {
        if !j.is_none() {
            let q = JointAngles::<4>::from_slice(&fixed::<6>(j, "joints")?)
                .map_err(|e| core_error("joints", e))?;
            msg.set_joint_targets(&q)
                .map_err(|e| core_error("joints", e))?;
        }
    }
    msg.validate()
        .map_err(|e| core_error("setpoint rejected before sending", e))?;
    Ok(msg)
}

/// Publisher of pose setpoints on `aerolink/<robot>/setpoint` (iceoryx2, zero-copy shared
/// memory, no broker). Sequence numbers count up from 1; timestamps are CLOCK_MONOTONIC.
#[pyclass(module = "aerolink.sim", unsendable)]
pub struct SetpointSender {
    node: IpcNode,
    publisher: SetpointPublisher,
    robot: String,
    sequence: u64,
}

#[pymethods]
impl SetpointSender {
    /// `robot`: the robot name of `aerolink serve --name` (letters, digits, `-`, `_`);
    /// `delivery`: `"latest"` (never wait, drop when the receiver is full) or `"reliable"`
    /// (wait up to 1 s for the receiver).
    #[new]
    #[pyo3(signature = (robot="quad", delivery="latest"))]
    fn new(robot: &str, delivery: &str) -> PyResult<Self> {
        robot_name(robot)?;
        let delivery = match choice(delivery, "delivery", &["latest", "reliable"])? {
            "reliable" => Delivery::Reliable,
            _ => Delivery::Latest,
        };
        let node = IpcNode::new("py-send").map_err(ipc_error)?;
        let publisher = SetpointPublisher::new(&node, robot, delivery).map_err(ipc_error)?;
        Ok(Self {
            node,
            publisher,
            robot: robot.to_string(),
            sequence: 0,
        })
    }

    /// Sends a CoG setpoint: `position` (world, m), `attitude` {W}R_{CoG}^des (3, 3, default
    /// level), `velocity` [m/s], `angular_velocity` [rad/s], joint targets `joints` (6,) \[rad\].
    /// Returns the number of receivers it reached.
    #[pyo3(signature = (position, attitude=None, *, velocity=None, angular_velocity=None, joints=None))]
    fn publish(
        &mut self,
        position: &Bound<'_, PyAny>,
        attitude: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
        joints: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let msg = message(
            position,
            attitude,
            velocity,
            angular_velocity,
            joints,
            self.sequence + 1,
        )?;
        let delivered = self.publisher.publish(&msg).map_err(ipc_error)?;
        self.sequence += 1;
        Ok(delivered)
    }

    /// Number of subscribers connected (a running `aerolink serve`).
    #[getter]
    fn subscribers(&self) -> usize {
        self.publisher.subscribers()
    }

    /// Sequence number of the last message sent.
    #[getter]
    fn sequence(&self) -> u64 {
        self.sequence
    }

    /// The robot name.
    #[getter]
    fn robot(&self) -> &str {
        &self.robot
    }

    /// Removes the iceoryx2 resources of dead processes; returns how many.
    fn cleanup_dead_nodes(&self) -> u64 {
        self.node.cleanup_dead_nodes()
    }
}

/// Receiver of pose setpoints on `aerolink/<robot>/setpoint` (what a robot sees).
#[pyclass(module = "aerolink.sim", unsendable)]
pub struct SetpointReceiver {
    _node: IpcNode,
    subscriber: SetpointSubscriber,
}

#[pymethods]
impl SetpointReceiver {
    /// A subscriber for `robot`.
    #[new]
    #[pyo3(signature = (robot="quad"))]
    fn new(robot: &str) -> PyResult<Self> {
        robot_name(robot)?;
        let node = IpcNode::new("py-receive").map_err(ipc_error)?;
        let subscriber = SetpointSubscriber::new(&node, robot).map_err(ipc_error)?;
        Ok(Self {
            _node: node,
            subscriber,
        })
    }

    /// The next setpoint within `timeout` \[s\] as a dict (`sequence`, `timestamp_ns`,
    /// `position`, `velocity`, `attitude_wxyz`, `angular_velocity`, `joints` or None), or
    /// None when nothing arrived.
    #[pyo3(signature = (timeout=1.0))]
    fn receive(&self, py: Python<'_>, timeout: f64) -> PyResult<Option<Py<PyDict>>> {
        let Some(m) = self
            .subscriber
            .receive_timeout(timeout_arg(timeout)?)
            .map_err(ipc_error)?
        else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("sequence", m.header.sequence)?;
        d.set_item("timestamp_ns", m.header.timestamp_ns)?;
        d.set_item("link_count", m.link_count)?;
        d.set_item("position", array1(py, &m.position))?;
        d.set_item("velocity", array1(py, &m.velocity))?;
        d.set_item("attitude_wxyz", array1(py, &m.attitude))?;
        d.set_item("angular_velocity", array1(py, &m.angular_velocity))?;
        let joints = m
            .joint_targets::<4>()
            .map_err(|e| core_error("joints", e))?
            .map(|q| {
                let mut v = [0.0; 6];
                q.write_slice(&mut v);
                array1(py, &v)
            });
        d.set_item("joints", joints)?;
        Ok(Some(d.unbind()))
    }
}

/// A 1-D input of 0..=`max` elements copied into a fixed array; returns it and the count.
fn short_vector<const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    min: usize,
) -> PyResult<([f64; N], u32)> {
    let a = real_array(obj, name)?;
    if a.shape.len() != 1 || a.data.len() < min || a.data.len() > N {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (n,) with {min} <= n <= {N}, got {}",
            shape_text(&a.shape)
        )));
    }
    let mut out = [0.0; N];
    out[..a.data.len()].copy_from_slice(&a.data);
    Ok((out, a.data.len() as u32))
}

/// Publisher of RVM setpoints on `aerolink/<robot>/rvm-setpoint` (`aerolink serve rvm-…`;
/// iceoryx2, no broker). Sequence numbers count up from 1; timestamps are CLOCK_MONOTONIC.
#[pyclass(module = "aerolink.sim", unsendable)]
pub struct RvmSetpointSender {
    _node: IpcNode,
    publisher: RvmSetpointPublisher,
    sequence: u64,
}

#[pymethods]
impl RvmSetpointSender {
    /// `robot`: the name of `aerolink serve rvm-… --name`; `delivery`: `"latest"` or
    /// `"reliable"` (as [`SetpointSender`]).
    #[new]
    #[pyo3(signature = (robot="bar", delivery="latest"))]
    fn new(robot: &str, delivery: &str) -> PyResult<Self> {
        robot_name(robot)?;
        let delivery = match choice(delivery, "delivery", &["latest", "reliable"])? {
            "reliable" => Delivery::Reliable,
            _ => Delivery::Latest,
        };
        let node = IpcNode::new("py-rvm-send").map_err(ipc_error)?;
        let publisher = RvmSetpointPublisher::new(&node, robot, delivery).map_err(ipc_error)?;
        Ok(Self {
            _node: node,
            publisher,
            sequence: 0,
        })
    }

    /// Sends a setpoint: `thrust_feedforward` (one per module) \[N\], `modal_target` (up to 8
    /// modal coordinates, deviations from the equilibrium), `gain_scale` ∈ \[0, 1\] of the LQR.
    /// Checked before sending (`ValueError` naming the field). Returns the receivers reached.
    #[pyo3(signature = (thrust_feedforward, modal_target=None, *, gain_scale=1.0))]
    fn publish(
        &mut self,
        thrust_feedforward: &Bound<'_, PyAny>,
        modal_target: Option<&Bound<'_, PyAny>>,
        gain_scale: f64,
    ) -> PyResult<usize> {
        let (ff, modules) =
            short_vector::<MAX_MODULES>(thrust_feedforward, "thrust_feedforward", 1)?;
        let (target, modes) = match modal_target {
            Some(t) if !t.is_none() => short_vector::<MAX_MODES>(t, "modal_target", 0)?,
            _ => ([0.0; MAX_MODES], 0),
        };
        let msg = RvmSetpoint {
            header: MessageHeader::new(MessageKind::RvmSetpoint, self.sequence + 1, monotonic_ns()),
            module_count: modules,
            mode_count: modes,
            thrust_feedforward: ff,
            modal_target: target,
            gain_scale,
            ..RvmSetpoint::default()
        };
        msg.validate()
            .map_err(|e| core_error("RVM setpoint rejected before sending", e))?;
        let delivered = self.publisher.publish(&msg).map_err(ipc_error)?;
        self.sequence += 1;
        Ok(delivered)
    }

    /// Number of subscribers connected (a running `aerolink serve rvm-…`).
    #[getter]
    fn subscribers(&self) -> usize {
        self.publisher.subscribers()
    }

    /// Sequence number of the last message sent.
    #[getter]
    fn sequence(&self) -> u64 {
        self.sequence
    }
}

/// Receiver of RVM setpoints on `aerolink/<robot>/rvm-setpoint` (what the bar sees).
#[pyclass(module = "aerolink.sim", unsendable)]
pub struct RvmSetpointReceiver {
    _node: IpcNode,
    subscriber: RvmSetpointSubscriber,
}

#[pymethods]
impl RvmSetpointReceiver {
    /// A subscriber for `robot`.
    #[new]
    #[pyo3(signature = (robot="bar"))]
    fn new(robot: &str) -> PyResult<Self> {
        robot_name(robot)?;
        let node = IpcNode::new("py-rvm-receive").map_err(ipc_error)?;
        let subscriber = RvmSetpointSubscriber::new(&node, robot).map_err(ipc_error)?;
        Ok(Self {
            _node: node,
            subscriber,
        })
    }

    /// The next setpoint within `timeout` \[s\] as a dict (`sequence`, `timestamp_ns`,
    /// `thrust_feedforward`, `modal_target`, `gain_scale`), or None.
    #[pyo3(signature = (timeout=1.0))]
    fn receive(&self, py: Python<'_>, timeout: f64) -> PyResult<Option<Py<PyDict>>> {
        let Some(m) = self
            .subscriber
            .receive_timeout(timeout_arg(timeout)?)
            .map_err(ipc_error)?
        else {
            return Ok(None);
        };
        let modules = (m.module_count as usize).min(MAX_MODULES);
        let modes = (m.mode_count as usize).min(MAX_MODES);
        let d = PyDict::new(py);
        d.set_item("sequence", m.header.sequence)?;
        d.set_item("timestamp_ns", m.header.timestamp_ns)?;
        d.set_item(
            "thrust_feedforward",
            array1(py, &m.thrust_feedforward[..modules]),
        )?;
        d.set_item("modal_target", array1(py, &m.modal_target[..modes]))?;
        d.set_item("gain_scale", m.gain_scale)?;
        Ok(Some(d.unbind()))
    }
}

/// Adds the IPC classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SetpointSender>()?;
    m.add_class::<SetpointReceiver>()?;
    m.add_class::<RvmSetpointSender>()?;
    m.add_class::<RvmSetpointReceiver>()?;
    Ok(())
}
