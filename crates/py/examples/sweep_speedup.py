"""Speed-up of an aerolink.sweep study with 2 workers over 1 worker, measured in one run (the
same study twice, each from a fresh pool, results compared point by point).

    python crates/py/examples/sweep_speedup.py [--points 8] [--duration 6.0] [--backend local|ray]

The study: ``points`` seeded runs of the "oscillation" study at a stable servo (omega_n 25 rad/s,
zeta 0.7, proposed controller; the Fig. 6(c) pose for ``duration`` s, about 1 s of wall time
each). Prints the wall times, the time spent in the point function, the speed-up and the load
average before and after (the machine may be shared: others' processes take CPUs from both
runs alike).
"""

import argparse
import os
import time

from aerolink import sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=8)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    args = parser.parse_args()

    study = sweep.Study(
        "oscillation",
        samples=args.points,
        fixed={"omega_n": 25.0, "zeta": 0.7, "controller": "proposed", "duration": args.duration},
        seed=1,
    )
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} CPUs)")
    walls, rows = {}, {}
    for workers in (1, 2):
        started = time.perf_counter()
        r = sweep.run(study, backend=args.backend, workers=workers, progress=False)
        walls[workers] = time.perf_counter() - started
        rows[workers] = r.results()
        inside = sum(row["wall_time"] for row in r.rows)
        cpu = sum(row["cpu_time"] for row in r.rows)
        print(
            f"{workers} worker(s): {walls[workers]:.2f} s wall; in the point function {inside:.2f} s wall, "
            f"{cpu:.2f} s CPU ({100 * cpu / inside:.0f} % of it on a CPU)"
        )
    assert rows[1] == rows[2], "results differ between 1 and 2 workers"
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"speed-up 2 workers / 1 worker: {walls[1] / walls[2]:.2f}x ({args.points} runs of {args.duration} s, {args.backend})")


if __name__ == "__main__":
    main()
