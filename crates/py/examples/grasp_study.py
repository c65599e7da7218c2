"""Grasp robustness (issue 16 item 3): the grasp scenarios over their object masses x seeds
-> held, Alg. 2's mass-estimate error, recovery time after the hand-over; a study of
aerolink.sweep ("grasp").

    MPLBACKEND=Agg python crates/py/examples/grasp_study.py [--full] [--workers N]
        [--backend local|ray] [--out DIR] [--resume]

The object masses are the scenarios' own: the box 0.32 kg (``grasp-box``), the cylinder 1.0 kg
(``grasp-cylinder``) -- the Python API (``sim.run_manipulation``) has no object-mass parameter, so
the 0.2-1.2 kg range of the issue is covered by these two points. Small grid (the test command):
both objects x 2 seeds, 10 s runs (the hand-over is at about 7.2 s, recovery about 1 s after).
``--full``: both x 8 seeds at the scenarios' default durations (22 s, 28 s). Writes
DIR/grasp_study.parquet and DIR/grasp_study.png.
"""

import argparse
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from aerolink import sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="8 seeds per object at the default durations")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    parser.add_argument("--resume", action="store_true", help="keep the points already in DIR/grasp_study.parquet")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    study = sweep.Study(
        "grasp",
        grid={"scenario": ["grasp-box", "grasp-cylinder"]},
        samples=8 if args.full else 2,
        fixed={} if args.full else {"duration": 10.0},
        seed=16,
    )
    started = time.perf_counter()
    results = sweep.run(
        study, backend=args.backend, workers=args.workers, out=args.out / "grasp_study.parquet", resume=args.resume
    )
    wall = time.perf_counter() - started
    print(f"{results!r}; wall {wall:.1f} s")

    mass = results.column("object_mass").astype(float)
    held = results.column("held").astype(bool)
    err = np.array([np.nan if v is None else v for v in results.column("mass_estimate_error")], dtype=float)
    rec = np.array([np.nan if v is None else v for v in results.column("recovery_time")], dtype=float)
    for m in sorted(set(mass)):
        sel = mass == m
        print(
            f"object {m:.2f} kg: held {held[sel].sum()}/{sel.sum()}, mass-estimate error "
            f"{np.nanmean(err[sel]):+.3f} kg (min {np.nanmin(err[sel]):+.3f}, max {np.nanmax(err[sel]):+.3f}), "
            f"recovery {np.nanmean(rec[sel]):.2f} s (max {np.nanmax(rec[sel]):.2f})"
        )

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8), constrained_layout=True)
    jitter = (np.random.default_rng(0).random(len(mass)) - 0.5) * 0.04
    for ax, values, label in [(axes[0], err, "mass estimate error [kg]"), (axes[1], rec, "recovery time after hand-over [s]")]:
        ax.scatter(mass[held] + jitter[held], values[held], marker="o", label="held")
        ax.scatter(mass[~held] + jitter[~held], values[~held], marker="x", color="C3", label="not held")
        ax.set_xlabel("object mass [kg]")
        ax.set_ylabel(label)
        ax.set_xlim(0.1, 1.3)
        ax.grid(alpha=0.3)
    axes[0].axhline(0.0, color="k", lw=0.8)
    axes[1].axhline(1.5, color="k", lw=0.8, ls="--", label="1.5 s (acceptance)")
    axes[1].legend(loc="best")
    grid = "full" if args.full else "small"
    fig.suptitle(f"Grasp robustness ({grid} grid: {len(results)} runs, {wall:.0f} s on {results.workers} {results.backend} workers)")
    path = args.out / "grasp_study.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
