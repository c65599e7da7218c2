"""Speed-up of an aerolink.sweep study with 2 workers over 1 worker, measured in one run (the
same study twice, each from a fresh pool, results compared point by point).

    python crates/py/examples/sweep_speedup.py [--points 8] [--duration 2.0] [--backend local|ray]

The study: ``points`` hover flights of ``duration`` s (sim.run, seeded per point). Prints the
wall times, the speed-up and the load average before and after (the machine may be shared).
"""

import argparse
import os
import time

from aerolink import sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=8)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    args = parser.parse_args()

    study = sweep.Study("flight", grid={"scenario": ["hover"]}, samples=args.points, fixed={"duration": args.duration}, seed=1)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} CPUs)")
    walls, rows = {}, {}
    for workers in (1, 2):
        started = time.perf_counter()
        r = sweep.run(study, backend=args.backend, workers=workers, progress=False)
        walls[workers] = time.perf_counter() - started
        rows[workers] = r.results()
        cpu = sum(row["wall_time"] for row in r.rows)
        print(f"{workers} worker(s): {walls[workers]:.2f} s wall, {cpu:.2f} s in the point function")
    assert rows[1] == rows[2], "results differ between 1 and 2 workers"
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"speed-up 2 workers / 1 worker: {walls[1] / walls[2]:.2f}x ({args.points} hover runs of {args.duration} s, {args.backend})")


if __name__ == "__main__":
    main()
