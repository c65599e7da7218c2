"""Reads an aerolink MCAP log with the `mcap` package and plots a JSON channel: the thrusts λ_i
and gimbal roll angles φ_i of `/command` over time.

    MPLBACKEND=Agg python crates/py/examples/read_log.py [LOG.mcap] [--topic /command] [--out DIR]

Without LOG, flies 10 s of the disturbance scenario with aerolink.sim.run(..., mcap=...) to
make one (`aerolink sim disturbance --mcap out/disturbance.mcap` writes the same file).
Writes DIR/read_log.png.
"""

import argparse
import json
import pathlib

import matplotlib.pyplot as plt
import numpy as np
from mcap.reader import make_reader


def read_json_channel(path, topic):
    """(log time [s], decoded JSON message) of every message on `topic`."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        out = []
        for _schema, channel, message in reader.iter_messages(topics=[topic]):
            if channel.message_encoding != "json":
                raise ValueError(f"{topic}: encoding {channel.message_encoding}, expected json")
            out.append((message.log_time * 1e-9, json.loads(message.data)))
    if not out:
        raise ValueError(f"{path}: no messages on {topic}")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("log", nargs="?", type=pathlib.Path)
    parser.add_argument("--topic", default="/command")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/py"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    log = args.log
    if log is None:
        from aerolink import sim

        log = args.out / "disturbance.mcap"
        r = sim.run("disturbance", controller="proposed", duration=10.0, mcap=log)
        print(f"flew {r.scenario} / {r.controller}: {r.outcome} -> {log}")

    with open(log, "rb") as f:
        summary = make_reader(f).get_summary()
    for channel in sorted(summary.channels.values(), key=lambda c: c.topic):
        count = summary.statistics.channel_message_counts.get(channel.id, 0) if summary.statistics else "?"
        print(f"  {channel.topic:<16} {channel.message_encoding:<5} {count} messages")

    messages = read_json_channel(log, args.topic)
    t = np.array([m.get("time", lt) for lt, m in messages])
    lam = np.array([m["lambda"] for _, m in messages])
    phi = np.array([m["phi"] for _, m in messages])

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    for i in range(lam.shape[1]):
        ax1.plot(t, lam[:, i], label=f"$\\lambda_{i + 1}$")
        ax2.plot(t, phi[:, i], label=f"$\\phi_{i + 1}$")
    ax1.set_ylabel("thrust command $\\lambda_i$ [N]")
    ax2.set_ylabel("gimbal roll command $\\phi_i$ [rad]")
    ax2.set_xlabel("simulated time [s]")
    ax1.set_title(f"{log.name}: channel {args.topic}")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=4)
    path = args.out / "read_log.png"
    fig.savefig(path, dpi=120)
    print(f"{len(messages)} messages on {args.topic} -> {path}")


if __name__ == "__main__":
    main()
