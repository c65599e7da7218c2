"""Fig. 13-like plots: gimbal roll angles φ_i and the root-link gyro during the aerial
transformation (Fig. 12 scenario) for the proposed and the conventional controller, flown in
the simulator with aerolink.sim.run.

    MPLBACKEND=Agg python crates/py/examples/transformation.py [--duration 30] [--out DIR]

Writes DIR/fig13_transformation.png.
"""

import argparse
import pathlib

import matplotlib.pyplot as plt
import numpy as np

from aerolink import sim


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the scenario's 30 s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    controllers = ["proposed", "conventional"]
    results = {c: sim.run("transform", controller=c, duration=args.duration, seed=args.seed) for c in controllers}

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True, sharey="row", constrained_layout=True)
    for col, c in enumerate(controllers):
        r = results[c]
        for i in range(r.phi.shape[1]):
            axes[0, col].plot(r.time, r.phi[:, i], label=f"$\\phi_{i + 1}$")
        for k, axis in enumerate("xyz"):
            axes[1, col].plot(r.time, r.gyro[:, k], lw=0.8, label=f"$\\omega_{axis}$")
        rms = ", ".join(f"{v:.3f}" for v in r.rms_e_r)
        axes[0, col].set_title(f"{c}: RMS $e_r$ = [{rms}] m, $\\dot\\phi$ RMS {r.gimbal_rate_rms:.3f} rad/s ({r.outcome})", fontsize=9)
        axes[1, col].set_xlabel("time [s]")
        print(f"{c}: {r.outcome}, RMS e_r {r.rms_e_r} m, RMS e_R {r.rms_e_rot} rad, gimbal rate RMS {r.gimbal_rate_rms:.4f} rad/s, wall {r.wall_time:.1f} s")
    axes[0, 0].set_ylabel("gimbal roll angle $\\phi_i$ [rad]")
    axes[1, 0].set_ylabel("gyro, root link [rad/s]")
    axes[0, 1].legend(loc="upper right", fontsize=8)
    axes[1, 1].legend(loc="upper right", fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle("Aerial transformation (Fig. 12 scenario): gimbal angles and gyro, cf. Fig. 13")
    path = args.out / "fig13_transformation.png"
    fig.savefig(path, dpi=120)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
