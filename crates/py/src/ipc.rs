//! `aerolink.sim` over iceoryx2: publish pose setpoints to a running robot (`aerolink serve`,
//! service `aerolink/<robot>/setpoint`) and receive them (a monitor, or a test), with the
//! message layout of `aerolink_core::messages::PoseSetpointMsg` (eq. 23–29 setpoint fields).
//! `aerolink.sim.publish_setpoint` (Python) keeps one [`SetpointSender`] per robot name alive:
//! samples of a dropped publisher are lost to its subscribers, and the receiver's gate wants
//! increasing sequence numbers.

use std::time::Duration;

use aerolink_core::control::pose::{PoseSetpoint, ROTATION_TOLERANCE};
use aerolink_core::messages::PoseSetpointMsg;
use aerolink_core::multilink::JointAngles;
use aerolink_ipc::{monotonic_ns, Delivery, IpcNode, SetpointPublisher, SetpointSubscriber};
use nalgebra::Matrix3;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array1, choice, fixed, mat3_or, vec3_or_zero};
use crate::dragon::core_error;

fn ipc_error(e: aerolink_ipc::IpcError) -> PyErr {
    PyRuntimeError::new_err(format!("iceoryx2: {e}"))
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
        if !(timeout.is_finite() && timeout >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "timeout: must be a number >= 0 [s], got {timeout}"
            )));
        }
        let Some(m) = self
            .subscriber
            .receive_timeout(Duration::from_secs_f64(timeout))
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

/// Adds the IPC classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SetpointSender>()?;
    m.add_class::<SetpointReceiver>()?;
    Ok(())
}
