"""aerolink.dragon against independent computations: the wrench matrix Q and the allocation
residual rebuilt in numpy from the returned λ, φ, θ (u_i = R_Li Rx(φ_i) Ry(θ_i) e_z, eq. 1;
v_i = p_Fi × u_i, eq. 2), force balance at hover, the PID law of eq. 23 written out, and
refusal of bad input."""

import numpy as np
import pytest

from aerolink import dragon

NORMAL_FORM = np.array([0.0, np.pi / 2, 0.0, np.pi / 2, 0.0, np.pi / 2])
TRANSFORMED = np.array([-0.6, -1.57, -0.6, 0.0, 0.0, 1.57])


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def wrench_matrix_numpy(kin, phi, theta):
    """Q of eq. 4 rebuilt from the link rotations and rotor positions."""
    cols = []
    for r_link, p, ph, th in zip(kin.link_rotations, kin.rotor_positions, phi, theta):
        u = r_link @ rot_x(ph) @ rot_y(th) @ np.array([0.0, 0.0, 1.0])
        cols.append(np.concatenate([u, np.cross(p, u)]))
    return np.array(cols).T


@pytest.fixture(scope="module")
def quad():
    return dragon.Robot.quad()


def test_quad_model(quad):
    assert quad.links == 4 and quad.joint_count == 6
    assert 4.0 < quad.total_mass < 10.0
    kin = quad.kinematics(NORMAL_FORM, np.zeros(4), np.zeros(4))
    assert kin.total_mass == pytest.approx(quad.total_mass)
    assert kin.wrench_matrix.shape == (6, 4)
    assert kin.rotor_positions.shape == (4, 3) and kin.link_rotations.shape == (4, 3, 3)
    np.testing.assert_allclose(kin.inertia, kin.inertia.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(kin.inertia) > 0)


@pytest.mark.parametrize("q", [NORMAL_FORM, TRANSFORMED])
def test_wrench_matrix_equals_numpy_reconstruction(quad, q):
    rng = np.random.default_rng(1)
    phi, theta = rng.uniform(-0.5, 0.5, 4), rng.uniform(-0.5, 0.5, 4)
    kin = quad.kinematics(q, phi, theta)
    np.testing.assert_allclose(kin.wrench_matrix, wrench_matrix_numpy(kin, phi, theta), atol=1e-12)
    np.testing.assert_allclose(kin.thrust_directions, kin.wrench_matrix[:3].T, atol=1e-12)


@pytest.mark.parametrize("method", ["two-stage", "paper", "conventional"])
@pytest.mark.parametrize("q", [NORMAL_FORM, TRANSFORMED])
def test_allocation_residual_recomputed_in_numpy(quad, method, q):
    wrench = quad.gravity_wrench() + np.array([0.3, -0.2, 1.0, 0.05, -0.04, 0.02])
    a = quad.allocate(q, wrench, method=method)
    assert a.status == "converged"
    kin = quad.kinematics(q, a.phi, a.theta)
    q_numpy = wrench_matrix_numpy(kin, a.phi, a.theta)
    residual = np.linalg.norm(wrench - q_numpy @ a.lambda_)
    assert residual < 1e-6
    assert residual == pytest.approx(a.residual, abs=1e-8)
    lo, hi = quad.thrust_limits.T
    assert np.all(a.lambda_ >= lo - 1e-9) and np.all(a.lambda_ <= hi + 1e-9)


def test_hover_balances_gravity(quad):
    a = quad.hover(NORMAL_FORM)
    kin = quad.kinematics(NORMAL_FORM, a.phi, a.theta)
    force = wrench_matrix_numpy(kin, a.phi, a.theta) @ a.lambda_
    np.testing.assert_allclose(force[:3], [0, 0, quad.total_mass * quad.gravity], atol=1e-6)
    np.testing.assert_allclose(force[3:], 0.0, atol=1e-6)
    # README: the constrained minimum needs ||λ|| = 36.417 N in the normal form.
    assert np.linalg.norm(a.lambda_) == pytest.approx(36.417, abs=2e-3)


