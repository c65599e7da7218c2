"""Speed of the Python package against Rust and against plain numpy/scipy, in one run.

    python crates/py/bench/bench_step.py [--cargo] [--pairs 2000] [--quick]

1. One full control step of the quad (kinematics -> splitted pose control -> two-stage
   allocation) called from Python: aerolink.dragon.FlightController.step, same inputs as the
   criterion bench `control_step_quad/*/normal_form` (benches/control_step.rs), and the same
   step through FlightController.step_into with preallocated buffers (dragon.StepBuffers).
2. The same step in Rust: criterion's median from target/criterion/control_step_quad/
   <method>/normal_form/new/estimates.json. `--cargo` first runs
   `cargo bench --bench control_step -- control_step_quad/` (a few minutes); without it the
   figures of the last criterion run are read (their date is printed).
3. A straightforward numpy implementation of the same step written here (forward kinematics
   from models/dragon_quad.toml, the PID of eq. 23-29, the two-stage allocation by
   pseudo-inverse iterations of eq. 50-53 and eq. 65-67), i.e. what a researcher would write.
   It is checked against robot.kinematics and against the Rust paper-literal allocation.
4. A 400 x 400 placement map (5 mm grid on the 2 m bar, det and trace of the exact gramian, two
   modes): Bar.placement_map from Python vs a numpy/scipy loop of the same maths (Rayleigh-Ritz
   modes with 8 cantilever functions + scipy.linalg.solve_continuous_lyapunov per pair), timed
   on `--pairs` random pairs and extrapolated to the 79,800 pairs l1 < l2 of the map.
"""

import argparse
import datetime
import json
import math
import pathlib
import subprocess
import time
import timeit

import numpy as np
import scipy.linalg as sla

import aerolink
from aerolink import dragon, rvm

ROOT = pathlib.Path(__file__).resolve().parents[3]
NORMAL_FORM = np.array([0.0, math.pi / 2, 0.0, math.pi / 2, 0.0, math.pi / 2])
DT = 0.025


def best_per_call(fn, repeat=7, min_time=0.3):
    """Median over `repeat` timeit runs of the time per call [s] (criterion reports medians too)."""
    timer = timeit.Timer(fn)
    number, _ = timer.autorange()
    number = max(number, int(number * min_time / 0.2))
    return float(np.median(timer.repeat(repeat=repeat, number=number))) / number


# ----------------------------------------------------------------------------- numpy step


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def axis_rotation(axis, angle):
    k = skew(np.asarray(axis, float))
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def inertia_of(i):
    ixx, iyy, izz, ixy, ixz, iyz = i
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def point_inertia(m, r):
    return m * (r @ r * np.eye(3) - np.outer(r, r))


