"""MuJoCo as a second physics engine for the MJCF that ``aerolink dragon export --format mjcf``
writes (optional extra: ``pip install ./crates/py[mujoco]``).

:func:`run` flies the scenarios of :func:`aerolink.sim.run` (``"hover"``, ``"transform"``,
``"vertical-rhombus"``, ``"disturbance"``) in MuJoCo: the exported MJCF at the simulator's 1 ms
step, the core's controller (the wheel's ``aerolink.dragon.FlightController``) at the control
rate with a zero-order hold, and everything else from the rapier run's own Rust code through
:class:`aerolink.sim.ScenarioRig`: the initial state and CoG setpoint, the joint trajectory and the
push, the sensor model with its seed (motion capture with noise, latency and sample-and-hold,
gyro, quantised encoders), the actuator models (rotor lag of DRAGON (11)-(12), speed-limited joint
references, the gimbal servo torque of DRAGON (13)-(14) with the gimbal's actual inertia) and the
metrics. Only the multibody physics is MuJoCo's. It returns the summary dict of
``aerolink.sim.run(...).metrics`` plus the steps and steps per second.

:func:`open_loop` holds the hover allocation's thrusts and servo targets through the same rig
(the counterpart of ``aerolink.sim.open_loop_hover``). :func:`load` reads an exported MJCF;
:func:`mass_properties` gives the total mass, the CoG in the root-link frame and the composite
inertia about the CoG in root-link axes at a configuration (joint angles q in the paper's order,
gimbal angles phi, theta), to compare with the core's kinematics (DRAGON (127));
:func:`open_loop_hover` holds constant thrusts and the MJCF's own servo targets for a time and
returns the root drift and the steps per second.
"""

import time as _time

import numpy as _np

from . import dragon as _dragon
from . import sim as _sim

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


def _rotation(quat):
    r = _np.zeros(9)
    _mujoco.mju_quat2Mat(r, quat)
    return r.reshape(3, 3)


