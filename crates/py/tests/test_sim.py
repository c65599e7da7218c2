"""aerolink.sim: a short simulated hover with the core controller: the series have the
documented shapes, time advances at the control rate, the robot stays near its setpoint, the
gyro series equals the true rate up to the sensor noise, and the MCAP log reads back with the
`mcap` package. Bad arguments raise."""

import json

import numpy as np
import pytest

from aerolink import sim


@pytest.fixture(scope="module")
def hover(tmp_path_factory):
    path = tmp_path_factory.mktemp("logs") / "hover.mcap"
    return sim.run("hover", controller="proposed", duration=3.0, seed=1, mcap=path), path


def test_series_shapes_and_control_rate(hover):
    r, _ = hover
    t = r.time
    assert r.outcome == "completed" and r.diverged is None
    assert r.sim_time == pytest.approx(3.0, abs=2e-3)
    n = len(t)
    assert 110 <= n <= 125  # 40 Hz for 3 s
    np.testing.assert_allclose(np.diff(t), 1 / 40, atol=2e-3)
    for name, cols in [("gyro", 3), ("angular_velocity", 3), ("phi", 4), ("theta", 4), ("phi_command", 4), ("thrust", 4), ("joints", 6), ("cog_position", 3)]:
        assert getattr(r, name).shape == (n, cols), name
    assert set(["rms_e_r", "rms_e_R", "diverged"]).issubset(r.metrics)


def test_hover_stays_near_its_setpoint(hover):
    r, _ = hover
    drift = np.linalg.norm(r.cog_position - r.cog_position[0], axis=1)
    assert drift.max() < 0.05
    # Thrusts carry the weight: Σλ ≈ m g (5.8 … 7.5 kg quad).
    assert 55 < r.thrust[-1].sum() < 80
    np.testing.assert_allclose(r.joints[-1], [0, np.pi / 2, 0, np.pi / 2, 0, np.pi / 2], atol=0.06)


def test_gyro_is_the_true_rate_plus_noise(hover):
    r, _ = hover
    noise = r.gyro - r.angular_velocity
    assert np.abs(noise.mean(axis=0)).max() < 0.01
    assert 0 < noise.std() < 0.1


def test_mcap_log_reads_back(hover):
    from mcap.reader import make_reader

    r, path = hover
    with open(path, "rb") as f:
        reader = make_reader(f)
        topics = {c.topic for c in reader.get_summary().channels.values()}
        assert {"/tf", "/command", "/sensors"} <= topics
        lambdas = [json.loads(m.data)["lambda"] for _, _, m in reader.iter_messages(topics=["/command"])]
    assert len(lambdas) == pytest.approx(len(r.time), abs=2)
    np.testing.assert_allclose(lambdas[-1], r.thrust[-1], rtol=1e-9)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="scenario"):
        sim.run("loop-the-loop")
    with pytest.raises(ValueError, match="controller"):
        sim.run("hover", controller="pid")
    with pytest.raises(ValueError, match="duration"):
        sim.run("hover", duration=-1.0)
    with pytest.raises(ValueError, match="duration"):
        sim.run("hover", duration=float("nan"))
    with pytest.raises(ValueError, match="faults"):
        sim.run("hover", faults=["rotor-out@1:9"])
    with pytest.raises(ValueError, match="faults"):
        sim.run("hover", faults=["spin@1:1"])
    names = [n for n, _ in sim.scenarios()]
    assert names == [
        "hover",
        "transform",
        "vertical-rhombus",
        "disturbance",
        "rotor-failure",
        "rotor-failure-transform",
        "rotor-failure-rhombus",
    ]


