#!/usr/bin/python3
"""Plots docs/figures/vo_flow.png from the output of vo_figure.

usage: /usr/bin/python3 tests/vo/plot_vo_flow.py <vo_figure folder> <output png>
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCALE = 4.0  # arrow length per pixel of flow


def main():
    folder, output = sys.argv[1], sys.argv[2]
    image = mpimg.imread(f"{folder}/vo_flow_frame.png")
    t = np.genfromtxt(f"{folder}/vo_flow_tracks.csv", delimiter=",", names=True)
    with open(f"{folder}/vo_flow_summary.csv") as f:
        s = next(csv.DictReader(f))
    inl = t["inlier"] > 0.5

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.9), dpi=80)
    for ax in axes:
        ax.imshow(image, cmap="gray", vmin=0, vmax=1)
        ax.set_xlim(-0.5, image.shape[1] - 0.5)
        ax.set_ylim(image.shape[0] - 0.5, -0.5)
        ax.set_xticks([])
        ax.set_yticks([])

    ax = axes[0]
    ax.quiver(t["u_prev"], t["v_prev"], SCALE * (t["u"] - t["u_prev"]),
              SCALE * (t["v"] - t["v_prev"]), color="#ffb000", angles="xy", scale_units="xy",
              scale=1, width=0.004)
    ax.set_title(f"KLT flow between two frames (x{SCALE:g}): rotation + translation",
                 fontsize=11)

    ax = axes[1]
    for mask, colour, label in ((inl, "#00d060", "homography inliers"),
                                (~inl, "#ff3030", "outliers (a box moving on its own)")):
        ax.quiver(t["u_derotated"][mask], t["v_derotated"][mask],
                  SCALE * (t["u"][mask] - t["u_derotated"][mask]),
                  SCALE * (t["v"][mask] - t["v_derotated"][mask]), color=colour, angles="xy",
                  scale_units="xy", scale=1, width=0.004, label=label)
    v = np.array([float(s["vx"]), float(s["vy"]), float(s["vz"])])
    vt = np.array([float(s["vx_true"]), float(s["vy_true"]), float(s["vz_true"])])
    ax.set_title("after gyro de-rotation: translational flow, homography inliers", fontsize=11)
    ax.legend(loc="lower left", fontsize=9, framealpha=0.85)
    fig.text(0.5, 0.02,
             f"320x240, tilted 11 deg, turning at 1 rad/s, 1.1 m over the floor: "
             f"v = ({v[0]:.3f}, {v[1]:.3f}, {v[2]:.3f}) m/s, "
             f"true ({vt[0]:.3f}, {vt[1]:.3f}, {vt[2]:.3f}); "
             f"{s['inliers']}/{s['tracks']} inliers, quality {float(s['quality']):.2f}",
             ha="center", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    fig.savefig(output)


if __name__ == "__main__":
    main()
