"""The oscillation region by simulation (issue 16 item 3; docs/src/fidelity.md item 6): the
Fig. 6(c) pose (``vertical-rhombus``) with the gimbal roll servos of eq. 13 at natural frequency
omega_n x damping ratio zeta x gimbal roll inertia I_phi (DRAGON (13), (15), (22), (33)), for the
conventional and the proposed controller -> diverged / oscillating (gyro power above 1 Hz) /
RMS e_R; a study of aerolink.sweep ("oscillation"). Drawn, per I_phi, beside the App. C-D
analysis computed for that I_phi by ``dragon.Robot.servo_region`` (aerolink_analysis::
servo_region): eq. 38 alone (the verdict of ``aerolink dragon oscillation --map``), D_conv
continuous and at 40 Hz + one period (the conventional attitude loop with the servo), eq. 163
(the proposed method).

    MPLBACKEND=Agg python crates/py/examples/oscillation_study.py [--full] [--workers N]
        [--backend local|ray] [--out DIR] [--resume]

I_phi is the inertia distal to each gimbal roll joint about its axis at theta = 0, set by
moving the rotors along their arm (``sim.run(roll_inertia=...)``; world and controller alike);
"own" is the quad's, 5.68e-3 kg m^2 (``sim.roll_inertia_range()``), and the analysis uses the
same value. Small grid (the test command): I_phi own and 3 x own x omega_n 25, 94 rad/s x zeta
0.02, 0.7 x both controllers, 3 s runs (16 runs), the simulator's 1 ms physics step.
``--full``: I_phi 1, 3, 10, 30 x own (the scales of ``dragon oscillation --map``; 30 x own,
0.17 kg m^2, is past eq. 38's critical I_phi of every cell with omega_n >= 94 rad/s, and at
60 rad/s of those with zeta <= 0.6) x omega_n
10, 15, 25, 40, 60, 94, 150, 250 x zeta 0.02, 0.05, 0.1, 0.2, 0.4, 0.7 x both, 6 s runs (384
runs), physics step 0.1 ms. The 1 ms (and 0.5 ms) step is not converged for fast, well-damped servos on heavy gimbals: the
servo's explicit torque on a light link diverges numerically (docs/src/sweep.md, where the
steps are compared cell by cell); the small grid's 16 verdicts are the same at 1, 0.5 and
0.1 ms. sim.run's divergence bound is the simulator's default (100 rad/s on |omega_root| +
sum |q_dot|), not the 1000 of fidelity.md's simulated table. Writes
DIR/oscillation_study.parquet and DIR/oscillation_study.png.
"""

import argparse
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from aerolink import dragon, sim, sweep

FULL_OMEGA = [10.0, 15.0, 25.0, 40.0, 60.0, 94.0, 150.0, 250.0]
FULL_ZETA = [0.02, 0.05, 0.1, 0.2, 0.4, 0.7]
#: Multiples of the quad's own I_phi (--full): the scales of `dragon oscillation --map`.
FULL_SCALES = [1, 3, 10, 30]
#: Physics step of the runs [s]: full grid, small grid (docs/src/sweep.md: step convergence).
PHYSICS_DT = {"full": 1e-4, "small": 1e-3}
#: The analysis lines per controller: (key of Robot.servo_region, label, line style).
ANALYSIS = {
    "conventional": [
        ("eq38", "eq. 38 alone (dragon oscillation --map)", ":"),
        ("d_conv", "D_conv continuous", "-"),
        ("d_conv_sampled", "D_conv 40 Hz + 1 period", "--"),
    ],
    "proposed": [("eq163", "eq. 163", "-"), ("eq163_sampled", "eq. 163, 40 Hz + 1 period", "--")],
}
STYLE = {"D": ("x", "C3", "diverged"), "O": ("o", "C1", "oscillating (> 1e-2)"), "o": ("o", "C8", "weakly (> 1e-3)"), ".": ("s", "C2", "stable")}


