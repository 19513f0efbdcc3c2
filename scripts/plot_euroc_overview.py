#!/usr/bin/python3
"""Overview figure of an EuRoC/ASL dataset: IMU streams over time and the ground-truth path.

Usage: /usr/bin/python3 scripts/plot_euroc_overview.py DATASET GROUNDTRUTH_CSV OUT.png
GROUNDTRUTH_CSV is an EuRoC state_groundtruth_estimate0/data.csv-style file (ns, p, q, ...).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    dataset, gt_csv, out = argv[1:]
    imu = np.loadtxt(f"{dataset}/mav0/imu0/data.csv", delimiter=",", comments="#")
    gt = np.loadtxt(gt_csv, delimiter=",", comments="#")
    cam0 = np.loadtxt(f"{dataset}/mav0/cam0/data.csv", delimiter=",", comments="#", usecols=0)
    t0 = imu[0, 0]
    t_imu = (imu[:, 0] - t0) * 1e-9
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for k, name in enumerate("xyz"):
        axes[0].plot(t_imu, imu[:, 1 + k], lw=0.5, label=f"gyro {name}")
        axes[1].plot(t_imu, imu[:, 4 + k], lw=0.5, label=f"accel {name}")
    for ax, unit in ((axes[0], "rad/s"), (axes[1], "m/s²")):
        ax.axvspan((cam0[0] - t0) * 1e-9, (cam0[-1] - t0) * 1e-9, color="0.85",
                   label="images in sample")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(unit)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_title("imu0 gyroscope (200 Hz)")
    axes[1].set_title("imu0 accelerometer")
    axes[2].plot(gt[:, 1], gt[:, 2], lw=0.8, color="k")
    axes[2].plot(gt[0, 1], gt[0, 2], "go", label="start")
    axes[2].set_aspect("equal")
    axes[2].set_xlabel("x [m]")
    axes[2].set_ylabel("y [m]")
    axes[2].set_title("ground truth, top view")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
