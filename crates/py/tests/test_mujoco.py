"""MuJoCo as a second engine (issue 14, item 3), cross-checked against the rapier simulator:

* the exported MJCF (``Robot.to_mjcf``) has the core's mass, CoG and composite inertia
  (DRAGON (127)) to 1e-9 at two poses;
* the rig's sensor model (``sim.ScenarioRig``, the rapier run's own code) shows the latency,
  sample-and-hold, noise level and quantisation of its settings, and a seed fixes its draws;
* open loop at the hover allocation, the two engines drift alike over 0.5 s: the difference of
  the drifts stays below what a force difference of 0.1 % (level) / 0.3 % (Fig. 6(c) pose) of
  the weight would give, d = (dF / m) t^2 / 2 (1.2 mm / 3.7 mm; measured 0.24 mm / 2.3 mm);
* closed loop with the core's controller, the same sensors, seeds, trajectories and push,
  hover, transform, the fast-servo vertical rhombus (k_p = 2500, k_d = 5: the proposed method
  flies, the conventional one diverges, DRAGON Sec. 3.1.3) and the disturbance end the same way
  in both engines, and their RMS errors and gimbal rates agree within a factor of 1.5 (measured
  on 2026-12-17: within 1.21), except the disturbance's position error (factor 2, measured
  1.46: rapier's CoG position lags its momentum during the push, see FACTORS).

Skipped without the ``mujoco`` package (``pip install ./crates/py[mujoco]``)."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from aerolink import dragon, sim  # noqa: E402
from aerolink import mujoco as amj  # noqa: E402

Q = dragon.normal_form()


@pytest.fixture(scope="module")
def quad():
    robot = dragon.Robot.quad()
    return robot, mujoco.MjModel.from_xml_string(robot.to_mjcf("dragon_quad"))


@pytest.mark.parametrize(
    "phi, theta",
    [
        (np.zeros(4), np.zeros(4)),
        (np.array([0.3, -0.7, 1.1, -0.2]), np.array([-0.4, 0.25, 0.6, -1.0])),
    ],
)
def test_mass_properties_equal_the_cores(quad, phi, theta):
    robot, model = quad
    kin = robot.kinematics(Q, phi, theta)
    mass, cog, inertia = amj.mass_properties(model, Q, phi, theta)
    assert abs(mass - kin.total_mass) < 1e-9
    np.testing.assert_allclose(cog, kin.cog, atol=1e-9, rtol=0)
    # CoG frame = root-link axes (base link 0).
    np.testing.assert_allclose(inertia, kin.inertia, atol=1e-9, rtol=0)


def test_the_exported_servos_are_the_simulators(quad):
    """The MJCF's servos: gimbal kp = k_p I with I the hinge's own inertia (MuJoCo's mass
    matrix at that hinge with the gimbal alone moving), joints at the rig's stiffness with the
    joint torque limit."""
    _, model = quad
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, m)
    kp, kd, limits = sim.ScenarioRig("hover").joint_servo
    for a in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
        if name.startswith("gimbal"):
            dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
            # The default servo, k_p = 625 1/s^2, k_d = 35 1/s, on the hinge's inertia.
            assert model.actuator_gainprm[a, 0] == pytest.approx(625.0 * m[dof, dof], rel=1e-9)
            assert -model.actuator_biasprm[a, 2] == pytest.approx(35.0 * m[dof, dof], rel=1e-9)
        elif name.startswith("joint"):
            assert model.actuator_gainprm[a, 0] == kp and -model.actuator_biasprm[a, 2] == kd
            assert model.actuator_forcerange[a, 1] == pytest.approx(limits[0])


def test_open_loop_hover_at_the_allocated_thrusts_drifts_little(quad):
    robot, model = quad
    a = robot.hover(Q)
    r = amj.open_loop_hover(model, Q, a.lambda_, a.phi, a.theta, duration=0.5)
    assert np.linalg.norm(r["drift"]) < 0.02, r
    assert r["tilt"] < 0.05, r


def test_the_rigs_sensors_have_the_simulators_latency_noise_and_quantisation():
    """A root moving at 1 m/s along x, read every 25 ms: motion capture reports the pose of
    the last 100 Hz sample minus 10 ms of latency (1 mm noise), the encoders are multiples of
    their resolution, and a seed fixes the draws."""

    def readings(seed):
        rig = sim.ScenarioRig("hover", seed=seed)
        out = []
        for k in range(0, 201):
            t = k * 1e-3
            rig.record(t, [t, 0.0, 1.0], np.eye(3), [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
            if k % 25 == 0 and k >= 50:
                out.append((t, rig.read(t, Q + 0.0123, np.full(4, 0.0456), np.full(4, -0.0789))))
        return out

    first, again, other = readings(0), readings(0), readings(1)
    errors = []
    for (t, r), (_, r2), (_, r3) in zip(first, again, other):
        sample_time = np.floor(t * 100 + 1e-9) / 100 - 0.01
        errors.append(r["root_position"][0] - sample_time)
        np.testing.assert_array_equal(r["root_position"], r2["root_position"])
        assert not np.array_equal(r["root_position"], r3["root_position"])
        for name, res in [("q", 0.00076699), ("phi", 0.001534), ("theta", 0.001534)]:
            steps = r[name] / res
            np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    errors = np.array(errors)
    # Seven draws of N(0, 1 mm): none beyond 5 sigma, and the error is not the latency (10 mm).
    assert np.all(np.abs(errors) < 0.005), errors
    assert 0.0002 < np.std(errors) < 0.003, errors


@pytest.mark.parametrize("scenario, tolerance", [("hover", 1.2e-3), ("vertical-rhombus", 3.7e-3)])
def test_open_loop_hover_drifts_alike_in_both_engines(scenario, tolerance):
    rp = sim.open_loop_hover(scenario, 0.5)
    mj = amj.open_loop(scenario, 0.5)
    assert rp["outcome"] == mj["outcome"] == "completed"
    diff = float(np.linalg.norm(mj["drift"] - rp["drift"]))
    print(f"{scenario}: drift rapier {rp['drift'] * 1e3} mm, mujoco {mj['drift'] * 1e3} mm, "
          f"tilt {rp['tilt']:.4g} / {mj['tilt']:.4g} rad, q diff {np.abs(mj['q'] - rp['q']).max():.2g} rad")
    assert diff < tolerance, (rp, mj)
    assert mj["tilt"] == pytest.approx(rp["tilt"], rel=0.25)


FAST = dict(servo_kp=2500.0, servo_kd=5.0)
RUNS = {
    "hover": ("hover", dict(duration=4.0)),
    "transform": ("transform", dict(duration=6.0)),
    "vertical-rhombus fast servo": ("vertical-rhombus", dict(duration=3.0, **FAST)),
    "vertical-rhombus fast servo, conventional": (
        "vertical-rhombus", dict(duration=3.0, controller="conventional", **FAST)),
    "disturbance": ("disturbance", dict(duration=6.0)),
}
FACTOR = 1.5
# The one exception, measured 2026-12-17 (1.46 at 6 s, 1.09 at 7 s): during the push rapier's CoG
# moves 3.3 mm instead of F t^2 / 2m = 13.6 mm (MuJoCo: 13.9 mm) although its momentum gains the
# full 2 N s (crates/sim/tests/it/push_impulse.rs), so its position error after the push is
# smaller. Not tuned away: stated.
FACTORS = {("disturbance", "rms_e_r"): 2.0}


@pytest.fixture(scope="module")
def flights():
    out = {}
    for label, (scenario, kwargs) in RUNS.items():
        out[label] = (amj.run(scenario, **kwargs), sim.run(scenario, **kwargs).metrics)
    return out


def test_mujoco_returns_the_summary_of_sim_run(flights):
    mj, rp = flights["hover"]
    assert set(rp) <= set(mj)
    assert mj["engine"] == "mujoco" and mj["steps"] == 4000
    assert mj["scenario"] == rp["scenario"] and mj["controller"] == rp["controller"]


@pytest.mark.parametrize("label", list(RUNS))
def test_both_engines_end_the_same_way(flights, label):
    mj, rp = flights[label]
    print(f"{label}: mujoco {mj['outcome']} at {mj['diverged_at']}, rapier {rp['outcome']} at {rp['diverged_at']}")
    assert mj["diverged"] == rp["diverged"], (mj["outcome"], rp["outcome"])
    if label.endswith("conventional"):
        # The oscillation of Sec. 3.1.3 in both engines, within a few control periods.
        assert mj["diverged"] and abs(mj["diverged_at"] - rp["diverged_at"]) < 0.1
    else:
        assert mj["outcome"] == "completed"


@pytest.mark.parametrize("label", [k for k in RUNS if not k.endswith("conventional")])
def test_rms_errors_agree_within_a_factor(flights, label):
    mj, rp = flights[label]
    for key in ["rms_e_r", "rms_e_R", "gimbal_rate_rms"]:
        a, b = float(np.linalg.norm(mj[key])), float(np.linalg.norm(rp[key]))
        print(f"{label} {key}: mujoco {a:.4g}, rapier {b:.4g}, ratio {a / b:.3f}")
        factor = FACTORS.get((label, key), FACTOR)
        assert 1 / factor < a / b < factor, (key, a, b)
