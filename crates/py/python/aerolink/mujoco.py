"""MuJoCo as a second physics engine for the MJCF that ``aerolink dragon export --format mjcf``
writes (optional extra: ``pip install ./crates/py[mujoco]``).

This first part checks the exported model and flies it open loop; the closed-loop scenarios with
the core's ``FlightController`` (issue 14, item 3) are not written yet.

:func:`load` reads an exported MJCF; :func:`mass_properties` gives the total mass, the CoG in
the root-link frame and the composite inertia about the CoG in root-link axes at a configuration
(joint angles q in the paper's order, gimbal angles phi, theta), to compare with the core's
kinematics (DRAGON (127)); :func:`open_loop_hover` holds constant thrusts, gimbal and joint
targets for a time and returns the root drift and the steps per second.
"""

import time as _time

import numpy as _np

try:
    import mujoco as _mujoco
except ImportError as _e:  # pragma: no cover
    raise ImportError("aerolink.mujoco needs the mujoco package: pip install ./crates/py[mujoco]") from _e


def load(path):
    """The ``mujoco.MjModel`` of an MJCF file exported by aerolink."""
    return _mujoco.MjModel.from_xml_path(str(path))


def _links(model):
    n = 0
    while _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_BODY, f"link{n + 1}") >= 0:
        n += 1
    return n


def _set_configuration(model, data, q, phi, theta):
    n = _links(model)
    q = _np.asarray(q, dtype=float)
    if q.shape != (2 * (n - 1),):
        raise ValueError(f"q: expected {2 * (n - 1)} joint angles, got shape {q.shape}")
    phi = _np.zeros(n) if phi is None else _np.asarray(phi, dtype=float)
    theta = _np.zeros(n) if theta is None else _np.asarray(theta, dtype=float)
    values = {}
    for i in range(1, n):
        values[f"joint{i}_pitch"] = q[2 * (i - 1)]
        values[f"joint{i}_yaw"] = q[2 * (i - 1) + 1]
    for i in range(1, n + 1):
        values[f"gimbal{i}_roll"] = phi[i - 1]
        values[f"gimbal{i}_pitch"] = theta[i - 1]
    for name, v in values.items():
        j = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ValueError(f"joint {name}: not in the model")
        data.qpos[model.jnt_qposadr[j]] = v
    return values


def mass_properties(model, q, phi=None, theta=None):
    """``(mass, cog, inertia)`` of the whole robot at (q, phi, theta): mass [kg], CoG in the
    root-link frame [m] (3,), inertia about the CoG in root-link axes [kg m^2] (3, 3), summed
    from MuJoCo's body frames after ``mj_forward`` (parallel-axis theorem)."""
    data = _mujoco.MjData(model)
    _set_configuration(model, data, q, phi, theta)
    _mujoco.mj_forward(model, data)
    root = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_BODY, "link1")
    r0 = data.xmat[root].reshape(3, 3)
    p0 = data.xpos[root]
    masses = model.body_mass[1:]
    mass = masses.sum()
    pos = data.xipos[1:]
    cog_world = (masses[:, None] * pos).sum(axis=0) / mass
    inertia = _np.zeros((3, 3))
    for b in range(1, model.nbody):
        r = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - cog_world
        inertia += r @ _np.diag(model.body_inertia[b]) @ r.T
        inertia += model.body_mass[b] * (d @ d * _np.eye(3) - _np.outer(d, d))
    return mass, r0.T @ (cog_world - p0), r0.T @ inertia @ r0


def open_loop_hover(model, q, thrust, phi=None, theta=None, duration=0.5, root_attitude=None):
    """Holds the thrusts ``thrust`` [N] and the gimbal/joint servo targets (phi, theta, q) for
    ``duration`` [s] from rest (root link at its MJCF start pose, turned by ``root_attitude``
    (3, 3) if given) and returns a dict: ``drift`` (root position change [m], (3,)),
    ``tilt`` (root attitude change [rad]), ``steps`` and ``steps_per_second`` (wall clock)."""
    data = _mujoco.MjData(model)
    values = _set_configuration(model, data, q, phi, theta)
    if root_attitude is not None:
        quat = _np.zeros(4)
        _mujoco.mju_mat2Quat(quat, _np.asarray(root_attitude, dtype=float).reshape(9))
        data.qpos[3:7] = quat
    thrust = _np.asarray(thrust, dtype=float)
    for a in range(model.nu):
        name = _mujoco.mj_id2name(model, _mujoco.mjtObj.mjOBJ_ACTUATOR, a)
        if name.startswith("thrust"):
            data.ctrl[a] = thrust[int(name[len("thrust"):]) - 1]
        else:
            data.ctrl[a] = values[name]
    _mujoco.mj_forward(model, data)
    p_start = data.qpos[:3].copy()
    q_start = data.qpos[3:7].copy()
    steps = int(round(duration / model.opt.timestep))
    t0 = _time.perf_counter()
    for _ in range(steps):
        _mujoco.mj_step(model, data)
    wall = _time.perf_counter() - t0
    dq = _np.zeros(3)
    _mujoco.mju_subQuat(dq, data.qpos[3:7], q_start)
    return {
        "drift": data.qpos[:3] - p_start,
        "tilt": float(_np.linalg.norm(dq)),
        "steps": steps,
        "steps_per_second": steps / wall if wall > 0 else float("inf"),
    }


__all__ = ["load", "mass_properties", "open_loop_hover"]
