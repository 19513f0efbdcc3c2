#!/usr/bin/python3
"""Figure of docs/fusion_ekf.md: the DroneEkf on EuRoC V1_01 (top view, error, scale).

Usage: MAVIS_FUSION_FIGURE_DIR=out build/bin/realdata_fusion_test
       scripts/plot_fusion.py out/fusion_euroc.csv docs/figures/fusion_ekf.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

TRUE_SCALE = 0.37


def main(csv_path, png_path):
    d = np.genfromtxt(csv_path, delimiter=",", names=True)
    known = d["scale_known"] > 0
    gt = np.stack([d["gt_x"], d["gt_y"], d["gt_z"]], axis=1)
    est = np.stack([d["est_x"], d["est_y"], d["est_z"]], axis=1)
    err = np.linalg.norm(est - gt, axis=1)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    ax[0].plot(gt[:, 0], gt[:, 1], "k-", lw=1.5, label="ground truth (Vicon)")
    ax[0].plot(est[:, 0], est[:, 1], "r-", lw=0.8, label="DroneEkf")
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    ax[0].set_title("EuRoC V1_01, top view")
    ax[0].legend(loc="best", fontsize=8)
    ax[1].plot(d["t_s"], 100 * err, "b-", lw=0.8)
    t0 = d["t_s"][known][0] if known.any() else 0.0
    ax[1].axvline(t0, color="g", ls="--", label="scale known")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("position error [cm]")
    ax[1].set_title("error against ground truth")
    ax[1].legend(loc="best", fontsize=8)
    t = d["t_s"][known]
    s = d["scale"][known]
    ss = d["scale_sigma"][known]
    ax[2].plot(t, 100 * (s / TRUE_SCALE - 1), "m-", lw=1.0, label="EKF scale")
    ax[2].fill_between(t, 100 * ((s - 2 * ss) / TRUE_SCALE - 1),
                       100 * ((s + 2 * ss) / TRUE_SCALE - 1), color="m", alpha=0.2,
                       label="2 sigma")
    ax[2].axhline(0, color="k", lw=0.5)
    ax[2].set_ylim(-5, 5)
    ax[2].set_xlabel("t [s]")
    ax[2].set_ylabel("scale error [%]")
    ax[2].set_title("map scale")
    ax[2].legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