def largest_unstable(rows, omega, verdicts):
    """The largest zeta of the grid at omega_n = omega whose verdict is one of `verdicts` (0: none)."""
    return max([r["zeta"] for r in rows if r["omega_n"] == omega and r["verdict"] in verdicts], default=0.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="4 I_phi x the 8 x 6 grid of fidelity.md, 6 s runs")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    parser.add_argument("--resume", action="store_true", help="keep the points already in DIR/oscillation_study.parquet")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    own = sim.roll_inertia_range()[2]
    if args.full:
        omegas, zetas, scales, duration = FULL_OMEGA, FULL_ZETA, FULL_SCALES, 6.0
    else:
        omegas, zetas, scales, duration = [25.0, 94.0], [0.02, 0.7], [1, 3], 3.0
    grid = "full" if args.full else "small"
    inertias = [own * k for k in scales]
    # roll_inertia first: the own-I_phi points keep the indices (and seeds) of the study without it.
    study = sweep.Study(
        "oscillation",
        grid={"roll_inertia": inertias, "controller": ["conventional", "proposed"], "omega_n": omegas, "zeta": zetas},
        fixed={"duration": duration, "physics_dt": PHYSICS_DT[grid]},
        seed=6,
    )
    started = time.perf_counter()
    results = sweep.run(
        study, backend=args.backend, workers=args.workers, out=args.out / "oscillation_study.parquet", resume=args.resume
    )
    wall = time.perf_counter() - started
    print(f"{results!r}; wall {wall:.1f} s")

    robot = dragon.Robot.quad()
    q, attitude = dragon.normal_form(), dragon.fig6c_attitude()
    started = time.perf_counter()
    analysis = {i_phi: robot.servo_region(q, omegas, i_phi, attitude, zeta=[0.7]) for i_phi in inertias}
    print(f"analysis: {time.perf_counter() - started:.1f} s")

    rows = results.rows
    fig, axes = plt.subplots(
        len(inertias), 2, figsize=(10.0, 3.4 * len(inertias)), constrained_layout=True, sharex=True, sharey=True, squeeze=False
    )
    for row_axes, k, i_phi in zip(axes, scales, inertias):
        a = analysis[i_phi]
        print(f"\nI_phi = {i_phi:.4e} kg m^2 ({k} x own); eq. 38's critical I_phi at zeta 0.7 per omega_n: "
              + ", ".join(f"{w:g}: {c[0]:.3g}" for w, c in zip(omegas, a["critical_roll_inertia"])))
        for ax, controller in zip(row_axes, ["conventional", "proposed"]):
            mine = [r for r in rows if r["controller"] == controller and r["roll_inertia"] == i_phi]
            assert all(abs(r["simulated_roll_inertia"] - i_phi) <= 1e-12 * i_phi for r in mine)
            print(f"  {controller}: omega_n | sim largest unstable zeta (D/O, incl. o) | analysis "
                  + ", ".join(key for key, _, _ in ANALYSIS[controller]))
            for j, w in enumerate(omegas):
                sim_b = largest_unstable(mine, w, "DO")
                weak_b = largest_unstable(mine, w, "DOo")
                lines = ", ".join(f"{a[key][j]:.3f}" for key, _, _ in ANALYSIS[controller])
                print(f"    {w:6.1f} | {sim_b:.2f} ({weak_b:.2f}) | {lines}")
            for verdict, (marker, color, label) in STYLE.items():
                sel = [r for r in mine if r["verdict"] == verdict]
                if sel:
                    ax.scatter([r["omega_n"] for r in sel], [r["zeta"] for r in sel], marker=marker, color=color, s=50, label=f"sim: {label}")
            for key, label, ls in ANALYSIS[controller]:
                z = np.maximum(a[key], 1e-3)
                ax.step(omegas, z, where="mid", color="k", ls=ls, lw=1.0, label=f"analysis: {label}")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylim(0.01, 2.0)
            ax.set_title(f"{controller}, $I_\\varphi$ = {i_phi:.3g} kg m$^2$ ({k}x own)", fontsize=9)
            ax.grid(alpha=0.3, which="both")
        row_axes[0].set_ylabel(r"damping ratio $\zeta$")
    for ax in axes[-1]:
        ax.set_xlabel(r"gimbal roll servo $\omega_n$ [rad/s]")
    for column in range(2):
        # One legend per column, below it (the markers of every panel: the union of the rows').
        handles = {}
        for ax in axes[:, column]:
            for h, label in zip(*ax.get_legend_handles_labels()):
                handles.setdefault(label, h)
        axes[-1, column].legend(
            handles.values(), handles.keys(), fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2
        )
    fig.suptitle(
        f"Fig. 6(c) pose, {grid} grid: {len(results)} runs of {duration:.0f} s (physics step {PHYSICS_DT[grid] * 1e3:g} ms), "
        f"{wall:.0f} s on {results.workers} {results.backend} workers\n(the analysis: unstable below its lines)"
    )
    path = args.out / "oscillation_study.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
