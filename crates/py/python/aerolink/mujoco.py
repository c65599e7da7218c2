"""MuJoCo as a second physics engine for the MJCF that ``aerolink dragon export --format mjcf``
writes (optional extra: ``pip install ./crates/py[mujoco]``).

:func:`closed_loop` flies the exported model in MuJoCo with the core's controller (the wheel's
``aerolink.dragon.FlightController``) at the control rate with a zero-order hold, on the true
state (no sensor noise, no latency: *not* ``aerolink.sim``'s sensor model), holding the start CoG
position and an attitude, and returns the summary keys of ``aerolink.sim.run`` it can compute.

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


def _attitude_error(r, r_des):
    """e_R = (R_des^T R - R^T R_des)^vee / 2 (the core's ``attitude_error``) [rad]."""
    m = r_des.T @ r - r.T @ r_des
    return 0.5 * _np.array([m[2, 1], m[0, 2], m[1, 0]])


def closed_loop(model, controller, q, attitude=None, duration=5.0, rate=40.0, settle_time=2.0,
                max_distance=100.0, max_angular_rate=100.0):
    """Flies ``model`` (an exported MJCF) with ``controller`` (``aerolink.dragon.FlightController``)
    in the joint pose ``q``, holding the start CoG position and the CoG attitude ``attitude``
    {W}R_{CoG} (3, 3; default level; the root link starts in it, the CoG frame having the root
    link's axes). The controller runs every ``1/rate`` s on the true state, its thrusts and gimbal
    angles held until the next update (the joints hold ``q``). Divergence: the root farther than
    ``max_distance`` [m] from its start or an angular rate above ``max_angular_rate`` [rad/s]
    (``aerolink.sim``'s defaults). Returns a dict: ``outcome`` (``completed``,
    ``diverged: …`` or ``controller failed: …``), ``diverged`` (time or None), ``rms_e_r`` and ``rms_e_R`` per axis after
    ``settle_time`` [m, rad], ``gimbal_rate_rms`` [rad/s], ``steps``, ``steps_per_second``.
    """
    data = _mujoco.MjData(model)
    n = _links(model)
    attitude = _np.eye(3) if attitude is None else _np.asarray(attitude, dtype=float)
    values = _set_configuration(model, data, q, None, None)
    quat = _np.zeros(4)
    _mujoco.mju_mat2Quat(quat, attitude.reshape(9))
    data.qpos[3:7] = quat
    act = {_mujoco.mj_id2name(model, _mujoco.mjtObj.mjOBJ_ACTUATOR, a): a for a in range(model.nu)}
    for name, v in values.items():
        data.ctrl[act[name]] = v
    _mujoco.mj_forward(model, data)

    def joint_values(prefix, count):
        out = _np.zeros(count)
        for i in range(count):
            j = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_JOINT, prefix(i))
            out[i] = data.qpos[model.jnt_qposadr[j]]
        return out

    def joint_rates(prefix, count):
        out = _np.zeros(count)
        for i in range(count):
            j = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_JOINT, prefix(i))
            out[i] = data.qvel[model.jnt_dofadr[j]]
        return out

    def q_now():
        out = _np.zeros(2 * (n - 1))
        out[0::2] = joint_values(lambda i: f"joint{i + 1}_pitch", n - 1)
        out[1::2] = joint_values(lambda i: f"joint{i + 1}_yaw", n - 1)
        return out

    def root_state():
        r = _np.zeros(9)
        _mujoco.mju_quat2Mat(r, data.qpos[3:7])
        return data.qpos[:3].copy(), data.qvel[:3].copy(), r.reshape(3, 3), data.qvel[3:6].copy()

    dt = model.opt.timestep
    period = 1.0 / rate
    every = max(1, int(round(period / dt)))
    steps = int(round(duration / dt))
    start = data.qpos[:3].copy()
    cog_des = None
    sum_e_r = _np.zeros(3)
    sum_e_rot = _np.zeros(3)
    samples = 0
    sum_rate = 0.0
    rate_samples = 0
    outcome, diverged = "completed", None
    t0 = _time.perf_counter()
    done = 0
    for k in range(steps):
        t = k * dt
        if k % every == 0:
            p, v, r, w = root_state()
            phi = joint_values(lambda i: f"gimbal{i + 1}_roll", n)
            theta = joint_values(lambda i: f"gimbal{i + 1}_pitch", n)
            if cog_des is None:
                probe = controller.step(p, v, r, w, q_now(), phi, theta, period, attitude_des=attitude)
                cog_des = _np.asarray(probe.cog_position, dtype=float)
                controller.reset()
            try:
                out = controller.step(p, v, r, w, q_now(), phi, theta, period,
                                      position_des=cog_des, attitude_des=attitude)
            except ValueError as e:  # refused state (e.g. a joint beyond its limit)
                outcome, diverged = f"controller failed: {e}", t
                break
            for i in range(n):
                data.ctrl[act[f"thrust{i + 1}"]] = out.lambda_[i]
                data.ctrl[act[f"gimbal{i + 1}_roll"]] = out.phi[i]
                data.ctrl[act[f"gimbal{i + 1}_pitch"]] = out.theta[i]
            if t >= settle_time:
                e = _np.asarray(out.cog_position, dtype=float) - cog_des
                sum_e_r += e * e
                e_rot = _attitude_error(r, attitude)
                sum_e_rot += e_rot * e_rot
                samples += 1
        _mujoco.mj_step(model, data)
        done += 1
        if t >= settle_time:
            rates = joint_rates(lambda i: f"gimbal{i + 1}_roll", n)
            sum_rate += float(rates @ rates)
            rate_samples += n
        w = _np.linalg.norm(data.qvel[3:6])
        if not _np.all(_np.isfinite(data.qpos)) or not _np.isfinite(w):
            outcome, diverged = "diverged: non-finite state", t
            break
        if _np.linalg.norm(data.qpos[:3] - start) > max_distance:
            outcome, diverged = f"diverged: root beyond {max_distance} m", t
            break
        if w > max_angular_rate:
            outcome, diverged = f"diverged: angular rate beyond {max_angular_rate} rad/s", t
            break
    wall = _time.perf_counter() - t0
    m = max(samples, 1)
    return {
        "outcome": outcome,
        "diverged": diverged,
        "rms_e_r": _np.sqrt(sum_e_r / m),
        "rms_e_R": _np.sqrt(sum_e_rot / m),
        "gimbal_rate_rms": (sum_rate / max(rate_samples, 1)) ** 0.5,
        "steps": done,
        "steps_per_second": done / wall if wall > 0 else float("inf"),
    }


__all__ = ["closed_loop", "load", "mass_properties", "open_loop_hover"]
