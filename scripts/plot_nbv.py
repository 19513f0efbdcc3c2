#!/usr/bin/python3
"""Figures of docs/nbv.md from the data bench_nbv writes with MAVIS_NBV_OUT set.

usage: plot_nbv.py DATA_DIR OUT_PNG

Left: coverage of the model after the initial circle (green reconstructed, orange weak, red
unseen) with the initial views (grey). Middle: the planned next-best views (blue, numbered in
flight order, optical axes drawn) and the flight path. Right: coverage once the plan is flown.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {0: "#d62728", 1: "#ff9f1c", 2: "#2ca02c"}  # unseen, weak, reconstructed


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def faces(ax, data, title):
    colours = [COLOURS[int(s)] for s in data["state"]]
    ax.scatter(data["x"], data["y"], data["z"], c=colours, s=1.0, depthshade=False)
    ax.set_title(title, fontsize=10)


def axes3d(fig, pos):
    ax = fig.add_subplot(1, 3, pos, projection="3d")
    ax.set_xlim(-12, 12)
    ax.set_ylim(-12, 12)
    ax.set_zlim(0, 10)
    ax.set_box_aspect((24, 24, 10))
    ax.view_init(elev=28, azim=-60)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return ax


def main():
    data_dir, out = sys.argv[1], sys.argv[2]
    before = read(f"{data_dir}/faces_before.csv")
    after = read(f"{data_dir}/faces_after.csv")
    views = read(f"{data_dir}/views.csv")
    plan = read(f"{data_dir}/plan.csv")
    path = read(f"{data_dir}/path.csv")
    with open(f"{data_dir}/summary.csv") as f:
        summary = {r["stage"]: r for r in csv.DictReader(f)}

    def pct(stage):
        s = summary[stage]
        return (f"{100 * float(s['reconstructed']):.0f}% rec., {100 * float(s['weak']):.0f}% weak, "
                f"{100 * float(s['unseen']):.0f}% unseen")

    fig = plt.figure(figsize=(15, 5.2))
    ax = axes3d(fig, 1)
    faces(ax, before, f"after the initial circle ({len(views['x'])} views)\n{pct('before')}")
    ax.scatter(views["x"], views["y"], views["z"], c="0.5", s=4)

    ax = axes3d(fig, 2)
    faces(ax, before, f"{len(plan['x'])} next-best views, path {path_length(path):.0f} m")
    ax.plot(path["x"], path["y"], path["z"], c="#1f77b4", lw=1.0)
    ax.quiver(plan["x"], plan["y"], plan["z"], plan["ax"], plan["ay"], plan["az"], length=2.0,
              color="#1f77b4", lw=1.2)
    for i, (x, y, z) in enumerate(zip(plan["x"], plan["y"], plan["z"])):
        ax.text(x, y, z + 0.4, str(i + 1), fontsize=7, color="#1f77b4")

    ax = axes3d(fig, 3)
    faces(ax, after, f"after flying the plan\n{pct('after')}")
    ax.scatter(plan["x"], plan["y"], plan["z"], c="#1f77b4", s=8)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(out, dpi=110)


def path_length(path):
    p = np.stack([path["x"], path["y"], path["z"]], axis=1)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


if __name__ == "__main__":
    main()