def test_feasibility_fig6c_is_raised_by_the_avoidance(quad):
    q, att = NORMAL_FORM, dragon.fig6c_attitude()
    plain = quad.allocate(q, quad.gravity_wrench(att), singularity_avoidance=False)
    f_plain = quad.feasibility(q, phi=plain.phi, attitude=att)
    np.testing.assert_array_equal(f_plain.phi, plain.phi)
    f = quad.feasibility(q, attitude=att)  # φ of the hover allocation, avoidance on
    assert f.f_min > 0 and f.tau_min > 0 and f.phi.shape == (4,)
    # README: τ'_min = 0.033 with φ from the plain hover allocation in the Fig. 6(c) pose, and
    # 0.179 after the singularity avoidance (eq. 82-89) has moved one roll angle.
    assert f_plain.tau_min_fixed_phi == pytest.approx(0.033, abs=2e-3)
    assert f.tau_min_fixed_phi == pytest.approx(0.179, abs=2e-3)
    assert f.tau_min_fixed_phi >= 0.15  # the threshold τ̲ of the avoidance


def test_pose_controller_is_the_pid_law_of_eq23():
    pc = dragon.PoseController("splitted", limits="none")
    mass, inertia = 5.0, np.diag([0.1, 0.2, 0.3])
    e = np.array([0.1, -0.2, 0.05])
    v = np.array([0.01, 0.02, -0.03])
    w = pc.update(mass, inertia, -e, v, np.eye(3), np.zeros(3), 0.025)
    kp, kd = np.array([3.6, 3.6, 2.8]), np.array([4.0, 4.0, 2.8])
    ki = np.array([0.03, 0.03, 1.2])
    g = 9.80665
    # The integral after one step is e·dt (or 0, depending on the discretisation): bound it.
    f_pd = mass * (kp * e - kd * v) + np.array([0, 0, mass * g])
    np.testing.assert_allclose(w.full[:3], f_pd, atol=mass * np.abs(ki * e).max() * 0.025 + 1e-12)
    np.testing.assert_allclose(w.truncated[:3] - w.full[:3], mass * kd * v, atol=1e-12)
    np.testing.assert_allclose(w.position_error, e, atol=1e-15)
    np.testing.assert_allclose(w.full[3:], 0.0, atol=1e-12)


def test_flight_controller_step_at_hover(quad):
    hover = quad.hover(NORMAL_FORM)
    fc = dragon.FlightController(quad, "proposed")
    kin = quad.kinematics(NORMAL_FORM, hover.phi, hover.theta)
    # Root pose such that the CoG sits at the origin, level.
    root_attitude = kin.cog_rotation.T
    root_position = -root_attitude @ kin.cog
    s = fc.step(root_position, np.zeros(3), root_attitude, np.zeros(3), NORMAL_FORM, hover.phi, hover.theta, 0.025)
    np.testing.assert_allclose(s.cog_position, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.lambda_, hover.lambda_, rtol=1e-3)
    assert s.residual < 1e-6 and s.status == "converged"


def test_step_into_equals_step_without_conversion(quad):
    # Two controllers fed the same sequence: one through step (arrays converted per call),
    # one through step_into (preallocated buffers); commands and diagnostics must agree.
    a = dragon.FlightController(quad, "proposed")
    b = dragon.FlightController(quad, "proposed")
    buffers = dragon.StepBuffers(b)
    assert buffers.inputs.shape == (35 + 4 * 4,) and buffers.outputs.shape == (3 * 4 + 7,)
    rng = np.random.default_rng(3)
    phi = theta = np.zeros(4)
    for k in range(30):
        root_p = np.array([0.01 * k, -0.02, 0.005]) + 0.01 * rng.standard_normal(3)
        root_v = 0.05 * rng.standard_normal(3)
        root_w = 0.05 * rng.standard_normal(3)
        target = np.array([0.1, 0.0, 0.2])
        s = a.step(root_p, root_v, np.eye(3), root_w, NORMAL_FORM, phi, theta, 0.025, position_des=target)
        buffers.inp.root_position[:] = root_p
        buffers.inp.root_velocity[:] = root_v
        buffers.inp.root_angular_velocity[:] = root_w
        buffers.inp.q[:] = NORMAL_FORM
        buffers.inp.phi[:] = phi
        buffers.inp.theta[:] = theta
        buffers.inp.position_des[:] = target
        b.step_into(buffers.inputs, buffers.outputs)
        np.testing.assert_array_equal(buffers.out.lambda_, s.lambda_)
        np.testing.assert_array_equal(buffers.out.phi, s.phi)
        np.testing.assert_array_equal(buffers.out.theta, s.theta)
        np.testing.assert_array_equal(buffers.out.cog_position, s.cog_position)
        assert buffers.out.residual[0] == s.residual and buffers.status() == s.status
        assert buffers.out.thrust_gap[0] == s.thrust_gap
        phi, theta = s.phi, s.theta
    with pytest.raises(ValueError, match="inputs: 51 values expected for 4 links"):
        b.step_into(np.zeros(50), buffers.outputs)
    with pytest.raises(ValueError, match="outputs: 19 values expected"):
        b.step_into(buffers.inputs, np.zeros(3))
    with pytest.raises(ValueError, match="contiguous"):
        b.step_into(np.zeros(102)[::2], buffers.outputs)
    buffers.inp.dt[0] = np.nan
    with pytest.raises(ValueError, match="dt"):
        b.step_into(buffers.inputs, buffers.outputs)


