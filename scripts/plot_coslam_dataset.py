#!/usr/bin/python3
"""Figures of a `mavis coslam DATASET --out RUN` run folder.

    plot_coslam_dataset.py RUN [OUT.png] [--slam LABEL=SLAM_RUN ...]

Left: the cameras' estimated positions (cam<i>_estimate.tum, map frame) over the ground truth
(cam<i>_groundtruth.tum) seen from above, with the map's static points (map.ply, blue) and the
certain dynamic points (red); optional `mavis slam` runs (frames.tum, Sim(3)-aligned to their
groundtruth.tum here) are drawn dashed. Right: with rig.csv (two cameras of one vehicle) the
estimated distance of the camera centres per step against the calibrated baseline; otherwise
the per-step position error of each camera (no alignment).
"""

import argparse
import os
import sys

import numpy as np


def read_tum(path):
    if not os.path.exists(path):
        return None
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    if not rows:
        return None
    return np.array([[float(x) for x in r[:4]] for r in rows])


def read_ply(path):
    pts, cols = [], []
    with open(path) as f:
        header = True
        for line in f:
            if header:
                header = not line.startswith("end_header")
                continue
            v = line.split()
            pts.append([float(x) for x in v[:3]])
            cols.append([int(x) for x in v[3:6]])
    return np.array(pts).reshape(-1, 3), np.array(cols).reshape(-1, 3)


def umeyama_sim3(src, dst):
    mu_s, mu_d = src.mean(0), dst.mean(0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    U, D, Vt = np.linalg.svd(cov)
    S = np.eye(3)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0:
        S[2, 2] = -1
    R = U @ S @ Vt
    var = (xs ** 2).sum() / len(src)
    s = np.trace(np.diag(D) @ S) / var
    return s, R, mu_d - s * R @ mu_s


def associate(est, gt, tol=1e-3):
    idx = np.searchsorted(gt[:, 0], est[:, 0])
    keep_e, keep_g = [], []
    for k, i in enumerate(idx):
        for j in (i - 1, i):
            if 0 <= j < len(gt) and abs(gt[j, 0] - est[k, 0]) < tol:
                keep_e.append(k)
                keep_g.append(j)
                break
    return est[keep_e], gt[keep_g]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("run")
    p.add_argument("out", nargs="?")
    p.add_argument("--slam", action="append", default=[], help="LABEL=SLAM_RUN_FOLDER")
    p.add_argument("--title", default="")
    a = p.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: no figure", file=sys.stderr)
        return 0
    out = a.out or os.path.join(a.run, "figures", "coslam_dataset.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.2))
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:purple"]
    ply = os.path.join(a.run, "map.ply")
    if os.path.exists(ply):
        pts, cols = read_ply(ply)
        static = cols[:, 2] > 150
        dyn = cols[:, 0] > 200
        ax.scatter(pts[static, 0], pts[static, 1], s=1, c="#4670c8", alpha=0.35, label="static points")
        ax.scatter(pts[dyn, 0], pts[dyn, 1], s=1, c="#e62828", alpha=0.35, label="dynamic points")
    errors = []
    for i in range(4):
        est = read_tum(os.path.join(a.run, f"cam{i}_estimate.tum"))
        gt = read_tum(os.path.join(a.run, f"cam{i}_groundtruth.tum"))
        if est is None:
            continue
        if gt is not None:
            ax.plot(gt[:, 1], gt[:, 2], color="k", lw=3, alpha=0.25)
            e, g = associate(est, gt)
            if len(e):
                errors.append((i, e[:, 0] - est[0, 0], np.linalg.norm(e[:, 1:4] - g[:, 1:4], axis=1)))
        ax.plot(est[:, 1], est[:, 2], color=colours[i], lw=1.2, label=f"coslam cam{i}")
    for spec in a.slam:
        label, folder = spec.split("=", 1)
        est = read_tum(os.path.join(folder, "frames.tum"))
        gt = read_tum(os.path.join(folder, "groundtruth.tum"))
        if est is None or gt is None:
            continue
        e, g = associate(est, gt)
        if len(e) < 3:
            continue
        s, R, t = umeyama_sim3(e[:, 1:4], g[:, 1:4])
        q = (s * (R @ e[:, 1:4].T)).T + t
        ax.plot(q[:, 0], q[:, 1], "--", lw=1.2, label=f"slam {label} (Sim3)")
    ax.set_aspect("equal", "datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("from above (truth grey)")
    ax.legend(fontsize=7, loc="best", markerscale=6)

    rig = os.path.join(a.run, "rig.csv")
    if os.path.exists(rig):
        d = np.loadtxt(rig, delimiter=",", comments="#", ndmin=2)
        if len(d):
            ax2.plot(d[:, 0], d[:, 4] * 100, label=f"estimated (scale {d[0, 5]:.3f})")
            ax2.axhline(d[0, 3] * 100, color="k", ls="--", label=f"calibrated {d[0, 3] * 100:.2f} cm")
        ax2.set_ylabel("cam0-cam1 distance [cm]")
        ax2.set_title("rig baseline per step")
    else:
        for i, t, e in errors:
            ax2.plot(t, e * 100, color=colours[i], label=f"cam{i}")
        ax2.set_ylabel("position error, no alignment [cm]")
        ax2.set_title("metric error per step")
    ax2.set_xlabel("t [s]")
    ax2.legend(fontsize=8)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
