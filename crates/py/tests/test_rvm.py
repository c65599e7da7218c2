"""aerolink.rvm against independent computations: closed-form cantilever roots (Blevins,
REFERENCES.md), scipy's Lyapunov and Riccati solvers, and the gramian determinant recomputed
with scipy at points of the placement map."""

import numpy as np
import pytest
import scipy.linalg as sla

from aerolink import rvm

# Roots of 1 + cos(x) cosh(x) = 0 (bare cantilever), Blevins Table 8-1 / REFERENCES.md.
CANTILEVER_ROOTS = [1.875104069, 4.694091133, 7.854757438, 10.99554073]


def test_bare_cantilever_frequencies_match_the_closed_form_roots():
    # A massless, inertia-free module changes nothing: the bare clamped-free bar.
    bar = rvm.Bar(modes=4, damping_ratio=0.01, modules=[[2.0, 0.0, 0.0]])
    modes = bar.modes()
    np.testing.assert_allclose(modes.beta_l, CANTILEVER_ROOTS, rtol=1e-8)
    ei, rho_a, length = bar.flexural_rigidity, bar.mass_per_length, bar.length
    expected = np.array(CANTILEVER_ROOTS) ** 2 / length**2 * np.sqrt(ei / rho_a)
    np.testing.assert_allclose(modes.omega, expected, rtol=1e-8)
    np.testing.assert_allclose(modes.frequencies_hz, expected / (2 * np.pi), rtol=1e-8)
    # Also the roots themselves solve the frequency equation.
    x = modes.beta_l
    assert np.all(np.abs(1 + np.cos(x) * np.cosh(x)) < 1e-6 * np.cosh(x))


def test_a_bar_without_modules_gives_the_cantilever_modes_and_no_controllability():
    # No modules at all (a bare cantilever, as a new user tries first).
    bar = rvm.Bar(modes=4, damping_ratio=0.01)
    modes = bar.modes()
    np.testing.assert_allclose(modes.beta_l, CANTILEVER_ROOTS, rtol=1e-8)
    ei, rho_a, length = bar.flexural_rigidity, bar.mass_per_length, bar.length
    expected = np.array(CANTILEVER_ROOTS) ** 2 * np.sqrt(ei / (rho_a * length**4))
    np.testing.assert_allclose(modes.omega, expected, rtol=1e-8)
    assert modes.phi_at_modules.shape == (0, 4) and modes.dphi_at_modules.shape == (0, 4)
    assert np.all(modes.phi_tip > 0)
    assert modes.states == 8
    for name in ["rank", "controllable", "placing", "tilting", "mode_independency"]:
        assert getattr(modes, name) is None, name
    # What needs inputs still refuses, naming what is missing.
    with pytest.raises(ValueError, match="no modules"):
        bar.gramian()


@pytest.mark.parametrize("coordinates", ["state", "energy"])
def test_gramian_solves_the_lyapunov_equation_like_scipy(coordinates):
    bar = rvm.Bar.paper_default()
    a, b = bar.state_space(coordinates=coordinates)
    assert a.shape == (4, 4) and b.shape == (4, 2)
    w = bar.gramian(coordinates=coordinates)
    w_scipy = sla.solve_continuous_lyapunov(a, -b @ b.T)
    np.testing.assert_allclose(w, w_scipy, rtol=1e-8, atol=1e-12 * np.abs(w_scipy).max())
    residual = a @ w + w @ a.T + b @ b.T
    assert np.linalg.norm(residual) <= 1e-9 * (np.linalg.norm(a) * np.linalg.norm(w))


def test_gramian_with_four_modes_and_damping_ratio_matches_scipy():
    bar = rvm.Bar(modes=4, damping_ratio=0.02, modules=[[0.7, 0.4, 2e-3], [1.6, 0.6, 4e-3]])
    a, b = bar.state_space()
    w = bar.gramian()
    np.testing.assert_allclose(
        w, sla.solve_continuous_lyapunov(a, -b @ b.T), rtol=1e-7, atol=1e-10 * np.abs(w).max()
    )


def test_theorem2_gramian_approaches_the_exact_one_for_light_damping():
    bar = rvm.Bar(modes=3, damping_ratio=0.002, modules=[[1.2, 0.5, 3e-3], [1.9, 0.5, 3e-3]])
    exact = bar.gramian(coordinates="energy")
    t2 = bar.gramian(coordinates="energy", kind="theorem2")
    assert np.count_nonzero(t2 - np.diag(np.diag(t2))) == 0
    assert np.linalg.norm(t2 - exact) / np.linalg.norm(exact) < 0.01


def test_lqr_matches_scipy_care():
    bar = rvm.Bar.paper_default()
    a, b = bar.state_space()
    q = np.diag([1.0, 2.0, 3.0, 4.0])
    r = np.array([[0.1, 0.02], [0.02, 0.2]])
    sol = bar.lqr(q, r)
    p = sla.solve_continuous_are(a, b, q, r)
    np.testing.assert_allclose(sol.p, p, rtol=1e-7, atol=1e-9 * np.abs(p).max())
    np.testing.assert_allclose(sol.gain, np.linalg.solve(r, b.T @ p), rtol=1e-7, atol=1e-9)
    eig = np.linalg.eigvals(a - b @ sol.gain)
    np.testing.assert_allclose(np.sort_complex(sol.closed_loop_eigenvalues), np.sort_complex(eig), rtol=1e-6)
    assert np.all(eig.real < 0)