def test_bad_inputs_raise_clear_errors(quad):
    w = quad.gravity_wrench()
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\), got \(5,\)"):
        quad.allocate(NORMAL_FORM[:5], w)
    with pytest.raises(ValueError, match=r"wrench: expected shape \(6,\), got \(2, 3\)"):
        quad.allocate(NORMAL_FORM, w.reshape(2, 3))
    with pytest.raises(ValueError, match="wrench: element 2 .* not finite"):
        quad.allocate(NORMAL_FORM, [0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="not finite"):
        quad.kinematics(NORMAL_FORM, [0, 0, np.inf, 0], None)
    with pytest.raises(TypeError, match="real"):
        quad.allocate(NORMAL_FORM.astype(complex), w)
    with pytest.raises(TypeError):
        quad.allocate(["a", "b", "c", "d", "e", "f"], w)
    with pytest.raises(TypeError):
        quad.allocate(NORMAL_FORM, w.astype(bool))
    with pytest.raises(ValueError, match="limit"):
        quad.allocate(np.array([0, 3.0, 0, 1.57, 0, 1.57]), w)  # beyond the joint limit
    with pytest.raises(ValueError, match="method"):
        quad.allocate(NORMAL_FORM, w, method="magic")
    with pytest.raises(ValueError, match=r"attitude: expected shape \(3, 3\)"):
        quad.feasibility(NORMAL_FORM, attitude=np.eye(4))
    with pytest.raises(ValueError, match="dt"):
        dragon.PoseController().update(5.0, np.eye(3), np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="rotation"):
        dragon.PoseController().update(5.0, np.eye(3), np.zeros(3), np.zeros(3), 2 * np.eye(3), np.zeros(3), 0.01)
    with pytest.raises(ValueError):
        dragon.Robot.from_file("/nonexistent/robot.toml")


def test_float32_and_lists_are_accepted(quad):
    a = quad.allocate(list(NORMAL_FORM), quad.gravity_wrench().astype(np.float32))
    b = quad.allocate(NORMAL_FORM, quad.gravity_wrench())
    np.testing.assert_allclose(a.lambda_, b.lambda_, rtol=1e-5)
    # Non-contiguous views are read correctly.
    q2 = np.stack([NORMAL_FORM, np.zeros(6)], axis=1)[:, 0]
    assert not q2.flags["C_CONTIGUOUS"]
    np.testing.assert_allclose(quad.kinematics(q2).wrench_matrix, quad.kinematics(NORMAL_FORM).wrench_matrix)


def test_robot_from_file_equals_the_builtin_quad():
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[3] / "models" / "dragon_quad.toml"
    robot = dragon.Robot.from_file(path)
    assert robot.total_mass == pytest.approx(dragon.Robot.quad().total_mass)


@pytest.mark.parametrize("torque_min", [-7.0, 0.0])
def test_max_contact_force_meets_eq70_71_101_102_and_the_joint_only_closed_form(quad, torque_min):
    r = quad.max_contact_force(width=0.1, torque_min=torque_min)
    assert r.status.startswith("Solved")
    f, p = r.f_in, r.rotor_positions
    # The internal wrench is self-balanced (eq. 70-71) and within the cones of eq. 101.
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-6)
    np.testing.assert_allclose(np.cross(p, f).sum(axis=0), 0.0, atol=1e-6)
    assert np.all(np.linalg.norm(f[:, :2], axis=1) <= 10.0 + 1e-6)
    assert np.all(r.tau_q <= 7.0 + 1e-6) and np.all(r.tau_q >= torque_min - 1e-6)
    # Joint torque alone: τ_q = −f_c g within [τ_min, τ_max] (eq. 98, 102), solved by hand.
    g = r.contact_joint_torque
    with np.errstate(divide="ignore", invalid="ignore"):
        bounds = np.where(g < 0, 7.0 / -g, np.where(g > 0, -torque_min / g, np.inf))
    assert r.f_c_joint_only == pytest.approx(bounds.min(), rel=1e-5, abs=1e-6)
    np.testing.assert_allclose(r.tau_q_joint_only, -r.f_c_joint_only * g, atol=1e-5)
    assert r.f_c >= r.f_c_joint_only - 1e-6
    assert np.linalg.norm(r.contact_points[0] - r.contact_points[1]) == pytest.approx(0.1, abs=1e-9)


