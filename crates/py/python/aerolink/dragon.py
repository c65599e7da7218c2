"""DRAGON-type multilink aerial robots (DRAGON paper, Zhao, Okada, Inaba, IJRR 2022).

The classes wrap the Rust core that flies the robot (``aerolink-core``):

* :class:`Robot` -- the model (``Robot.quad()`` is the paper's quad), forward kinematics with
  the CoG frame, I_Sigma (eq. 127), rotor positions, u_i, v_i and Q (eq. 1-4), allocation
  (eq. 31-32, 45-76), feasibility f_min, tau_min (eq. 5-10, 77-81) and the maximum grasp
  contact force (eq. 98-102).
* :class:`PoseController` -- conventional (eq. 23-30) or splitted (eq. 40-44) pose control.
* :class:`FlightController` -- the full control step: kinematics -> pose control -> allocation.

Joint vectors are ``[pitch_1, yaw_1, ..., pitch_{N-1}, yaw_{N-1}]`` [rad]; wrenches are
``[fx, fy, fz, tx, ty, tz]`` in the CoG frame [N, N m]. Thrusts are returned as ``lambda_``
(``lambda`` is a Python keyword).
"""

from ._aerolink import (
    Allocation,
    ContactForce,
    Feasibility,
    FlightController,
    Kinematics,
    PoseController,
    Robot,
    Step,
    Wrenches,
    fig6c_attitude,
    normal_form,
    rpy_rotation,
)

__all__ = [
    "Allocation",
    "ContactForce",
    "Feasibility",
    "FlightController",
    "Kinematics",
    "PoseController",
    "Robot",
    "Step",
    "Wrenches",
    "fig6c_attitude",
    "normal_form",
    "rpy_rotation",
]
