"""RVM placement for a family of bars (issue 16 item 3): the det-optimal pair of modules on the
paper's aluminium bar (40 mm x 3 mm, two 0.6 kg modules, D = 0.05 I, modules up to 5 cm from the
tip) cut to lengths 1.5-3 m; a study of aerolink.sweep ("placement", Bar.place).

    MPLBACKEND=Agg python crates/py/examples/placement_study.py [--full] [--workers N]
        [--backend local|ray] [--out DIR] [--resume]

Small grid (the test command): 4 lengths, 50 mm placement grid. ``--full``: 16 lengths
(1.5, 1.6, ..., 3.0 m), 25 mm grid (refined by Bar.place in both cases). Writes
DIR/placement_study.parquet and DIR/placement_study.png.
"""

import argparse
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from aerolink import sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="16 lengths on a 25 mm grid")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    parser.add_argument("--resume", action="store_true", help="keep the points already in DIR/placement_study.parquet")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    if args.full:
        lengths, step = [round(1.5 + 0.1 * i, 10) for i in range(16)], 0.025
    else:
        lengths, step = [1.5, 2.0, 2.5, 3.0], 0.05
    study = sweep.Study("placement", grid={"length": lengths}, fixed={"step": step, "metric": "det", "count": 2})
    started = time.perf_counter()
    results = sweep.run(
        study, backend=args.backend, workers=args.workers, out=args.out / "placement_study.parquet", resume=args.resume
    )
    wall = time.perf_counter() - started
    print(f"{results!r}; wall {wall:.1f} s")

    length = results.column("length").astype(float)
    l1 = results.column("l1").astype(float)
    l2 = results.column("l2").astype(float)
    value = results.column("value").astype(float)
    for L, a, b, v in zip(length, l1, l2, value):
        print(f"L = {L:.2f} m: det-optimal pair ({a:.3f}, {b:.3f}) m = ({a / L:.3f}, {b / L:.3f}) L, det W_c {v:.4g}")

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8), constrained_layout=True)
    axes[0].plot(length, l1, "o-", label="$l_1$")
    axes[0].plot(length, l2, "s-", label="$l_2$")
    axes[0].plot(length, length, "k--", lw=0.8, label="tip")
    axes[0].set_xlabel("bar length $L$ [m]")
    axes[0].set_ylabel("det-optimal position [m]")
    axes[0].legend()
    axes[1].plot(length, l1 / length, "o-", label="$l_1 / L$")
    axes[1].plot(length, l2 / length, "s-", label="$l_2 / L$")
    axes[1].set_xlabel("bar length $L$ [m]")
    axes[1].set_ylabel("relative position")
    axes[1].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    grid = "full" if args.full else "small"
    fig.suptitle(f"RVM placement (det $W_c$), {grid} grid: {len(results)} bars, {wall:.0f} s on {results.workers} {results.backend} workers")
    path = args.out / "placement_study.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
