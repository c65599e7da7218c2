"""aerolink.sim's RVM setpoints over iceoryx2 (aerolink/<robot>/rvm-setpoint, the service of
``aerolink serve rvm-…``): what Python publishes arrives with its values and increasing
sequence numbers; invalid setpoints are refused before anything is sent."""

import os

import numpy as np
import pytest

from aerolink import sim


@pytest.fixture()
def robot_name():
    return f"pytest-rvm-{os.getpid()}"


def test_rvm_setpoints_arrive_with_their_values(robot_name):
    receiver = sim.RvmSetpointReceiver(robot_name)
    sender = sim.RvmSetpointSender(robot_name, delivery="reliable")
    assert sender.subscribers == 1
    assert sender.publish([3.0, 2.0], [0.01, -0.02], gain_scale=0.5) == 1
    assert sender.publish(np.array([1.0, 4.0])) == 1
    first, second = receiver.receive(1.0), receiver.receive(1.0)
    assert (first["sequence"], second["sequence"]) == (1, 2)
    np.testing.assert_array_equal(first["thrust_feedforward"], [3.0, 2.0])
    np.testing.assert_array_equal(first["modal_target"], [0.01, -0.02])
    assert first["gain_scale"] == 0.5
    assert second["modal_target"].shape == (0,)
    assert second["gain_scale"] == 1.0
    assert receiver.receive(0.05) is None


def test_invalid_rvm_setpoints_are_refused(robot_name):
    sender = sim.RvmSetpointSender(robot_name)
    with pytest.raises(ValueError, match="gain_scale"):
        sender.publish([1.0, 1.0], gain_scale=1.5)
    with pytest.raises(ValueError, match="thrust"):
        sender.publish([np.nan, 1.0])
    with pytest.raises(ValueError, match="thrust_feedforward"):
        sender.publish(np.zeros(9))
    with pytest.raises(ValueError, match="modal_target"):
        sender.publish([1.0], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="robot"):
        sim.RvmSetpointSender("no/slashes")
    assert sender.sequence == 0