class _Flight:
    """The exported MJCF of a :class:`aerolink.sim.ScenarioRig` in MuJoCo, driven by the rig."""

    def __init__(self, rig):
        self.rig = rig
        model = _mujoco.MjModel.from_xml_string(rig.mjcf(rig.scenario))
        if abs(model.opt.timestep - rig.physics_dt) > 1e-15:
            raise ValueError(f"MJCF timestep {model.opt.timestep} s != the rig's {rig.physics_dt} s")
        n = _links(model)
        if n != 4:
            raise ValueError(f"the rig flies the quad: the MJCF has {n} links")
        self.model, self.data, self.n = model, _mujoco.MjData(model), n

        def joint(name):
            j = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise ValueError(f"joint {name}: not in the model")
            return model.jnt_qposadr[j], model.jnt_dofadr[j]

        def actuator(name):
            a = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if a < 0:
                raise ValueError(f"actuator {name}: not in the model")
            return a

        joints = [f"joint{i}_{axis}" for i in range(1, n) for axis in ("pitch", "yaw")]
        rolls = [f"gimbal{i}_roll" for i in range(1, n + 1)]
        pitches = [f"gimbal{i}_pitch" for i in range(1, n + 1)]
        adr = {name: joint(name) for name in joints + rolls + pitches}
        self.q_pos = _np.array([adr[j][0] for j in joints])
        self.q_dof = _np.array([adr[j][1] for j in joints])
        self.phi_pos = _np.array([adr[j][0] for j in rolls])
        self.phi_dof = _np.array([adr[j][1] for j in rolls])
        self.theta_pos = _np.array([adr[j][0] for j in pitches])
        self.theta_dof = _np.array([adr[j][1] for j in pitches])
        self.a_thrust = _np.array([actuator(f"thrust{i}") for i in range(1, n + 1)])
        self.a_roll = _np.array([actuator(r) for r in rolls])
        self.a_pitch = _np.array([actuator(p) for p in pitches])
        self.a_joint = _np.array([actuator(j) for j in joints])
        # The gimbal hinges take the rig's servo torque (DRAGON (13)-(14) with the gimbal's
        # actual inertia, as in rapier): their position actuators become torque motors.
        for a in _np.concatenate([self.a_roll, self.a_pitch]):
            model.actuator_gainprm[a, :] = 0.0
            model.actuator_gainprm[a, 0] = 1.0
            model.actuator_biasprm[a, :] = 0.0
            model.actuator_ctrllimited[a] = 0
            model.actuator_forcelimited[a] = 0
        # The joint servos are the MJCF's position actuators (the rig's stiffness and damping,
        # force limited to the joint torque). With ctrl = q_ref + (k_d / k_p) q_ref_dot their
        # torque k_p (ctrl - q) - k_d q_dot is rapier's k_p (q_ref - q) + k_d (q_ref_dot - q_dot).
        kp, kd, limits = rig.joint_servo
        for a, limit in zip(self.a_joint, limits):
            if not (_np.isclose(model.actuator_gainprm[a, 0], kp)
                    and _np.isclose(model.actuator_biasprm[a, 2], -kd)
                    and _np.isclose(model.actuator_forcerange[a, 1], limit)):
                raise ValueError("the MJCF's joint servos are not the rig's")
        self.kd_over_kp = kd / kp
        self.root = _mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_BODY, "link1")
        self.link_bodies = [_mujoco.mj_name2id(model, _mujoco.mjtObj.mjOBJ_BODY, f"link{i}")
                            for i in range(1, n + 1)]
        push = rig.push
        self.push_point = None if push is None else _np.asarray(push["point"], dtype=float)

        s0 = rig.initial_state
        d = self.data
        d.qpos[:3] = s0["root_position"]
        quat = _np.zeros(4)
        _mujoco.mju_mat2Quat(quat, _np.asarray(s0["root_attitude"], dtype=float).reshape(9))
        d.qpos[3:7] = quat
        d.qpos[self.q_pos] = s0["q"]
        d.qpos[self.phi_pos] = s0["phi"]
        d.qpos[self.theta_pos] = s0["theta"]
        d.qvel[:] = 0.0
        _mujoco.mj_forward(model, d)
        self.start = d.qpos[:3].copy()
        self.start_quat = d.qpos[3:7].copy()

    def _root(self):
        d = self.data
        r = _rotation(d.qpos[3:7])
        # Free joint: linear velocity of the body origin in world axes, angular in body axes.
        return d.qpos[:3].copy(), r, d.qvel[:3].copy(), r @ d.qvel[3:6]

    def _record(self, t):
        p, r, v, w = self._root()
        self.rig.record(t, p, r, v, w)
        return p, r, w

    def _divergence(self, p):
        d = self.data
        max_distance, max_rate = self.rig.divergence
        if not (_np.all(_np.isfinite(d.qpos[:7]))):
            return "non-finite root pose"
        dist = float(_np.linalg.norm(p - self.start))
        if dist > max_distance:
            return f"root link {dist:.1f} m from its start (limit {max_distance:g} m)"
        w = float(_np.linalg.norm(d.qvel[3:6]) + _np.abs(d.qvel[6:]).sum())
        if not _np.isfinite(w) or w > max_rate:
            return f"angular rate {w:.1f} rad/s (limit {max_rate:g} rad/s)"
        return None

    def fly(self, controller, duration):
        """Runs for ``duration`` [s] in the order of rapier's loop; ``controller`` None holds
        the initial command (open loop). Returns ``(outcome, end_time, steps, wall, physics)``."""
        rig, model, d = self.rig, self.model, self.data
        dt = rig.physics_dt
        period = rig.control_period_steps
        steps = int(round(duration / dt))
        attitude = rig.attitude
        cog_des = rig.cog_setpoint
        self._record(0.0)
        outcome, end_time, done = "completed", None, 0
        last = None
        physics = 0.0
        t0 = _time.perf_counter()
        for k in range(steps):
            t = k * dt
            q, phi, theta = d.qpos[self.q_pos], d.qpos[self.phi_pos], d.qpos[self.theta_pos]
            if controller is not None and k % period == 0:
                e = rig.read(t, q, phi, theta)
                dtc = t - last if last is not None and t > last else 0.025
                last = t
                try:
                    out = controller.step(
                        e["root_position"], e["root_velocity"], e["root_attitude"],
                        e["root_angular_velocity"], e["q"], e["phi"], e["theta"], dtc,
                        position_des=cog_des, attitude_des=attitude)
                    rig.set_command(out.lambda_, out.phi, out.theta, rig.joint_targets(t),
                                    out.thrust_gap, out.large_thrust_engaged)
                except ValueError as err:  # refused state or a non-finite command
                    outcome, end_time = f"controller failed: {err}", t
                    break
            thrust, roll, pitch, j_pos, j_vel, push = rig.actuate(
                t, q, d.qvel[self.q_dof], phi, d.qvel[self.phi_dof], theta, d.qvel[self.theta_dof])
            d.ctrl[self.a_thrust] = thrust
            d.ctrl[self.a_roll] = roll
            d.ctrl[self.a_pitch] = pitch
            d.ctrl[self.a_joint] = j_pos + self.kd_over_kp * j_vel
            d.xfrc_applied[:] = 0.0
            if self.push_point is not None:
                for i, f in enumerate(push):
                    if f.any():
                        b = self.link_bodies[i]
                        point = d.xpos[b] + d.xmat[b].reshape(3, 3) @ self.push_point
                        d.xfrc_applied[b, :3] = f
                        d.xfrc_applied[b, 3:] = _np.cross(point - d.xipos[b], f)
            tp = _time.perf_counter()
            # mj_step = mj_step2 (integrate) + mj_step1 (the new state's kinematics, so that
            # the state after the step is read with its derived quantities).
            _mujoco.mj_step2(model, d)
            _mujoco.mj_step1(model, d)
            physics += _time.perf_counter() - tp
            done += 1
            p, r, w = self._record((k + 1) * dt)
            what = self._divergence(p)
            if what is not None:
                outcome, end_time = f"diverged: {what}", (k + 1) * dt
                break
            rig.sample(k + 1, d.subtree_com[self.root], r, w, d.qvel[self.phi_dof])
        wall = _time.perf_counter() - t0
        return outcome, (done * dt if end_time is None else end_time), done, wall, physics


