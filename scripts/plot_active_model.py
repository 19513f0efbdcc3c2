#!/usr/bin/python3
"""Figure of docs/nbv.md from a `mavis model` run folder.

usage: plot_active_model.py RUN_DIR OUT_PNG

Per iteration (columns): the coverage of that iteration's model (faces green reconstructed,
orange weak, red unseen; a 3D view from the south-west), and below it a top view of the true
flown path with the capture positions (grey: earlier images, blue: the images this model was
the first to use).
"""
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ply_faces(path, max_faces=40000, seed=1):
    """Face centroids and colours of a binary little-endian PLY written by mavis."""
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        nv = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
        nf = next(int(l.split()[2]) for l in header if l.startswith("element face"))
        vtype = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"),
                          ("b", "u1")])
        v = np.frombuffer(f.read(nv * vtype.itemsize), dtype=vtype)
        ftype = np.dtype([("n", "u1"), ("i", "<i4", 3)])
        fc = np.frombuffer(f.read(nf * ftype.itemsize), dtype=ftype)
    idx = fc["i"]
    rng = np.random.default_rng(seed)
    if len(idx) > max_faces:
        idx = idx[rng.choice(len(idx), max_faces, replace=False)]
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1)
    rgb = np.stack([v["r"], v["g"], v["b"]], axis=1) / 255.0
    return xyz[idx].mean(axis=1), rgb[idx[:, 0]]


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    run, out = sys.argv[1], sys.argv[2]
    iterations = read_csv(os.path.join(run, "iterations.csv"))
    poses = np.loadtxt(os.path.join(run, "poses.tum"), comments="#")
    path = np.array([[float(r["x_m"]), float(r["y_m"])] for r in
                     read_csv(os.path.join(run, "flight_path.csv"))])
    n = len(iterations)
    fig = plt.figure(figsize=(5.0 * n, 9.0))
    for k, it in enumerate(iterations):
        ply = os.path.join(run, f"iter_{k}", "coverage.ply")
        ax = fig.add_subplot(2, n, k + 1, projection="3d")
        if os.path.exists(ply):
            c, rgb = read_ply_faces(ply)
            ax.scatter(c[:, 0], c[:, 1], c[:, 2], c=rgb, s=0.3, depthshade=False)
        ax.set_xlim(-6, 11)
        ax.set_ylim(-6, 6)
        ax.set_zlim(0, 8)
        ax.set_box_aspect((17, 12, 8))
        ax.view_init(elev=30, azim=-120)
        ax.set_title(f"iteration {k}: {it['images']} images\nobservable completeness "
                     f"{100 * float(it['observable_completeness_tau']):.1f} / "
                     f"{100 * float(it['observable_completeness_2tau']):.1f} % at tau / 2 tau",
                     fontsize=9)
        ax.set_axis_off()
        ax2 = fig.add_subplot(2, n, n + k + 1)
        images = int(it["images"])
        new = int(it["new_views"])
        ax2.plot(path[:, 0], path[:, 1], color="0.75", lw=0.6, label="true flight path")
        ax2.scatter(poses[: images - new, 1], poses[: images - new, 2], s=6, color="0.4",
                    label="earlier views")
        ax2.scatter(poses[images - new: images, 1], poses[images - new: images, 2], s=14,
                    color="tab:blue", label="views new in this model")
        ax2.add_patch(plt.Rectangle((-4.5, -3.5), 9, 7, fill=False, color="k", lw=0.8))
        ax2.set_aspect("equal")
        ax2.set_xlabel("x [m]")
        ax2.set_ylabel("y [m]")
        if k == 0:
            ax2.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
