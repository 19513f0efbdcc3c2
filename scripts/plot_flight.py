#!/usr/bin/python3
"""Figures of a VO run folder (mavis fly / mavis vo): writes RUN/figures/*.png.

  trajectory_top.png  top view: true path, estimated path, reference / waypoints
  errors.png          position and velocity error (estimate - truth) against time
  vo_quality.png      VO quality, inliers and status per frame

Usage: plot_flight.py RUN_FOLDER   (reads flight.csv, frames.csv, estimate.tum, groundtruth.tum)
       plot_flight.py --sweep DIR [FIGURE_DIR]
         (reads DIR/sweep_altitude.csv and sweep_texture.csv of tests/flight/flight_sweep and
          writes sweep_altitude.png and sweep_texture.png to FIGURE_DIR, default DIR)
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STATUS_ORDER = ["ok", "height_step_rejected", "first_frame", "low_texture", "too_few_inliers",
                "no_height", "bad_input", "dropped"]


def read_csv(path):
    """Rows of a mavis CSV (header line starting with '#'), as lists of strings."""
    with open(path) as f:
        return [line.rstrip("\n").split(",") for line in f if line.strip() and line[0] != "#"]


def read_tum(path):
    rows = [line.split() for line in open(path) if line.strip() and line[0] != "#"]
    return np.array([[float(x) for x in r] for r in rows]) if rows else np.zeros((0, 8))


def shade_blackouts(ax, t, blackout):
    """Grey spans where the camera was dark."""
    if blackout is None or not blackout.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], blackout.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.85", zorder=0)


def plot_flight(run, figures, metrics):
    rows = read_csv(os.path.join(run, "flight.csv"))
    a = np.array([[float(x) for x in r] for r in rows])
    t = a[:, 0]
    p_est, v_est, p_true, v_true, p_ref = a[:, 1:4], a[:, 4:7], a[:, 7:10], a[:, 10:13], a[:, 13:16]
    blackout = a[:, 24] > 0.5

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(p_true[:, 0], p_true[:, 1], "k-", lw=1.5, label="true")
    ax.plot(p_est[:, 0], p_est[:, 1], "C1--", lw=1.2, label="estimate (VO + KF)")
    ref = np.unique(np.round(p_ref[:, :2], 6), axis=0)
    ax.plot(ref[:, 0], ref[:, 1], "C0s", ms=7, mfc="none", label="waypoints")
    if blackout.any():
        ax.plot(p_true[blackout, 0], p_true[blackout, 1], "r.", ms=3, label="camera blackout")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = metrics.get("scenario", "flight")
    ax.set_title(f"{title}: top view")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "trajectory_top.png"), dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    e = p_est - p_true
    axes[0].plot(t, e[:, 0], label="x")
    axes[0].plot(t, e[:, 1], label="y")
    axes[0].plot(t, e[:, 2], label="z")
    axes[0].set_ylabel("estimate - true [m]")
    axes[0].set_title("position error of the estimate")
    d = p_true - p_ref
    axes[1].plot(t, np.linalg.norm(d, axis=1), "k", label="|true - reference|")
    axes[1].set_ylabel("[m]")
    axes[1].set_title("true distance to the reference")
    ev = v_est - v_true
    axes[2].plot(t, ev[:, 0], label="x")
    axes[2].plot(t, ev[:, 1], label="y")
    axes[2].plot(t, ev[:, 2], label="z")
    axes[2].set_ylabel("estimate - true [m/s]")
    axes[2].set_title("velocity error of the estimate (rmse %.3f m/s horizontal)"
                      % metrics.get("velocity_rmse_mps", float("nan")))
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        shade_blackouts(ax, t, blackout)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "errors.png"), dpi=120)
    plt.close(fig)


def plot_dataset(run, figures, metrics):
    est = read_tum(os.path.join(run, "estimate.tum"))
    gt_path = os.path.join(run, "groundtruth.tum")
    gt = read_tum(gt_path) if os.path.exists(gt_path) else np.zeros((0, 8))
    fig, ax = plt.subplots(figsize=(6, 6))
    if len(gt):
        ax.plot(gt[:, 1], gt[:, 2], "k-", lw=1.5, label="ground truth")
    ax.plot(est[:, 1], est[:, 2], "C1--", lw=1.2, label="estimate (VO + KF)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("top view")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "trajectory_top.png"), dpi=120)
    plt.close(fig)
    if len(gt) and len(est):
        t0 = est[0, 0]
        fig, ax = plt.subplots(figsize=(8, 3.5))
        for i, name in enumerate("xyz"):
            ax.plot(est[:, 0] - t0, est[:, 1 + i] - np.interp(est[:, 0], gt[:, 0], gt[:, 1 + i]),
                    label=name)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("estimate - true [m]")
        ax.set_title("position error (drift %.2f %% of distance)"
                     % metrics.get("drift_percent", float("nan")))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(figures, "errors.png"), dpi=120)
        plt.close(fig)


def plot_frames(run, figures):
    rows = read_csv(os.path.join(run, "frames.csv"))
    if not rows:
        return
    t = np.array([float(r[0]) for r in rows])
    dropped = np.array([r[1] == "1" for r in rows])
    status = ["dropped" if d else r[2] for r, d in zip(rows, dropped)]
    quality = np.array([float(r[3]) for r in rows])
    tracks = np.array([float(r[4]) for r in rows])
    inliers = np.array([float(r[5]) for r in rows])
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    axes[0].plot(t, quality, "C2", lw=0.8)
    axes[0].set_ylabel("quality")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].set_title("VO quality per frame")
    axes[1].plot(t, tracks, "C0", lw=0.8, label="tracks")
    axes[1].plot(t, inliers, "C1", lw=0.8, label="inliers")
    axes[1].set_ylabel("features")
    axes[1].legend(loc="upper right", fontsize=8)
    names = [s for s in STATUS_ORDER if s in status] + sorted(set(status) - set(STATUS_ORDER))
    index = {s: i for i, s in enumerate(names)}
    axes[2].plot(t, [index[s] for s in status], "k.", ms=2)
    axes[2].set_yticks(range(len(names)))
    axes[2].set_yticklabels(names, fontsize=8)
    axes[2].set_xlabel("t [s]")
    axes[2].set_title("VO status")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        shade_blackouts(ax, t, dropped)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "vo_quality.png"), dpi=120)
    plt.close(fig)


def plot_sweep(path, figure, xlabel, log_x=False, reverse_x=False):
    """One figure of a sweep CSV: the ch. 3 targets against the swept value."""
    rows = read_csv(path)
    if not rows:
        return
    data = {}
    for r in rows:
        data.setdefault(r[2], []).append(r)

    def column(mission, i, positive=False):
        """x and column i of one mission; with positive, zeros (no value) become NaN."""
        rs = data.get(mission, [])
        y = np.array([float(r[i]) for r in rs])
        if positive:
            y[y <= 0] = np.nan
        return np.array([float(r[1]) for r in rs]), y

    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    ax = axes[0, 0]
    for mission, style in (("square", "o-"), ("hover", "s--")):
        x, y = column(mission, 3, True)
        ax.plot(x, y, style, label=mission + " (filter)")
    x, y = column("square", 4, True)
    ax.plot(x, y, "^:", label="square (raw VO)")
    ax.axhline(0.05, color="r", lw=0.8, label="target 0.05")
    ax.set_ylabel("horizontal velocity RMSE [m/s]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    x, y = column("square", 5)
    ax.plot(x, y, "o-", label="square: final error / distance")
    ax.axhline(2.0, color="r", lw=0.8, label="target 2 %")
    ax.set_ylabel("position drift [% of distance]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    x, y = column("hover", 8, True)
    ax.plot(x, y, "s--", label="hover RMS |true - set point|")
    x, y = column("square", 9, True)
    _, reached = column("square", 10)
    _, total = column("square", 11)
    complete = reached == total
    ax.plot(x[complete], y[complete], "o-", label="square: worst true waypoint error")
    if (~complete).any():
        top = max(0.3, np.nanmax(y) if np.isfinite(y).any() else 0.3)
        ax.plot(x[~complete], np.full((~complete).sum(), top), "rx", ms=9,
                label="square: waypoints not all reached")
    ax.axhline(0.05, color="r", lw=0.8, label="hover target 0.05")
    ax.axhline(0.10, color="m", lw=0.8, label="waypoint target 0.10")
    ax.set_ylabel("[m]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    for mission, style in (("square", "o-"), ("hover", "s--")):
        x, y = column(mission, 15)
        ax.plot(x, y, style, label=mission)
    ax.set_ylabel("share of frames with a VO velocity")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=8)
    for ax in axes.flat:
        ax.set_xlabel(xlabel)
        if log_x:
            ax.set_xscale("log")
        if reverse_x:
            ax.invert_xaxis()
        ax.grid(True, alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "--sweep":
        src = sys.argv[2]
        dst = sys.argv[3] if len(sys.argv) > 3 else src
        os.makedirs(dst, exist_ok=True)
        plot_sweep(os.path.join(src, "sweep_altitude.csv"), os.path.join(dst, "sweep_altitude.png"),
                   "altitude [m]")
        plot_sweep(os.path.join(src, "sweep_texture.csv"), os.path.join(dst, "sweep_texture.png"),
                   "floor contrast (1 = default texture; rich -> poor)", log_x=True,
                   reverse_x=True)
        print("figures in", dst)
        return
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    figures = os.path.join(run, "figures")
    os.makedirs(figures, exist_ok=True)
    metrics_path = os.path.join(run, "metrics.json")
    metrics = json.load(open(metrics_path)) if os.path.exists(metrics_path) else {}
    if os.path.exists(os.path.join(run, "flight.csv")):
        plot_flight(run, figures, metrics)
    else:
        plot_dataset(run, figures, metrics)
    plot_frames(run, figures)
    print("figures in", figures)


if __name__ == "__main__":
    main()