def run(scenario, controller="proposed", duration=None, seed=0, *, servo_kp=None, servo_kd=None,
        rate=None, large_thrust_avoidance=False):
    """Flies ``scenario`` in MuJoCo with the arguments of :func:`aerolink.sim.run` (same
    defaults, same checks) and returns the dict of ``sim.run(...).metrics`` (``rms_e_r``,
    ``rms_e_R``, ``gimbal_rate_rms``, ``diverged``, ``outcome``, ...) with ``engine`` =
    ``"mujoco"``, ``steps``, ``steps_per_second`` (the whole loop: controller, rig and physics,
    wall clock) and ``physics_steps_per_second`` (MuJoCo's step alone)."""
    rig = _sim.ScenarioRig(scenario, controller, duration, seed, servo_kp=servo_kp,
                           servo_kd=servo_kd, rate=rate,
                           large_thrust_avoidance=large_thrust_avoidance)
    flight = _Flight(rig)
    fc = _dragon.FlightController(_dragon.Robot.quad(), rig.controller,
                                  large_thrust_avoidance=rig.large_thrust_avoidance)
    outcome, end_time, steps, wall, physics = flight.fly(fc, rig.duration)
    summary = rig.summary(outcome, end_time, wall)
    summary["engine"] = "mujoco"
    summary["steps"] = steps
    summary["steps_per_second"] = steps / wall if wall > 0 else float("inf")
    summary["physics_steps_per_second"] = steps / physics if physics > 0 else float("inf")
    return summary


def open_loop(scenario="hover", duration=0.5):
    """The MuJoCo counterpart of ``aerolink.sim.open_loop_hover``: the robot at rest at the
    hover allocation of ``scenario``'s start (``"hover"`` level, ``"vertical-rhombus"`` in the
    Fig. 6(c) attitude), its thrusts, gimbal and joint targets held through the rig's actuator
    models for ``duration`` [s]. Returns a dict: ``drift`` (root position change [m], (3,)),
    ``tilt`` (root attitude change [rad]), ``q`` (joint angles at the end [rad], (6,)),
    ``steps``, ``steps_per_second``, ``outcome``."""
    rig = _sim.ScenarioRig(scenario, duration=duration)
    flight = _Flight(rig)
    outcome, _, steps, wall, _ = flight.fly(None, duration)
    d = flight.data
    dq = _np.zeros(3)
    _mujoco.mju_subQuat(dq, d.qpos[3:7], flight.start_quat)
    return {
        "drift": d.qpos[:3] - flight.start,
        "tilt": float(_np.linalg.norm(dq)),
        "q": d.qpos[flight.q_pos].copy(),
        "steps": steps,
        "steps_per_second": steps / wall if wall > 0 else float("inf"),
        "outcome": outcome,
    }


__all__ = ["load", "mass_properties", "open_loop", "open_loop_hover", "run"]
