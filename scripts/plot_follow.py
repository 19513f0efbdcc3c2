#!/usr/bin/python3
"""Figures of a target-following run folder (mavis follow scenarios/arena_orbit.yaml).

Writes RUN/figures/:
  orbit_top.png        top view: each robot's true and estimated path, the target's true and
                       estimated path, the robots' and the target's start and end
  range_spacing.png    true and estimated range against time with the set range, the true
                       angle to the nearest neighbour with the set spacing, and the target
                       estimate's horizontal error (settle time shaded)

Usage: plot_follow.py RUN_FOLDER [OUT.png]
  (reads orbit.csv, target.csv, metrics.json; with OUT.png also writes the top view and the
   range/spacing panels side by side into one figure there, for the docs)
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = ["tab:blue", "tab:green", "tab:purple", "tab:brown"]


def read_orbit(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            c = line.rstrip("\n").split(",")
            rows.append([float(c[0]), int(c[1]), int(c[2]), float(c[4]), float(c[5]),
                         float(c[7]), float(c[8]), float(c[10]), float(c[11]), float(c[12]),
                         int(c[13])])
    return np.array(rows) if rows else np.zeros((0, 11))


def draw_top(ax, orbit, target, metrics):
    ax.plot(target[:, 11], target[:, 12], "k-", lw=1.5, label="target truth")
    est = target[target[:, 1] > 0]
    ax.plot(est[:, 5], est[:, 6], "r.", ms=2, alpha=0.5, label="target estimate")
    for r in sorted(set(orbit[:, 1].astype(int))):
        o = orbit[orbit[:, 1] == r]
        c = COLOURS[r % len(COLOURS)]
        ax.plot(o[:, 5], o[:, 6], "-", color=c, lw=1.5, label=f"robot {r} truth")
        v = o[o[:, 2] > 0]
        ax.plot(v[:, 3], v[:, 4], "--", color=c, lw=1.0, label=f"robot {r} estimate")
        ax.plot(o[0, 5], o[0, 6], "o", color=c)
        ax.plot(o[-1, 5], o[-1, 6], "s", color=c)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("orbit, top view (o start, s end)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def draw_range_spacing(axes, orbit, target, metrics):
    settle = metrics.get("settle_s", 0.0)
    d = metrics["orbit"]["desired_range_m"]
    alpha = metrics["orbit"]["spacing_deg"]
    ax_r, ax_s, ax_t = axes
    for r in sorted(set(orbit[:, 1].astype(int))):
        o = orbit[orbit[:, 1] == r]
        c = COLOURS[r % len(COLOURS)]
        ax_r.plot(o[:, 0], o[:, 7], "-", color=c, label=f"robot {r} true")
        ax_r.plot(o[:, 0], o[:, 8], ":", color=c, label=f"robot {r} estimated")
        ax_s.plot(o[:, 0], o[:, 9], "-", color=c, label=f"robot {r}")
    ax_r.axhline(d, color="k", lw=0.8, ls="--", label="set range")
    ax_s.axhline(alpha, color="k", lw=0.8, ls="--", label="set spacing")
    m = target[target[:, 2] > 0]
    err = np.hypot(m[:, 5] - m[:, 11], m[:, 6] - m[:, 12])
    ax_t.plot(m[:, 0], err, "r.", ms=3, label="target estimate error (xy)")
    ax_t2 = ax_t.twinx()
    ax_t2.plot(target[:, 0], target[:, 3], "-", color="0.6", lw=0.8)
    ax_t2.set_ylabel("points used", color="0.4")
    for ax in axes:
        ax.axvspan(0, settle, color="0.9", zorder=0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    ax_r.set_ylabel("range [m]")
    ax_s.set_ylabel("neighbour angle [deg]")
    ax_t.set_ylabel("error [m]")
    ax_t.set_xlabel("t [s]")


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    run = sys.argv[1]
    orbit = read_orbit(os.path.join(run, "orbit.csv"))
    target = np.loadtxt(os.path.join(run, "target.csv"), delimiter=",", comments="#", ndmin=2)
    with open(os.path.join(run, "metrics.json")) as f:
        metrics = json.load(f)
    if orbit.shape[0] == 0 or target.shape[0] == 0:
        print("empty run: no figures")
        return 1
    out_dir = os.path.join(run, "figures")
    os.makedirs(out_dir, exist_ok=True)

    fig, ax = plt.subplots(figsize=(7, 6))
    draw_top(ax, orbit, target, metrics)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "orbit_top.png"), dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    draw_range_spacing(axes, orbit, target, metrics)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "range_spacing.png"), dpi=120)
    plt.close(fig)
    print(f"wrote {out_dir}/orbit_top.png, range_spacing.png")

    if len(sys.argv) > 2:
        fig = plt.figure(figsize=(14, 6.5))
        grid = fig.add_gridspec(3, 2, width_ratios=[1.0, 1.2])
        draw_top(fig.add_subplot(grid[:, 0]), orbit, target, metrics)
        axes = [fig.add_subplot(grid[i, 1]) for i in range(3)]
        draw_range_spacing(axes, orbit, target, metrics)
        fig.suptitle(f"{metrics['scenario']}: controllers on {metrics['controller_input']}")
        fig.tight_layout()
        fig.savefig(sys.argv[2], dpi=100)
        plt.close(fig)
        print(f"wrote {sys.argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
