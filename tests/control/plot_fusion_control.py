#!/usr/bin/python3
"""Plots docs/figures/fusion_control.png from the CSVs of fusion_control_figure_data.

usage: /usr/bin/python3 tests/control/plot_fusion_control.py <data folder> <output png>
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(folder, name):
    return np.genfromtxt(f"{folder}/{name}", delimiter=",", names=True)


def main():
    folder, output = sys.argv[1], sys.argv[2]
    coast = read(folder, "kf_coast.csv")
    floor = read(folder, "floor_step.csv")
    pid = read(folder, "pid.csv")
    square = read(folder, "square.csv")

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), dpi=80)

    ax = axes[0, 0]
    t = coast["t_s"]
    ax.axvspan(4.0, 7.0, color="0.9", label="VO quality low: coasting on the IMU")
    v_err = coast["v_est"] - coast["v_true"]
    ax.plot(t, 100 * v_err, "C0", lw=0.8, label="velocity error [cm/s]")
    ax.plot(t, 200 * coast["v_sigma"], "C0:", lw=1.0, label="±2σ velocity")
    ax.plot(t, -200 * coast["v_sigma"], "C0:", lw=1.0)
    ax.plot(t, 100 * coast["p_error"], "C3", lw=1.0, label="position error [cm]")
    ax.plot(t, 200 * coast["p_sigma"], "C3--", lw=0.8, label="±2σ position")
    ax.plot(t, -200 * coast["p_sigma"], "C3--", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylim(-40, 40)
    ax.set_title("per-axis KF: VO velocity 30 Hz, biased IMU 200 Hz")
    ax.legend(loc="lower left", fontsize=7)

    ax = axes[0, 1]
    t = floor["t_s"]
    ax.plot(t, floor["sonar_m"], ".", color="0.6", ms=2, label="sonar height")
    ax.plot(t, floor["z_gate_only"], "C1", lw=1.2, label="z, chi-square gate only")
    ax.plot(t, floor["z_rebase"], "C0", lw=1.2, label="z, gate + floor re-base")
    ax.plot(t, floor["floor_offset"], "C2", lw=1.0, label="estimated floor height")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("m")
    ax.set_title("hover at 1 m over a 0.3 m box (2-4 s)")
    ax.legend(loc="center right", fontsize=7)

    ax = axes[1, 0]
    t = pid["t_s"]
    ax.plot(t, pid["p_analytic"], "k--", lw=2.0, label="P: analytic, K kp/(1+K kp)")
    ax.plot(t, pid["p_sim"], "C0", lw=1.0, label="P: discrete PID, 1 kHz")
    ax.plot(t, pid["pi_no_antiwindup"], "C3", lw=1.0, label="PI, |u| ≤ 0.6, no anti-windup")
    ax.plot(t, pid["pi_conditional"], "C2", lw=1.0, label="PI, conditional integration")
    ax.plot(t, pid["pi_back_calculation"], "C4", lw=1.0, label="PI, back-calculation")
    ax.axhline(1.0, color="0.5", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("plant output")
    ax.set_title("step on τ y' = −y + 2u (τ = 0.5 s)")
    ax.legend(loc="lower right", fontsize=7)

    ax = axes[1, 1]
    ax.plot(square["ref_x"], square["ref_y"], "ks", ms=6, mfc="none", label="waypoints")
    sc = ax.scatter(square["x"], square["y"], c=square["tilt_deg"], s=3, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="tilt [deg]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("cascaded controller + sequencer, 1 m square, point mass")
    ax.legend(loc="center", fontsize=7)

    fig.tight_layout()
    fig.savefig(output)


if __name__ == "__main__":
    main()