class NumpyDragon:
    """The quad from models/dragon_quad.toml, kinematics + control + allocation in numpy."""

    def __init__(self, path):
        import tomllib

        d = tomllib.loads(path.read_text())
        self.g = d.get("gravity", 9.80665)
        self.base = d.get("base_link", 0)
        self.links = d["link"]
        self.gimbal = d["gimbal"]
        self.joint = d["joint"]
        self.n = len(self.links)
        gm = self.gimbal
        self.mass = sum(l["mass"] for l in self.links) + (self.n - 1) * self.joint["inter_joint"]["mass"]
        self.mass += self.n * (gm["roll_module"]["mass"] + gm["pitch_module"]["mass"])
        self.thrust_limits = gm["thrust_limits"]
        self.kp = np.array([3.6, 3.6, 2.8]); self.ki = np.array([0.03, 0.03, 1.2]); self.kd = np.array([4.0, 4.0, 2.8])
        self.kp_r = np.array([15.0, 15.0, 10.0]); self.ki_r = np.array([0.3, 0.3, 0.1]); self.kd_r = np.array([5.0, 5.0, 5.0])
        self.int_p = np.zeros(3); self.int_r = np.zeros(3)

    def kinematics(self, q, phi, theta):
        j, gm = self.joint, self.gimbal
        R, o = np.eye(3), np.zeros(3)
        mm, sm = np.zeros(3), np.zeros((3, 3))
        link_R, link_o = [], []
        for i, link in enumerate(self.links):
            link_R.append(R); link_o.append(o)
            r = o + R @ link["cog"]
            mm += link["mass"] * r
            sm += R @ inertia_of(link["inertia"]) @ R.T + point_inertia(link["mass"], r)
            if i + 1 < self.n:
                ri = R @ axis_rotation(j["pitch_axis"], q[2 * i])
                oi = o + R @ j["pitch_origin"]
                ij = j["inter_joint"]
                r = oi + ri @ ij["cog"]
                mm += ij["mass"] * r
                sm += ri @ inertia_of(ij["inertia"]) @ ri.T + point_inertia(ij["mass"], r)
                o = oi + ri @ j["yaw_origin"]
                R = ri @ axis_rotation(j["yaw_axis"], q[2 * i + 1])
        roll_R, rotor_o = [], []
        rm, pm = gm["roll_module"], gm["pitch_module"]
        for i in range(self.n):
            rr = link_R[i] @ rot_x(phi[i])
            rt = rr @ rot_y(theta[i])
            ro = link_o[i] + link_R[i] @ gm["roll_origin"]
            to = ro + rr @ np.array([0.0, 0.0, gm["pitch_offset"]])
            rc, pc = ro + rr @ rm["cog"], to + rt @ pm["cog"]
            mm += rm["mass"] * rc + pm["mass"] * pc
            sm += rr @ inertia_of(rm["inertia"]) @ rr.T + point_inertia(rm["mass"], rc)
            sm += rt @ inertia_of(pm["inertia"]) @ rt.T + point_inertia(pm["mass"], pc)
            roll_R.append(rr); rotor_o.append(to)
        cog = mm / self.mass
        b = link_R[self.base]
        inertia = b.T @ (sm - point_inertia(self.mass, cog)) @ b
        return {
            "cog": cog, "cog_rotation": b, "inertia": inertia,
            "link_R": np.array([b.T @ r for r in link_R]),
            "roll_R": np.array([b.T @ r for r in roll_R]),
            "p": np.array([b.T @ (x - cog) for x in rotor_o]),
        }

    def pose_control(self, kin, root_p, root_v, root_R, root_w, dt):
        """Splitted control, eq. 40-44 (no limits: they are inactive at these errors)."""
        off = root_R @ kin["cog"]
        p = root_p + off
        v = root_v + np.cross(root_R @ root_w, off)
        R = root_R @ kin["cog_rotation"]
        w = kin["cog_rotation"].T @ root_w
        e_r, e_v = -p, -v
        m = 0.5 * (R.T - R)  # R_des = I: e_R = ½ (R − Rᵀ)^∨, paper sign −e_R
        e_R = -np.array([m[2, 1], m[0, 2], m[1, 0]])
        self.int_p += e_r * dt
        self.int_r += e_R * dt
        f_ff = np.array([0.0, 0.0, self.mass * self.g])
        f_tr = R.T @ (self.mass * (self.kp * e_r + self.ki * self.int_p) + f_ff)
        f = R.T @ (self.mass * (self.kp * e_r + self.ki * self.int_p + self.kd * e_v) + f_ff)
        I = kin["inertia"]
        t_tr = I @ (self.kp_r * e_R + self.ki_r * self.int_r)
        t = I @ (self.kp_r * e_R + self.ki_r * self.int_r - self.kd_r * w) + np.cross(w, I @ w)
        return np.concatenate([f, t]), np.concatenate([f_tr, t_tr])

    def allocate(self, q, phi, theta, w, w_tr, iterations=10, tol=1e-6):
        """Stage 1 (eq. 50-53) and stage 2 (eq. 65-67) by pseudo-inverse iterations."""
        n = self.n
        lo, hi = self.thrust_limits
        for _ in range(iterations):  # stage 1: vectored forces in the link frames
            kin = self.kinematics(q, phi, theta)
            Qt = np.hstack([np.vstack([r, skew(p) @ r]) for r, p in zip(kin["link_R"], kin["p"])])
            f = (Qt.T @ np.linalg.solve(Qt @ Qt.T, w_tr)).reshape(n, 3)
            lam = np.linalg.norm(f, axis=1)
            new_phi = np.arctan2(-f[:, 1], f[:, 2])
            new_theta = np.arctan2(f[:, 0], -f[:, 1] * np.sin(new_phi) + f[:, 2] * np.cos(new_phi))
            done = max(np.abs(new_phi - phi).max(), np.abs(new_theta - theta).max()) < tol
            phi, theta = new_phi, new_theta
            if done:
                break
        sel = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
        for _ in range(iterations):  # stage 2: φ fixed, roll-plane forces
            kin = self.kinematics(q, phi, theta)
            Qp = np.hstack([np.vstack([r @ sel, skew(p) @ r @ sel]) for r, p in zip(kin["roll_R"], kin["p"])])
            f = (Qp.T @ np.linalg.solve(Qp @ Qp.T, w)).reshape(n, 2)
            lam = np.linalg.norm(f, axis=1)
            new_theta = np.arctan2(f[:, 0], f[:, 1])
            done = np.abs(new_theta - theta).max() < tol
            theta = new_theta
            if done:
                break
        return np.clip(lam, lo, hi), phi, theta

    def step(self, root_p, root_v, root_R, root_w, q, phi, theta, dt):
        kin = self.kinematics(q, phi, theta)
        w, w_tr = self.pose_control(kin, root_p, root_v, root_R, root_w, dt)
        return self.allocate(q, phi, theta, w, w_tr)


