#!/usr/bin/python3
"""Plots docs/figures/sim_world.png from the CSVs of the World figure-data test.

usage:
  MAVIS_FIGURE_DATA_DIR=<data folder> sim_world_test --gtest_also_run_disabled_tests \
      --gtest_filter=World.DISABLED_WriteFigureData
  /usr/bin/python3 tests/sim/plot_sim_world.py <data folder> <output png>
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SENSORS = [("imu0", "IMU 200 Hz"), ("state_groundtruth_estimate0", "ground truth 100 Hz"),
           ("sonar0", "sonar 25 Hz, 15 ms"), ("cam0", "camera 20 Hz, 10 ms exposure, 35 ms")]


def main():
    folder, output = sys.argv[1], sys.argv[2]
    with open(f"{folder}/sim_world_arrivals.csv") as f:
        rows = list(csv.DictReader(f))
    flight = np.genfromtxt(f"{folder}/sim_world_flight.csv", delimiter=",", names=True)

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6), dpi=80,
                             gridspec_kw={"width_ratios": [1.7, 1]})
    ax = axes[0]
    for row_index, (name, label) in enumerate(SENSORS):
        y = len(SENSORS) - 1 - row_index
        for r in rows:
            if r["sensor"] != name:
                continue
            t = int(r["t_ns"]) * 1e-6
            arrival = int(r["arrival_ns"]) * 1e-6
            w = int(r["window_ns"]) * 1e-6
            if w > 0:
                ax.add_patch(plt.Rectangle((t - w, y - 0.18), 2 * w, 0.36, color="C1", alpha=0.35,
                                           lw=0))
            if arrival > t:
                ax.annotate("", xy=(arrival, y + 0.3), xytext=(t, y),
                            arrowprops=dict(arrowstyle="->", color="0.4", lw=0.8))
                ax.plot([arrival], [y + 0.3], "v", color="C3", ms=4)
            ax.plot([t], [y], "o", color="C0", ms=3)
    ax.set_yticks(range(len(SENSORS)))
    ax.set_yticklabels([label for _, label in reversed(SENSORS)])
    ax.set_xlim(-5, 300)
    ax.set_ylim(-0.6, len(SENSORS) - 0.3)
    ax.set_xlabel("simulated time [ms]")
    ax.set_title("sample time (dot), exposure window (bar), arrival (triangle)", fontsize=10)

    ax = axes[1]
    ax.add_patch(plt.Rectangle((1, -2), 2, 4, color="0.85", lw=0, label="0.5 m step"))
    corners = np.array([[2, -1], [2, 1], [0, 1], [0, -1], [2, -1]])
    ax.plot(corners[:, 0], corners[:, 1], "k--", lw=1, label="commanded corners")
    ax.plot(flight["x"], flight["y"], "C0", lw=1.2, label="flown (ground truth)")
    ax.set_aspect("equal")
    ax.set_xlim(-0.6, 2.6)
    ax.set_ylim(-1.5, 1.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("closed loop: a velocity command per 40 ms step,\n100 ms link (AR.Drone 2 preset)",
                 fontsize=10)
    ax.legend(loc="lower center", fontsize=7, ncol=3, bbox_to_anchor=(0.5, -0.32))
    fig.tight_layout()
    fig.savefig(output)


if __name__ == "__main__":
    main()
