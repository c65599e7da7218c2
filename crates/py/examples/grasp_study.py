"""Grasp robustness (issue 16 item 3): object mass 0.2-1.2 kg x seeds -> held, Alg. 2's
mass-estimate error, recovery time after the hand-over; a study of aerolink.sweep ("grasp").

    MPLBACKEND=Agg python crates/py/examples/grasp_study.py [--full] [--workers N]
        [--backend local|ray] [--out DIR] [--resume]

Both objects keep their shapes (the box 0.2 x 0.15 x 0.15 m, the cylinder 0.125 m x 0.2 m) and
take each mass of the axis (``object_mass`` of ``sim.run_manipulation``; the scenarios' own masses
are 0.32 and 1.0 kg). Small grid (the test command): the box at 0.2, 0.7 and 1.2 kg, one seed,
10 s runs (the hand-over is at about 7.2 s, the recovery about 1 s after). ``--full``: both objects
x 0.2, 0.4, ..., 1.2 kg x 4 seeds at the scenarios' default durations (22 s, 28 s). Writes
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

    if args.full:
        grid = {"scenario": ["grasp-box", "grasp-cylinder"], "object_mass": [0.2, 0.4, 0.6, 0.8, 1.0, 1.2]}
    else:
        grid = {"scenario": ["grasp-box"], "object_mass": [0.2, 0.7, 1.2]}
    study = sweep.Study(
        "grasp",
        grid=grid,
        samples=4 if args.full else 1,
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
    shape = np.array([str(v) for v in results.column("scenario")])
    held = results.column("held").astype(bool)
    err = np.array([np.nan if v is None else v for v in results.column("mass_estimate_error")], dtype=float)
    rec = np.array([np.nan if v is None else v for v in results.column("recovery_time")], dtype=float)
    for name, m in sorted(set(zip(shape, mass))):
        sel = (mass == m) & (shape == name)
        print(
            f"{name} {m:.2f} kg: held {held[sel].sum()}/{sel.sum()}, mass-estimate error "
            f"{np.nanmean(err[sel]):+.3f} kg (min {np.nanmin(err[sel]):+.3f}, max {np.nanmax(err[sel]):+.3f}), "
            f"recovery {np.nanmean(rec[sel]):.2f} s (max {np.nanmax(rec[sel]):.2f})"
        )

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8), constrained_layout=True)
    jitter = (np.random.default_rng(0).random(len(mass)) - 0.5) * 0.04
    for ax, values, label in [(axes[0], err, "mass estimate error [kg]"), (axes[1], rec, "recovery time after hand-over [s]")]:
        for name, marker in [("grasp-box", "s"), ("grasp-cylinder", "o")]:
            ok = held & (shape == name)
            bad = ~held & (shape == name)
            short = name.removeprefix("grasp-")
            if ok.any():
                ax.scatter(mass[ok] + jitter[ok], values[ok], marker=marker, label=f"{short}, held")
            if bad.any():
                ax.scatter(mass[bad] + jitter[bad], values[bad], marker="x", color="C3", label=f"{short}, not held")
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
