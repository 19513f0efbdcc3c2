#!/usr/bin/python3
"""Plots docs/figures/sim_vehicles.png from the CSVs of sim_vehicles_figure_data.

usage: /usr/bin/python3 tests/sim/plot_sim_vehicles.py <data folder> <output png>
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    folder, output = sys.argv[1], sys.argv[2]
    eight = np.genfromtxt(f"{folder}/figure_eight.csv", delimiter=",", names=True)
    allan = np.genfromtxt(f"{folder}/allan.csv", delimiter=",", names=True)

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.9), dpi=80)
    ax = axes[0]
    ax.plot(eight["ref_x"], eight["ref_y"], "k--", lw=1, label="reference")
    ax.plot(eight["sim_x"], eight["sim_y"], "C0", lw=1.2, label="simulated AR.Drone 2")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("figure-eight at 1.5 m/s, top view")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[1]
    err = np.sqrt((eight["sim_x"] - eight["ref_x"]) ** 2 + (eight["sim_y"] - eight["ref_y"]) ** 2
                  + (eight["sim_z"] - eight["ref_z"]) ** 2)
    ax.plot(eight["t_s"], 100 * err, "C3")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [cm]")
    ax.set_title("tracking error (onboard controller)")
    ax.grid(alpha=0.3)

    ax = axes[2]
    ax.loglog(allan["tau_s"], allan["gyro_sim"], "C0", label="gyro, simulated [rad/s]")
    ax.loglog(allan["tau_s"], allan["gyro_model"], "C0:", label="gyro, configured")
    ax.loglog(allan["tau_s"], allan["accel_sim"], "C1", label="accel, simulated [m/s²]")
    ax.loglog(allan["tau_s"], allan["accel_model"], "C1:", label="accel, configured")
    ax.set_xlabel("τ [s]")
    ax.set_ylabel("Allan deviation")
    ax.set_title("IMU noise (EuRoC ADIS16448 model)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)

    fig.tight_layout()
    fig.savefig(output)


if __name__ == "__main__":
    main()