def test_max_contact_force_bad_input(quad):
    with pytest.raises(ValueError, match="width"):
        quad.max_contact_force(width=-0.1)
    with pytest.raises(ValueError):
        quad.max_contact_force(thrust_max=float("nan"))
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\)"):
        quad.max_contact_force(q=np.zeros(4))


def _d_conv_unstable(w, z, c_i_phi, k_tau=(15.0, 0.3, 5.0)):
    """D_conv(s) = s^3 (s^2 + k_d s + k_p) + k_p (k_td s^2 + k_tp s + k_ti)(1 - c I_phi s^2)
    (docs/src/fidelity.md item 6), its roots by numpy (companion eigenvalues, not Routh)."""
    kp, kd = w * w, 2.0 * z * w
    ktp, kti, ktd = k_tau
    poly = np.polyadd(np.polymul([1.0, 0.0, 0.0, 0.0], [1.0, kd, kp]), kp * np.polymul([ktd, ktp, kti], [-c_i_phi, 0.0, 1.0]))
    return np.roots(poly).real.max() >= 0.0


@pytest.mark.parametrize("i_phi", [5.68e-3, 5.68e-2])
def test_servo_region_boundaries_are_the_roots_of_the_loops_for_the_roll_inertia(quad, i_phi):
    # Robot.servo_region (aerolink_analysis::servo_region, Routh-Hurwitz) against numpy's roots
    # of D_conv and the closed form of eq. 38, from its couplings c (eq. 157).
    omegas = [15.0, 40.0, 150.0]
    a = quad.servo_region(dragon.normal_form(), omegas, i_phi, dragon.fig6c_attitude(), zeta=[0.1, 0.7])
    assert a["roll_inertia"] == i_phi and [axis for axis, _ in a["couplings"]] == [0, 1]
    c = max(c for _, c in a["couplings"])
    grid = 0.005 * np.arange(1, 301)
    for j, w in enumerate(omegas):
        # eq. 38: unstable iff k_d <= k_p k_td c I_phi, i.e. zeta <= w k_td c I_phi / 2.
        assert a["eq38"][j] == pytest.approx(max([z for z in grid if z <= w * 5.0 * c * i_phi / 2.0], default=0.0))
        by_roots = max([z for z in grid if any(_d_conv_unstable(w, z, cc * i_phi) for _, cc in a["couplings"])], default=0.0)
        assert a["d_conv"][j] == pytest.approx(by_roots), (w, a["d_conv"][j], by_roots)
        for k, z in enumerate([0.1, 0.7]):
            assert a["critical_roll_inertia"][j][k] == pytest.approx(2.0 * z / (w * 5.0 * c), rel=1e-9)
    # The boundaries grow with I_phi: at 10 x the quad's, eq. 38 alone reaches zeta 0.5 at 150 rad/s.
    if i_phi > 0.01:
        assert a["eq38"][2] >= 0.5


def test_servo_region_bad_input(quad):
    q, att = dragon.normal_form(), dragon.fig6c_attitude()
    for bad in [float("nan"), -1.0, 1e4]:
        with pytest.raises(ValueError, match="roll_inertia"):
            quad.servo_region(q, [25.0], bad, att)
    with pytest.raises(ValueError, match="omega_n"):
        quad.servo_region(q, [25.0, 0.0], 0.01, att)
    with pytest.raises(ValueError, match="zeta"):
        quad.servo_region(q, [25.0], 0.01, att, zeta=[float("inf")])
