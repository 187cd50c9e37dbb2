#!/usr/bin/env python3
"""Tip trajectories and the per-cilium friction map of one job (the paper's Fig. 6b and 7a).

Streams the job's frames from the daemon (resuming by itself if the connection drops) and
draws, with matplotlib: left, every cilium's tip path in the x-z plane; right, the tangential
floor contact force on each cilium over time (cilium x time, colour = F_x).

    PYTHONPATH=build/python python3 clients/python/examples/plot_friction.py jobs/0123456789ab \\
        [--server 127.0.0.1:50051] [--out friction.png]
"""
import argparse
import os
import sys

import metachron


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("job", help="job name (jobs/ID)")
    ap.add_argument("--server", default=os.environ.get("METACHRON_SERVER", "127.0.0.1:50051"))
    ap.add_argument("--out", default="friction.png", help="image to write")
    args = ap.parse_args()

    import matplotlib  # python3-matplotlib; imported here so that --help works without it
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    with metachron.Client(args.server) as client:
        frames = list(client.frames(args.job, omit_positions=True))
        job = client.wait(args.job)
    if not frames:
        print(f"{args.job}: no frames", file=sys.stderr)
        return 1
    t = np.array([f.time_s for f in frames])
    tips = np.array([[(c.tip_m.x, c.tip_m.z) for c in f.cilia] for f in frames]) * 1e3          # mm
    fx = np.array([[c.contact_tangential_n.x for c in f.cilia] for f in frames]) * 1e3         # mN

    fig, (ax_tip, ax_map) = plt.subplots(1, 2, figsize=(12, 4.5))
    for c in range(tips.shape[1]):
        ax_tip.plot(tips[:, c, 0], tips[:, c, 1], lw=0.8, label=f"cilium {c + 1}" if tips.shape[1] <= 10 else None)
    ax_tip.set(xlabel="tip x (mm)", ylabel="tip z (mm)", title="tip trajectories", aspect="equal")
    if tips.shape[1] <= 10:
        ax_tip.legend(fontsize=7)
    lim = np.abs(fx).max() or 1.0
    im = ax_map.imshow(fx.T, aspect="auto", origin="lower", cmap="RdBu_r", vmin=-lim, vmax=lim,
                       extent=(t[0], t[-1], 0.5, fx.shape[1] + 0.5))
    ax_map.set(xlabel="time (s)", ylabel="cilium", title="friction force F_x per cilium")
    fig.colorbar(im, ax=ax_map, label="F_x (mN)")
    speed = metachron.summary(job) or {}
    fig.suptitle(f"{args.job} {job.display_name}: "
                 f"{speed.get('displacement_per_cycle_mm') or float('nan'):+.3f} mm per cycle")
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
