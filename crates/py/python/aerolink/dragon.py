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
    "StepBuffers",
]


class StepBuffers:
    """Preallocated buffers for :meth:`FlightController.step_into`: one float64 array of inputs
    and one of outputs, with named numpy views into them (``buffers.inp.root_position``,
    ``buffers.inp.root_attitude`` (3, 3), ``buffers.inp.dt`` (1,), ...; ``buffers.out.lambda_``,
    ``buffers.out.phi``, ``buffers.out.status`` (1,), ...). Write the views in place (``[:] =``),
    call ``controller.step_into(buffers.inputs, buffers.outputs)``, read the output views: no
    array is converted or allocated per call. The attitudes start as identities, dt as 0.025 s.
    """

    def __init__(self, controller: "FlightController"):
        import types

        import numpy as np

        layouts = (controller.input_layout(), controller.output_layout())
        self.inputs, self.outputs = (
            np.zeros(max(stop for _, stop in layout.values())) for layout in layouts
        )
        self.inp = types.SimpleNamespace()
        self.out = types.SimpleNamespace()
        for buffer, layout, names in (
            (self.inputs, layouts[0], self.inp),
            (self.outputs, layouts[1], self.out),
        ):
            for name, (start, stop) in layout.items():
                view = buffer[start:stop]
                if stop - start == 9:
                    view = view.reshape(3, 3)
                setattr(names, name, view)
        self.inp.root_attitude[:] = np.eye(3)
        self.inp.attitude_des[:] = np.eye(3)
        self.inp.dt[0] = 0.025
        self.status_names = list(controller.STATUS_NAMES)

    def status(self) -> str:
        """The allocation status of the last :meth:`FlightController.step_into`."""
        code = int(self.out.status[0])
        return self.status_names[code] if 0 <= code < len(self.status_names) else "unknown"
