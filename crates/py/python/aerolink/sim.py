"""The flight simulator (rapier3d) with the core controller.

:func:`run` flies one scenario (``"hover"``, ``"transform"`` (Fig. 12), ``"vertical-rhombus"``
(Fig. 6(c)/15), ``"disturbance"``) with the ``"proposed"`` or ``"conventional"`` controller and
returns a :class:`SimResult` with the metrics and numpy time series at the control rate;
``mcap=PATH`` also writes a Foxglove-ready MCAP log. :func:`scenarios` lists the scenarios.
``roll_inertia=I`` gives every gimbal the roll inertia I_phi [kg m^2] (DRAGON (13), (15); the
inertia distal to the roll joint about its axis, world and controller alike);
:func:`roll_inertia_range` is ``(min, max, own)`` of the quad.

:func:`run_manipulation` runs a grasp (``"grasp-box"``, ``"grasp-cylinder"``: thrust grasp, Alg. 2
mass estimation, transport) or plate-pushing scenario (``"push-plate-side"``,
``"push-plate-bottom"``: eq. 169-177 with the whole-body planner) and returns its summary as a
dict, the keys of ``aerolink sim <scenario> --json``; :func:`manipulation_scenarios` lists them.

For another engine (``aerolink.mujoco``): :class:`ScenarioRig` is a flight scenario without its
physics (initial state, setpoint, joint trajectory, push, the sensor model with its seed, the
actuator models, the metrics: the rapier run's own code); :func:`open_loop_hover` holds the hover
allocation open loop in rapier.

Over iceoryx2 (service ``aerolink/<robot>/setpoint``, the one ``aerolink serve`` listens on):
:func:`publish_setpoint` sends one pose setpoint, :class:`SetpointSender` a stream (sequence
numbers and monotonic timestamps filled in), :class:`SetpointReceiver` receives them. For the
RVM bar (``aerolink serve rvm-…``, service ``aerolink/<robot>/rvm-setpoint``):
:class:`RvmSetpointSender` (thrust feed-forward per module, modal targets, LQR gain scale) and
:class:`RvmSetpointReceiver`.
"""

import time as _time

from ._aerolink import (
    MAX_OBJECT_MASS,
    RvmSetpointReceiver,
    RvmSetpointSender,
    SetpointReceiver,
    SetpointSender,
    ScenarioRig,
    SimResult,
    manipulation_scenarios,
    open_loop_hover,
    roll_inertia_range,
    run,
    run_manipulation,
    scenarios,
)

_senders = {}


def publish_setpoint(position, attitude=None, *, robot="quad", velocity=None, angular_velocity=None, joints=None, wait=0.0):
    """Send one pose setpoint to ``robot`` over iceoryx2 (``aerolink/<robot>/setpoint``).

    ``position`` [m] world, ``attitude`` {W}R_{CoG}^des (3, 3; default level), ``velocity``
    [m/s], ``angular_velocity`` [rad/s], joint targets ``joints`` (6,) [rad] (the setpoint of
    eq. 23-29). Waits up to ``wait`` [s] for a subscriber. Returns the number of receivers
    reached. One :class:`SetpointSender` per robot name is kept for the life of the process, so
    sequence numbers keep increasing across calls and sent samples stay valid.
    """
    sender = _senders.get(robot)
    if sender is None:
        sender = _senders[robot] = SetpointSender(robot)
    if not (wait >= 0.0 and wait < float("inf")):
        raise ValueError(f"wait: must be a number >= 0 [s], got {wait}")
    deadline = _time.monotonic() + wait
    while sender.subscribers == 0 and _time.monotonic() < deadline:
        _time.sleep(0.005)
    return sender.publish(position, attitude, velocity=velocity, angular_velocity=angular_velocity, joints=joints)


__all__ = [
    "MAX_OBJECT_MASS",
    "RvmSetpointReceiver",
    "RvmSetpointSender",
    "SetpointReceiver",
    "SetpointSender",
    "ScenarioRig",
    "SimResult",
    "manipulation_scenarios",
    "open_loop_hover",
    "publish_setpoint",
    "roll_inertia_range",
    "run",
    "run_manipulation",
    "scenarios",
]
