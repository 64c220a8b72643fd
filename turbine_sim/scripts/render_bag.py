#!/usr/bin/env python3
"""Renders an accumulated turbine_sim bag to PNG: side (x-z), front (y-z) and top (x-y) views of
all points in the turbine frame, each point moved with the TRUE pose at its own time (from the
bag's true-pose topic), so the picture shows the simulated geometry, not the odometry error.
With --odometry the points are moved with the /tf odometry instead (the blur a mapper sees).

usage: render_bag.py FILE.bag --out FILE.png [--every N] [--max-points N] [--title T]
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bag_tools  # noqa: E402
from param_loader import cli  # noqa: E402


def render(points, truth, out_png, title, dpi=110):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = truth["rotor_radius"]
    h = truth["hub_height"]
    lim = max(r * 1.6, 40.0)
    fig, axes = plt.subplots(1, 3, figsize=(18, 6.5))
    z = points[:, 2]
    kw = dict(s=0.15, c=z, cmap="viridis", vmin=-2, vmax=h + r, linewidths=0, rasterized=True)
    views = [(0, 2, "side view (x-z), rotor front toward +x", "x [m]", "z [m]"),
             (1, 2, "front view (y-z), seen from +x", "y [m]", "z [m]"),
             (0, 1, "top view (x-y)", "x [m]", "y [m]")]
    for ax, (i, j, name, xl, yl) in zip(axes, views):
        sel = np.abs(points[:, i]) < 4 * lim
        ax.scatter(points[sel, i], points[sel, j], **kw)
        ax.set_title(name)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
        if j == 2:
            ax.set_ylim(-5, h + r + 10)
            ax.set_xlim(-lim, lim)
        else:
            ax.set_xlim(-lim, 2.5 * lim)
            ax.set_ylim(-1.5 * lim, 1.5 * lim)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=dpi)
    plt.close(fig)


def main():
    # strict numbers, one-line refusals: the stack's one implementation (param_loader.cli)
    ap = cli.ArgumentParser(prog="render_bag", description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--out", required=True, help="PNG file to write")
    ap.add_argument("--every", type=cli.integer(minimum=1), default=5, help="use every N-th scan (default 5)")
    ap.add_argument("--max-points", type=cli.integer(minimum=1), default=400000,
                    help="random subsample (seed 0)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--dpi", type=cli.integer(minimum=1), default=110, help="PNG resolution (default 110)")
    ap.add_argument("--odometry", action="store_true",
                    help="move points with the /tf odometry instead of the true pose")
    args = ap.parse_args()  # a bad value: one line on stderr, exit status 2
    why = cli.cannot_write(args.out)
    if why:
        print(f"render_bag: cannot write --out {args.out!r}: {why}", file=sys.stderr)
        return 2
    try:
        truth, traj, T_bs, clouds = bag_tools.read_bag(args.bag, every_nth_scan=args.every,
                                                      odometry=args.odometry)
    except Exception as e:  # noqa: BLE001 - rosbag raises its own exception types
        print(f"render_bag: cannot read {args.bag!r}: {e}", file=sys.stderr)
        return 1
    if not clouds or T_bs is None:
        print(f"render_bag: {args.bag} holds no clouds or no /tf_static", file=sys.stderr)
        return 1
    pts, _ = bag_tools.accumulate_turbine_frame(truth, traj, T_bs, clouds)
    if len(pts) > args.max_points:
        pts = pts[np.random.default_rng(0).choice(len(pts), args.max_points, replace=False)]
    title = args.title or (f"{truth['scenario']}: {truth['sensor']}, rpm {truth['rpm']}, "
                           f"{len(clouds)} scans (one in {args.every}), "
                           f"{'odometry' if args.odometry else 'true'} pose, turbine frame")
    render(pts, truth, args.out, title, dpi=args.dpi)
    print(f"render_bag: wrote {args.out} ({len(pts)} points from {len(clouds)} scans)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