# ------------------------------------------------------------------------ placement (numpy)

ROOTS = np.array([1.875104069, 4.694091133, 7.854757438, 10.99554073, 14.13716839, 17.27875953, 20.42035225, 23.56194490])


def cantilever_basis(x, length):
    """Clamped-free modes (unit mass-normalised for ρA = 1) and slopes at x, 8 functions."""
    b = ROOTS / length
    s = (np.cosh(ROOTS) + np.cos(ROOTS)) / (np.sinh(ROOTS) + np.sin(ROOTS))
    bx = np.outer(np.atleast_1d(x), b)
    phi = np.cosh(bx) - np.cos(bx) - s * (np.sinh(bx) - np.sin(bx))
    dphi = b * (np.sinh(bx) + np.sin(bx) - s * (np.cosh(bx) - np.cos(bx)))
    return phi, dphi


class NumpyBar:
    """Rayleigh-Ritz model of the bar with point masses and rotary inertias (the maths a
    researcher would write with numpy/scipy), 2 modes, D = α I, gramian of [δ̇; δ]."""

    def __init__(self, bar):
        self.length = bar.length
        self.ei = bar.flexural_rigidity
        self.rho_a = bar.mass_per_length
        self.modules = bar.modules
        self.alpha = 0.05
        # Bare bar: M = ρA l I (these functions are orthogonal, ∫φ² = l), K = EI β⁴ l.
        self.m0 = self.rho_a * self.length * np.eye(len(ROOTS))
        self.k0 = self.ei * (ROOTS / self.length) ** 4 * self.length * np.eye(len(ROOTS))

    def metrics(self, positions, modes=2):
        phi, dphi = cantilever_basis(np.asarray(positions), self.length)
        m = self.m0.copy()
        for j, (x, mass, inertia, _) in enumerate(self.modules[: len(positions)]):
            m += mass * np.outer(phi[j], phi[j]) + inertia * np.outer(dphi[j], dphi[j])
        w2, vecs = sla.eigh(self.k0, m, subset_by_index=[0, modes - 1])
        omega = np.sqrt(w2)
        b_modal = vecs.T @ phi.T  # φ_i(l_j) of the mass-normalised Ritz modes, (modes, K)
        a = np.block([[-self.alpha * np.eye(modes), -np.diag(omega**2)], [np.eye(modes), np.zeros((modes, modes))]])
        b = np.vstack([b_modal, np.zeros_like(b_modal)])
        w = sla.solve_continuous_lyapunov(a, -b @ b.T)
        return np.linalg.det(w), np.trace(w)


