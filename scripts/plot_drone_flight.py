#!/usr/bin/python3
"""Figures of a toy-drone SLAM flight run folder (mavis fly scenarios/ardrone_*.yaml).

Writes RUN/figures/:
  path_top.png        top view of the path phase: reference, estimate, truth
  error_scale.png     distance truth-reference and estimate error against time (phases shaded),
                      and the EKF scale against the true scale with the 2 % band

Usage: plot_drone_flight.py RUN_FOLDER [OUT.png]
  (reads flight.csv, scale.csv, metrics.json; with OUT.png also writes both panels side by side
   into one figure there, for the docs)
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHASE_COLOURS = {"takeoff": "#dddddd", "initialise": "#fde8c8", "path": "#ffffff",
                 "landing": "#dddddd"}


def read_rows(path):
    with open(path) as f:
        return [line.rstrip("\n").split(",") for line in f if line.strip() and line[0] != "#"]


def load(run):
    rows = read_rows(os.path.join(run, "flight.csv"))
    t = np.array([float(r[0]) for r in rows])
    phase = [r[1] for r in rows]
    num = np.array([[float(x) for x in r[2:]] for r in rows]) if rows else np.zeros((0, 30))
    flight = {"t": t, "phase": phase, "p_ref": num[:, 0:3], "p_est": num[:, 3:6],
              "p_true": num[:, 6:9], "scale": num[:, 24], "blackout": num[:, 26]}
    scale_rows = read_rows(os.path.join(run, "scale.csv"))
    scale = np.array([[float(x) for x in r] for r in scale_rows]) if scale_rows else np.zeros((0, 4))
    with open(os.path.join(run, "metrics.json")) as f:
        metrics = json.load(f)
    return flight, scale, metrics


def shade_phases(ax, t, phase, blackout):
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or phase[i] != phase[start]:
            ax.axvspan(t[start], t[i - 1], color=PHASE_COLOURS.get(phase[start], "#ffffff"),
                       lw=0, zorder=0)
            start = i
    on = np.flatnonzero(blackout > 0.5)
    if on.size:
        ax.axvspan(t[on[0]], t[on[-1]], color="#333333", alpha=0.25, lw=0, zorder=0,
                   label="camera blackout")


def plot_top(ax, flight, metrics):
    path = np.array([p == "path" for p in flight["phase"]])
    if not path.any():
        path = np.ones(len(flight["t"]), bool)
    ref, est, tru = flight["p_ref"][path], flight["p_est"][path], flight["p_true"][path]
    ax.plot(ref[:, 0], ref[:, 1], "k--", lw=1.2, label="reference")
    if len(ref):
        ax.plot(ref[0, 0], ref[0, 1], "k+", ms=14, mew=1.5)
    ax.plot(est[:, 0], est[:, 1], color="tab:blue", lw=1.0, label="estimate (EKF)")
    ax.plot(tru[:, 0], tru[:, 1], color="tab:red", lw=1.0, label="truth")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    tr = metrics["tracking"]
    ax.set_title(f"{metrics['scenario']}: RMS {100 * tr['rms_m']:.1f} cm, "
                 f"max {100 * tr['max_m']:.1f} cm")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def plot_error(ax, flight):
    t = flight["t"]
    shade_phases(ax, t, flight["phase"], flight["blackout"])
    ax.plot(t, 100 * np.linalg.norm(flight["p_true"] - flight["p_ref"], axis=1),
            color="tab:red", lw=0.8, label="|truth - reference|")
    ax.plot(t, 100 * np.linalg.norm(flight["p_est"] - flight["p_true"], axis=1),
            color="tab:blue", lw=0.8, label="|estimate - truth|")
    ax.set_ylabel("error [cm]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")


def plot_scale(ax, flight, scale, metrics):
    t = flight["t"]
    shade_phases(ax, t, flight["phase"], flight["blackout"])
    true_scale = metrics["scale"]["true"]
    if scale.shape[0] and true_scale > 0:
        ax.plot(scale[:, 0], 100 * scale[:, 3], color="tab:green", lw=1.0,
                label="EKF scale error")
        ax.fill_between(scale[:, 0], 100 * (scale[:, 1] - 2 * scale[:, 2]) / true_scale - 100,
                        100 * (scale[:, 1] + 2 * scale[:, 2]) / true_scale - 100,
                        color="tab:green", alpha=0.15, lw=0, label="EKF 2 sigma")
    ax.axhline(2, color="k", ls=":", lw=0.8)
    ax.axhline(-2, color="k", ls=":", lw=0.8, label="2 % target")
    ax.set_ylim(-6, 6)
    ax.set_xlabel("time [s] (grey: take-off/landing, orange: initialisation)")
    ax.set_ylabel("scale error [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__)
        return 2
    run = sys.argv[1]
    flight, scale, metrics = load(run)
    out = os.path.join(run, "figures")
    os.makedirs(out, exist_ok=True)

    fig, ax = plt.subplots(figsize=(6, 5.5))
    plot_top(ax, flight, metrics)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "path_top.png"), dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    plot_error(axes[0], flight)
    plot_scale(axes[1], flight, scale, metrics)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_scale.png"), dpi=120)
    plt.close(fig)

    if len(sys.argv) == 3:
        fig = plt.figure(figsize=(13, 5.5))
        grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.4])
        plot_top(fig.add_subplot(grid[:, 0]), flight, metrics)
        ax1 = fig.add_subplot(grid[0, 1])
        plot_error(ax1, flight)
        plot_scale(fig.add_subplot(grid[1, 1], sharex=ax1), flight, scale, metrics)
        fig.tight_layout()
        fig.savefig(sys.argv[2], dpi=110)
        plt.close(fig)
    print("wrote", os.path.join(out, "path_top.png"), os.path.join(out, "error_scale.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
