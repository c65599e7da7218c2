"""The oscillation region by simulation (issue 16 item 3; docs/src/fidelity.md item 6): the
Fig. 6(c) pose (``vertical-rhombus``) with the gimbal roll servos of eq. 13 at natural frequency
omega_n x damping ratio zeta, for the conventional and the proposed controller -> diverged /
oscillating (gyro power above 1 Hz) / RMS e_R; a study of aerolink.sweep ("oscillation").
Drawn beside the App. C-D analysis boundaries of fidelity.md item 6 (D_conv continuous and
40 Hz + one period; eq. 163 for the proposed method), copied from there.

    MPLBACKEND=Agg python crates/py/examples/oscillation_study.py [--full] [--workers N]
        [--backend local|ray] [--out DIR] [--resume]

Small grid (the test command): omega_n 25, 94 rad/s x zeta 0.02, 0.7 x both controllers, 3 s
runs. ``--full``: omega_n 10, 15, 25, 40, 60, 94, 150, 250 x zeta 0.02, 0.05, 0.1, 0.2, 0.4, 0.7
x both, 6 s runs (96 runs). sim.run's divergence bound is the simulator's default (100 rad/s on
|omega_root| + sum |q_dot|), not the 1000 of fidelity.md's simulated table. Writes
DIR/oscillation_study.parquet and DIR/oscillation_study.png.
"""

import argparse
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from aerolink import sweep

#: fidelity.md item 6: largest unstable zeta per omega_n (0.005 grid), Fig. 6(c), our I_phi.
ANALYSIS_OMEGA = [10, 15, 25, 40, 60, 94, 150, 250]
ANALYSIS = {
    "conventional": {
        "D_conv continuous": [1.5, 0.18, 0.105, 0.07, 0.055, 0.05, 0.055, 0.08],
        "D_conv 40 Hz + 1 period": [1.5, 0.175, 0.07, 0.005, 0.0, 0.0, 0.02, 0.0],
    },
    "proposed": {"eq. 163": [0.035, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]},
}
STYLE = {"D": ("x", "C3", "diverged"), "O": ("o", "C1", "oscillating (> 1e-2)"), "o": ("o", "C8", "weakly (> 1e-3)"), ".": ("s", "C2", "stable")}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="the 8 x 6 grid of fidelity.md, 6 s runs")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    parser.add_argument("--resume", action="store_true", help="keep the points already in DIR/oscillation_study.parquet")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    if args.full:
        omegas, zetas, duration = ANALYSIS_OMEGA, [0.02, 0.05, 0.1, 0.2, 0.4, 0.7], 6.0
    else:
        omegas, zetas, duration = [25, 94], [0.02, 0.7], 3.0
    study = sweep.Study(
        "oscillation",
        grid={"controller": ["conventional", "proposed"], "omega_n": [float(w) for w in omegas], "zeta": zetas},
        fixed={"duration": duration},
        seed=6,
    )
    started = time.perf_counter()
    results = sweep.run(
        study, backend=args.backend, workers=args.workers, out=args.out / "oscillation_study.parquet", resume=args.resume
    )
    wall = time.perf_counter() - started
    print(f"{results!r}; wall {wall:.1f} s")

    rows = results.rows
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2), constrained_layout=True, sharey=True)
    for ax, controller in zip(axes, ["conventional", "proposed"]):
        mine = [r for r in rows if r["controller"] == controller]
        print(f"{controller}: (omega_n, zeta) verdict / gyro power above 1 Hz [(rad/s)^2]")
        for r in mine:
            when = f" at {r['diverged_at']:.2f} s" if r["diverged_at"] is not None else ""
            power = r["gyro_power_above_1hz"]
            # None: the run diverged before the simulator's metric window.
            power_text = "(no metric window)" if power is None else f"{power:.2e}"
            print(f"  ({r['omega_n']:6.1f}, {r['zeta']:4.2f}) {r['verdict']}{when} {power_text}")
        for verdict, (marker, color, label) in STYLE.items():
            sel = [r for r in mine if r["verdict"] == verdict]
            if sel:
                ax.scatter([r["omega_n"] for r in sel], [r["zeta"] for r in sel], marker=marker, color=color, s=60, label=f"sim: {label}")
        for (name, boundary), ls in zip(ANALYSIS[controller].items(), ["-", "--"]):
            z = np.maximum(boundary, 1e-3)
            ax.step(ANALYSIS_OMEGA, z, where="mid", color="k", ls=ls, lw=1.0, label=f"analysis: {name}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(0.01, 6.0)
        ax.set_xlabel(r"gimbal roll servo $\omega_n$ [rad/s]")
        ax.set_title(f"{controller} (unstable below the lines)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel(r"damping ratio $\zeta$")
    grid = "full" if args.full else "small"
    fig.suptitle(f"Fig. 6(c) pose, {grid} grid: {len(results)} runs of {duration:.0f} s, {wall:.0f} s on {results.workers} {results.backend} workers")
    path = args.out / "oscillation_study.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