# ------------------------------------------------------------------------------------- main


def criterion_median(group, bench):
    path = ROOT / "target" / "criterion" / group / bench / "new" / "estimates.json"
    if not path.exists():
        return None, None
    est = json.loads(path.read_text())
    when = datetime.datetime.fromtimestamp(path.stat().st_mtime, datetime.timezone.utc)
    return est["median"]["point_estimate"] * 1e-9, when


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cargo", action="store_true", help="run the criterion bench first")
    parser.add_argument("--pairs", type=int, default=2000, help="pairs timed for the numpy map")
    parser.add_argument("--quick", action="store_true", help="skip the 400 x 400 map")
    args = parser.parse_args()
    print(f"aerolink {aerolink.__version__}, numpy {np.__version__}")

    if args.cargo:
        subprocess.run(["cargo", "bench", "--bench", "control_step", "--", "control_step_quad/", "--warm-up-time", "1", "--measurement-time", "3"], cwd=ROOT, check=True)

    # --- 1. the step from Python, same inputs as benches/control_step.rs
    robot = dragon.Robot.quad()
    results = {}
    for method in ["proposed", "paper"]:
        fc = dragon.FlightController(robot, method)
        state = {"k": 0, "phi": np.zeros(4), "theta": np.zeros(4)}
        root_p = np.array([0.01, -0.02, 0.005]); root_v = np.array([0.01, 0.0, -0.01])
        root_R = np.eye(3); root_w = np.array([0.02, -0.01, 0.03])

        def py_step(fc=fc, state=state, root_p=root_p):
            state["k"] += 1
            root_p[0] = 0.01 * ((state["k"] % 100) / 100.0)
            out = fc.step(root_p, root_v, root_R, root_w, NORMAL_FORM, state["phi"], state["theta"], DT)
            state["phi"], state["theta"] = out.phi, out.theta

        results[method] = best_per_call(py_step)

        # The same step through step_into: preallocated buffers, no conversion per call.
        fc_into = dragon.FlightController(robot, method)
        buffers = dragon.StepBuffers(fc_into)
        buffers.inp.root_position[:] = [0.01, -0.02, 0.005]
        buffers.inp.root_velocity[:] = root_v
        buffers.inp.root_angular_velocity[:] = root_w
        buffers.inp.q[:] = NORMAL_FORM
        buffers.inp.dt[0] = DT
        into_state = {"k": 0}
        inputs, outputs, inp, out = buffers.inputs, buffers.outputs, buffers.inp, buffers.out

        def py_step_into(fc=fc_into, s=into_state):
            s["k"] += 1
            inp.root_position[0] = 0.01 * ((s["k"] % 100) / 100.0)
            fc.step_into(inputs, outputs)
            inp.phi[:] = out.phi
            inp.theta[:] = out.theta

        results[method + "_into"] = best_per_call(py_step_into)

    # --- 3. numpy step, checked first
    nd = NumpyDragon(ROOT / "models" / "dragon_quad.toml")
    rng = np.random.default_rng(0)
    ph, th = rng.uniform(-0.3, 0.3, 4), rng.uniform(-0.3, 0.3, 4)
    kin_np = nd.kinematics(NORMAL_FORM, ph, th)
    kin_rs = robot.kinematics(NORMAL_FORM, ph, th)
    kin_err = max(np.abs(kin_np["p"] - kin_rs.rotor_positions).max(), np.abs(kin_np["inertia"] - kin_rs.inertia).max())
    w = robot.gravity_wrench() + np.array([0.3, -0.2, 1.0, 0.05, -0.04, 0.02])
    lam_np, phi_np, theta_np = nd.allocate(NORMAL_FORM, np.zeros(4), np.zeros(4), w, w)
    lit = robot.allocate(NORMAL_FORM, w, method="paper", singularity_avoidance=False)
    kin_c = robot.kinematics(NORMAL_FORM, phi_np, theta_np)
    np_residual = np.linalg.norm(w - kin_c.wrench_matrix @ lam_np)
    print(f"numpy baseline: kinematics vs Rust max |diff| {kin_err:.1e}; allocation residual {np_residual:.1e}, "
          f"|λ_numpy − λ_rust,paper| max {np.abs(lam_np - lit.lambda_).max():.1e} N")

    nstate = {"k": 0, "phi": np.zeros(4), "theta": np.zeros(4)}
    nroot_p = np.array([0.01, -0.02, 0.005])

    def numpy_step():
        nstate["k"] += 1
        nroot_p[0] = 0.01 * ((nstate["k"] % 100) / 100.0)
        _, nstate["phi"], nstate["theta"] = nd.step(nroot_p, np.array([0.01, 0.0, -0.01]), np.eye(3), np.array([0.02, -0.01, 0.03]), NORMAL_FORM, nstate["phi"], nstate["theta"], DT)

    t_numpy = best_per_call(numpy_step, repeat=3)

    # --- 2. Rust (criterion)
    rust = {m: criterion_median("control_step_quad", f"{d}/normal_form") for m, d in [("proposed", "proposed"), ("paper", "paper_literal")]}

    print("\none full control step of the quad (normal form)")
    print(f"  {'':32} {'time':>10}  {'ratio to Rust':>13}")
    for method in ["proposed", "paper"]:
        t_rust, when = rust[method]
        ratio = f"{results[method] / t_rust:.2f}x" if t_rust else "-"
        print(f"  Python -> Rust, {method:<15} {results[method] * 1e6:8.1f} µs  {ratio:>13}")
        t_into = results[method + "_into"]
        ratio_into = f"{t_into / t_rust:.2f}x" if t_rust else "-"
        print(f"  step_into, {method:<20} {t_into * 1e6:8.1f} µs  {ratio_into:>13}")
        if t_rust:
            print(f"  Rust (criterion), {method:<13} {t_rust * 1e6:8.1f} µs  {'1.00x':>13}   (criterion run of {when:%Y-%m-%d %H:%M} UTC)")
    t_rust_paper = rust["paper"][0]
    print(f"  numpy (written here)            {t_numpy * 1e6:8.1f} µs  "
          + (f"{t_numpy / t_rust_paper:12.0f}x" if t_rust_paper else "-")
          + f"   ({t_numpy / results['paper']:.0f}x the Python call of the Rust step)")

    if args.quick:
        return
    # --- 4. placement map 400 x 400
    bar = rvm.Bar.paper_default()
    t0 = time.perf_counter()
    det_map = bar.placement_map(count=2, metric="det", step=0.005, max_position=2.0)
    t_map = time.perf_counter() - t0
    t0 = time.perf_counter()
    bar.placement_map(count=2, metric="det", step=0.005, max_position=2.0, threads=1)
    t_map1 = time.perf_counter() - t0
    grid = bar.placement_grid(0.005, max_position=2.0)
    nb = NumpyBar(bar)
    n = len(grid)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    pick = rng.choice(len(pairs), size=min(args.pairs, len(pairs)), replace=False)
    t0 = time.perf_counter()
    rel = []
    for k in pick:
        i, j = pairs[k]
        det, _tr = nb.metrics([grid[i], grid[j]])
        rel.append(abs(det / det_map[i, j] - 1))
    t_np = (time.perf_counter() - t0) / len(pick) * len(pairs)
    print(f"\n400 x 400 placement map ({len(pairs)} pairs, det and trace, 2 modes)")
    print(f"  Bar.placement_map from Python   {t_map:8.2f} s   1.00x   (Rust, {aerolink.rvm.__name__}, all cores, with the refinement)")
    print(f"  Bar.placement_map, threads=1    {t_map1:8.2f} s   {t_map1 / t_map:5.2f}x")
    print(f"  numpy/scipy loop (Ritz + Lyapunov) {t_np:5.1f} s   {t_np / t_map:5.1f}x   ({t_np / t_map1:.1f}x the single-thread map)")
    print(f"        (extrapolated from {len(pick)} pairs; "
          f"det agrees to median {np.median(rel):.1e}, max {np.max(rel):.1e} relative)")


if __name__ == "__main__":
    main()