def test_the_roll_inertia_is_the_one_simulated_and_bad_ones_raise_naming_it():
    low, high, own = sim.roll_inertia_range()
    # The quad's own I_phi written out from its bodies (roll module ixx 0.0004, CoG (-0.02767,
    # 0.00042, 0.01523); pitch module ixx 0.0048, CoG (0, 0.00046, -0.0073) 0.037 m up the roll
    # frame's z; parallel-axis), and the smallest: the pitch module's iyy = ixx + izz.
    roll = 0.0004 + 0.4578 * (0.00042**2 + 0.01523**2)
    pitch = 0.0048 + 0.4235 * (0.00046**2 + (0.037 - 0.0073) ** 2)
    assert own == pytest.approx(roll + pitch, rel=1e-12)
    assert low == pytest.approx(own - (2 * 0.0048 - 0.0002) / 2, rel=1e-9) and high == 1.0
    assert sim.run("hover", duration=0.2).metrics["roll_inertia"] == pytest.approx([own] * 4, rel=1e-12)
    r = sim.run("vertical-rhombus", duration=0.2, roll_inertia=0.02, physics_dt=5e-4)
    assert r.metrics["roll_inertia"] == pytest.approx([0.02] * 4, rel=1e-12)
    assert r.outcome == "completed" and np.allclose(np.diff(r.time), 0.025)  # 40 Hz, also at 0.5 ms
    coarse = sim.run("vertical-rhombus", duration=0.2, roll_inertia=0.02)
    assert coarse.time.shape == r.time.shape and not np.array_equal(coarse.phi, r.phi)  # the step is used
    for bad in [float("nan"), float("inf"), -float("inf"), 0.0, -1e-3, low * 0.999, high * 1.001, 1e300]:
        with pytest.raises(ValueError, match=r"^roll_inertia: .*roll_inertia"):
            sim.run("hover", duration=0.1, roll_inertia=bad)
    for bad in [float("nan"), 0.0, 1e-6, 0.05]:
        with pytest.raises(ValueError, match=r"^physics_dt: "):
            sim.run("hover", duration=0.1, physics_dt=bad)
    with pytest.raises(TypeError):
        sim.run_manipulation("grasp-box", duration=0.1, roll_inertia=0.01)


def test_a_rotor_out_from_python_is_detected_and_in_the_summary():
    # Rotor 2 stops at 1 s; the monitor marks it out within 0.3 s (the 30 N quad then falls
    # during the reconfiguration: docs/src/results/scenarios.md, "Flying through faults").
    r = sim.run("hover", duration=1.6, faults=["rotor-out@1:2"], rotor_monitor=True)
    m = r.metrics
    assert m["faults"] == [{"time": 1.0, "kind": "rotor-out", "rotor": 2}]
    assert m["rotors_out"] == [2]
    failure = m["rotor_failure"]
    assert failure["rotor"] == 2 and failure["failed_at"] == 1.0
    assert 0.0 <= failure["detection_delay"] <= 0.3


def test_plate_push_from_python_reaches_the_papers_goal():
    # push-plate-side (Sec. 5.3.1): the plate ends at Table 3's yaw tolerance and its goal along
    # n1 = +y; the displacement is recomputed here from the reported start and final poses.
    s = sim.run_manipulation("push-plate-side", seed=0)
    assert s["outcome"] == "completed"
    start = np.array(s["start_position"])
    final = np.array(s["final_object_position"])[:2]
    goal = np.array(s["goal_position"])
    n1 = np.array([0.0, 1.0])
    assert np.dot(final - start, n1) == pytest.approx(s["displacement_along_n1"], abs=1e-9)
    assert abs(np.dot(goal - final, n1)) < 0.02
    assert abs(s["final_object_yaw"] - s["goal_yaw"]) <= 0.05
    assert s["final_orientation_error"] == pytest.approx(abs(s["final_object_yaw"] - s["goal_yaw"]), abs=1e-9)
    assert s["mass_estimate"] is None and not s["object_slipped"]


def test_grasp_run_ending_before_the_handover_reports_no_mass():
    # 3 s: the chain is still closing (the hand-over comes at 4 s), so there is no estimate yet.
    s = sim.run_manipulation("grasp-box", duration=3.0)
    assert s["outcome"] == "completed"
    assert s["sim_time"] == pytest.approx(3.0, abs=1e-6)
    assert s["mass_estimate"] is None and s["recovery_time"] is None


def test_manipulation_bad_arguments_raise():
    names = [n for n, _ in sim.manipulation_scenarios()]
    assert names == ["grasp-box", "grasp-cylinder", "push-plate-side", "push-plate-bottom"]
    with pytest.raises(ValueError, match="scenario"):
        sim.run_manipulation("hover")
    with pytest.raises(ValueError, match="duration"):
        sim.run_manipulation("grasp-box", duration=-1.0)
    for bad in [0.0, -0.5, 5.5, float("nan"), float("inf")]:
        with pytest.raises(ValueError, match="object_mass"):
            sim.run_manipulation("grasp-box", duration=1.0, object_mass=bad)
    with pytest.raises(ValueError, match="object_mass"):
        sim.run_manipulation("push-plate-side", duration=1.0, object_mass=0.5)


def test_grasp_object_mass_replaces_the_scenarios():
    # After the hand-over (4 s) the summary reports the mass of the body the simulator carried
    # (rapier's, f32): the given mass, not the box's 0.32 kg.
    s = sim.run_manipulation("grasp-box", duration=5.0, object_mass=0.9)
    assert s["object_mass"] == pytest.approx(0.9, rel=1e-6)
    assert sim.run_manipulation("grasp-box", duration=1.0)["object_mass"] == 0.32
