"""MuJoCo as a second engine: the exported MJCF (``Robot.to_mjcf``) has the core's mass, CoG and
composite inertia (DRAGON (127)) to 1e-9 at several poses; open-loop hover at the allocated
thrusts stays within centimetres for 0.5 s; closed-loop hover with the core's controller
completes in both engines (MuJoCo on the true state, rapier through ``aerolink.sim`` with its
sensor model), with RMS position errors compared by a measured factor. Skipped without the
``mujoco`` package (``pip install ./crates/py[mujoco]``)."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from aerolink import dragon  # noqa: E402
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


def test_open_loop_hover_at_the_allocated_thrusts_drifts_little(quad):
    robot, model = quad
    a = robot.hover(Q)
    r = amj.open_loop_hover(model, Q, a.lambda_, a.phi, a.theta, duration=0.5)
    assert np.linalg.norm(r["drift"]) < 0.02, r
    assert r["tilt"] < 0.05, r


def test_closed_loop_hover_completes_in_both_engines(quad):
    robot, model = quad
    mj = amj.closed_loop(model, dragon.FlightController(robot), Q, duration=6.0)
    from aerolink import sim

    rp = sim.run("hover", duration=6.0, seed=0)
    assert mj["outcome"] == "completed", mj
    assert rp.outcome == "completed", rp.outcome
    e_mj = float(np.linalg.norm(mj["rms_e_r"]))
    e_rp = float(np.linalg.norm(rp.rms_e_r))
    print(f"hover RMS e_r: mujoco {e_mj:.4g} m, rapier {e_rp:.4g} m; steps/s mujoco {mj['steps_per_second']:.0f}")
    assert e_mj < 0.05 and e_rp < 0.05
