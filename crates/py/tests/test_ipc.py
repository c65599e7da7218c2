"""aerolink.sim over iceoryx2: a setpoint published from Python arrives at a subscriber of the
same service with the given position, attitude (as a quaternion, compared with one computed
here), joint targets and increasing sequence numbers; invalid setpoints are refused before
anything is sent."""

import os

import numpy as np
import pytest

from aerolink import dragon, sim


def quaternion_wxyz(r):
    """Rotation matrix → unit quaternion [w, x, y, z] (Shepperd, w ≥ 0)."""
    w = np.sqrt(max(0.0, 1 + np.trace(r))) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return np.array([w, x, y, z])


@pytest.fixture()
def robot_name():
    return f"pytest-{os.getpid()}"


def test_setpoints_arrive_in_order_with_their_values(robot_name):
    receiver = sim.SetpointReceiver(robot_name)
    sender = sim.SetpointSender(robot_name, delivery="reliable")
    assert sender.subscribers == 1
    attitude = dragon.rpy_rotation(0.1, -0.2, 0.3)
    joints = np.array([0.0, 1.5, 0.0, 1.5, 0.0, 1.5])
    assert sender.publish([0.1, 0.2, 1.0], attitude, joints=joints) == 1
    assert sender.publish([0.3, 0.2, 1.0]) == 1
    first, second = receiver.receive(1.0), receiver.receive(1.0)
    assert (first["sequence"], second["sequence"]) == (1, 2)
    assert second["timestamp_ns"] >= first["timestamp_ns"] > 0
    np.testing.assert_allclose(first["position"], [0.1, 0.2, 1.0])
    q = first["attitude_wxyz"]
    q = q if q[0] >= 0 else -q
    np.testing.assert_allclose(q, quaternion_wxyz(attitude), atol=1e-12)
    np.testing.assert_allclose(first["joints"], joints)
    assert second["joints"] is None
    np.testing.assert_allclose(second["attitude_wxyz"], [1, 0, 0, 0])
    assert receiver.receive(0.05) is None


def test_publish_setpoint_one_shot(robot_name):
    receiver = sim.SetpointReceiver(robot_name)
    assert sim.publish_setpoint([0.0, 0.0, 1.5], robot=robot_name, wait=1.0) == 1
    m = receiver.receive(1.0)
    np.testing.assert_allclose(m["position"], [0.0, 0.0, 1.5])


def test_invalid_setpoints_are_refused(robot_name):
    sender = sim.SetpointSender(robot_name)
    with pytest.raises(ValueError, match="position"):
        sender.publish([np.nan, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"attitude: expected shape \(3, 3\)"):
        sender.publish([0, 0, 1], np.eye(2))
    with pytest.raises(ValueError, match="rotation|quaternion|attitude"):
        sender.publish([0, 0, 1], 3 * np.eye(3))
    with pytest.raises(ValueError, match="joints"):
        sender.publish([0, 0, 1], joints=np.zeros(4))
    with pytest.raises(ValueError, match="robot"):
        sim.SetpointSender("no/slashes")
    assert sender.sequence == 0


def test_publish_setpoint_keeps_counting(robot_name):
    receiver = sim.SetpointReceiver(robot_name)
    sim.publish_setpoint([0.0, 0.0, 1.0], robot=robot_name, wait=1.0)
    sim.publish_setpoint([0.0, 0.0, 1.2], robot=robot_name)
    a, b = receiver.receive(1.0), receiver.receive(1.0)
    assert b["sequence"] == a["sequence"] + 1
    with pytest.raises(ValueError, match="wait"):
        sim.publish_setpoint([0.0, 0.0, 1.0], robot=robot_name, wait=-1.0)
