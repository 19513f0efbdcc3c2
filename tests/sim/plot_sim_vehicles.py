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

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.0), dpi=80)
    ax = axes[0]
    ax.plot(eight["ref_x"], eight["ref_y"], "k--", lw=1.5, label="reference")
    ax.plot(eight["onboard_x"], eight["onboard_y"], "C0", lw=1, label="onboard trajectory mode")
    ax.plot(eight["offboard_x"], eight["offboard_y"], "C3", lw=1,
            label="velocity commands, 25 Hz, 100 ms link")
    ax.set_aspect("equal")
    ax.set_ylim(-2.7, 1.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("AR.Drone 2 preset, figure-eight at 1.5 m/s")
    ax.legend(loc="lower center", fontsize=7)

    ax = axes[1]
    for prefix, colour, label in (("onboard", "C0", "onboard trajectory mode"),
                                  ("offboard", "C3", "velocity commands over the link")):
        err = np.sqrt(sum((eight[f"{prefix}_{a}"] - eight[f"ref_{a}"]) ** 2 for a in "xyz"))
        ax.semilogy(eight["t_s"][1:], 100 * err[1:], colour, lw=1, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [cm]")
    ax.set_title("tracking error")
    ax.set_ylim(0.05, 100)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)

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
