"""Fig. 4 of the RVM paper: det W_c and tr W_c of the controllability gramian for two modules
at every pair of positions (l1, l2) on the paper's bar, with the optima marked.

    MPLBACKEND=Agg python crates/py/examples/placement_map.py [--step 0.01] [--out DIR]

Writes DIR/fig4_det.png and DIR/fig4_trace.png.
"""

import argparse
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from aerolink import rvm


def plot(grid, values, title, label, best, path):
    fig, ax = plt.subplots(figsize=(6.0, 5.0), constrained_layout=True)
    half = 0.5 * (grid[1] - grid[0])  # pixel edges, so that pixel centres sit on the grid
    extent = [grid[0] - half, grid[-1] + half, grid[0] - half, grid[-1] + half]
    image = ax.imshow(values, origin="lower", extent=extent, cmap="viridis", aspect="equal")
    fig.colorbar(image, ax=ax, label=label)
    ax.plot(best[1], best[0], "r*", markersize=14, clip_on=False, zorder=5, label=f"max at ({best[0]:.3f}, {best[1]:.3f}) m")
    ax.set_xlabel("position of module 2, $l_2$ [m]")
    ax.set_ylabel("position of module 1, $l_1$ [m]")
    ax.set_title(title)
    ax.legend(loc="lower left")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--step", type=float, default=0.01, help="grid step [m]")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    bar = rvm.Bar.paper_default()
    grid = bar.placement_grid(args.step)
    for metric, name in [("det", "det"), ("trace", "tr")]:
        started = time.perf_counter()
        values = bar.placement_map(count=2, metric=metric, step=args.step)
        elapsed = time.perf_counter() - started
        i, j = np.unravel_index(np.nanargmax(values), values.shape)
        l1, l2 = sorted([grid[i], grid[j]])
        # Only l1 < l2 is distinct (the map is symmetric): show the upper triangle.
        shown = np.where(np.triu(np.ones_like(values, dtype=bool), 1), values, np.nan)
        if metric == "det":
            shown = np.log10(shown)
            label = r"$\log_{10} \det W_c$ (state $[\dot\delta; \delta]$: $\delta$ in kg$^{1/2}$ m, $u$ in N)"
        else:
            label = r"$\mathrm{tr}\, W_c$ (state $[\dot\delta; \delta]$: $\delta$ in kg$^{1/2}$ m, $u$ in N)"
        path = args.out / f"fig4_{metric}.png"
        plot(grid, shown, f"Fig. 4: {name} $W_c$ of two RVMs ({args.step * 1000:.0f} mm grid)", label, (l1, l2), path)
        print(f"{metric}: optimum (l1, l2) = ({l1:.3f}, {l2:.3f}) m, {values.shape} map in {elapsed:.2f} s -> {path}")


if __name__ == "__main__":
    main()