def test_lqr_scalar_weights_mean_multiples_of_identity():
    bar = rvm.Bar.paper_default()
    a, b = bar.state_space()
    sol = bar.lqr(2.0, 0.5)
    p = sla.solve_continuous_are(a, b, 2.0 * np.eye(4), 0.5 * np.eye(2))
    np.testing.assert_allclose(sol.p, p, rtol=1e-7, atol=1e-9 * np.abs(p).max())


def test_placement_map_entries_equal_scipy_gramian_determinants():
    bar = rvm.Bar.paper_default()
    step = 0.1
    grid = bar.placement_grid(step)
    det_map = bar.placement_map(count=2, metric="det", step=step)
    trace_map = bar.placement_map(count=2, metric="trace", step=step)
    n = len(grid)
    assert det_map.shape == (n, n) and trace_map.shape == (n, n)
    np.testing.assert_array_equal(det_map, det_map.T)
    assert np.all(np.isnan(np.diag(det_map)))
    for i, j in [(2, 15), (10, 18), (5, 6), (0, n - 1)]:
        positioned = bar.with_modules(
            [[grid[i], *bar.modules[0, 1:]], [grid[j], *bar.modules[1, 1:]]]
        )
        a, b = positioned.state_space()
        w = sla.solve_continuous_lyapunov(a, -b @ b.T)
        assert det_map[i, j] == pytest.approx(np.linalg.det(w), rel=1e-6)
        assert trace_map[i, j] == pytest.approx(np.trace(w), rel=1e-8)


def test_placement_reproduces_fig4_on_the_50mm_grid():
    bar = rvm.Bar.paper_default()
    det = bar.place(count=2, metric="det", step=0.05)
    trace = bar.place(count=2, metric="trace", step=0.05)
    np.testing.assert_allclose(det.grid_positions, [1.15, 1.95], atol=1e-9)
    np.testing.assert_allclose(trace.grid_positions, [1.25, 1.95], atol=1e-9)
    det_map = bar.placement_map(metric="det", step=0.05)
    i, j = np.unravel_index(np.nanargmax(det_map), det_map.shape)
    grid = bar.placement_grid(0.05)
    assert sorted([grid[i], grid[j]]) == pytest.approx([1.15, 1.95])


def test_feedforward_cancels_the_tip_deflection():
    ff = rvm.Bar.paper_default().feedforward()
    assert ff.thrusts.shape == (2,)
    assert abs(ff.tip_after) < 1e-9 < abs(ff.tip_before)


def test_bad_inputs_raise_value_errors():
    bar = rvm.Bar.paper_default()
    with pytest.raises(ValueError, match="q: expected a scalar or shape \\(4, 4\\)"):
        bar.lqr(np.eye(3), 0.1)
    with pytest.raises(ValueError, match="not finite"):
        bar.lqr(np.full((4, 4), np.nan), 0.1)
    with pytest.raises(ValueError, match="symmetric positive definite"):
        bar.lqr(1.0, -np.eye(2))
    with pytest.raises(TypeError, match="real"):
        bar.lqr(np.eye(4, dtype=complex), 0.1)
    with pytest.raises(ValueError, match="count=2"):
        bar.placement_map(count=3)
    with pytest.raises(ValueError, match="metric"):
        bar.placement_map(metric="volume")
    with pytest.raises(ValueError, match="step"):
        bar.placement_map(step=-0.1)
    with pytest.raises(ValueError):
        rvm.Bar(length=-1.0)
    with pytest.raises(ValueError, match="length"):
        rvm.Bar(length=float("nan"))
    with pytest.raises(ValueError, match="modules"):
        rvm.Bar(modules=[[3.0, 0.5, 1e-3]])  # off the 2 m bar
    with pytest.raises(ValueError, match="modules"):
        rvm.Bar(modules=np.zeros((2, 5)))
    with pytest.raises(ValueError, match="damping"):
        rvm.Bar(modules=[[1.0, 0.5, 1e-3]], damping_ratio=0.0).gramian()
    with pytest.raises(ValueError, match="coordinates"):
        bar.gramian(coordinates="modal")


def test_module_design_is_feasible():
    d = rvm.design_module(starts=4, check_samples=4)
    assert d.r.shape == (2, 3) and d.u.shape == (2, 3)
    np.testing.assert_allclose(np.linalg.norm(d.u, axis=1), 1.0, atol=1e-9)
    assert np.all(np.linalg.norm(d.r, axis=1) <= 0.15 + 1e-9)
    # The objective is (u1 x u2) . e_y (eq. 1), recomputed here.
    assert np.cross(d.u[0], d.u[1])[1] == pytest.approx(d.objective, abs=1e-9)
    assert d.max_residual < 1e-6
