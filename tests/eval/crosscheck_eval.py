#!/usr/bin/env python3
"""Independent numpy implementation of mavis' trajectory metrics, for cross-checking the C++.

It reads the trajectory files itself (TUM, EuRoC csv, KITTI), associates, aligns and computes
APE (translation part, rotation angle) and RPE (consecutive pairs, delta in frames or metres)
following evo's definitions (evo.core.sync, geometry.umeyama_alignment, metrics, filters), and
prints one JSON object. Run by tests/eval/eval_crosscheck_test.cc; usable by hand:

  crosscheck_eval.py --ref gt.txt --est est.txt --align sim3 --rpe-delta 1 --rpe-unit m
"""

import argparse
import json
import sys

import numpy as np


# ---------------------------------------------------------------- readers

def data_lines(path):
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#"):
                yield line


def quat_to_matrix(w, x, y, z):
    q = np.array([w, x, y, z], dtype=float)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def project_to_rotation(m):
    """Nearest rotation (polar factor U V^T) of a nearly orthonormal 3x3, as mavis' KITTI reader
    does: the published 3x4 matrices are rounded to 7-9 digits. evo uses them as they are, which
    moves rotation errors by ~1e-7 rad and positions not at all."""
    u, _, vt = np.linalg.svd(m)
    return u @ vt


KEEP_DUPLICATE_STAMPS = False


def read_tum(path):
    stamps, poses = [], []
    for line in data_lines(path):
        v = [float(s) for s in line.split()]
        if len(v) != 8:
            raise ValueError(f"{path}: expected 8 columns, got {len(v)}")
        if stamps and v[0] == stamps[-1] and not KEEP_DUPLICATE_STAMPS:
            # A repeated stamp: mavis keeps the first pose (evo keeps both).
            continue
        pose = np.eye(4)
        pose[:3, :3] = quat_to_matrix(v[7], v[4], v[5], v[6])
        pose[:3, 3] = v[1:4]
        stamps.append(v[0])
        poses.append(pose)
    return np.array(stamps), poses


def read_euroc_csv(path):
    stamps, poses = [], []
    for line in data_lines(path):
        fields = [s.strip() for s in line.split(",")]
        pose = np.eye(4)
        pose[:3, 3] = [float(s) for s in fields[1:4]]
        pose[:3, :3] = quat_to_matrix(*[float(s) for s in fields[4:8]])
        stamps.append(int(fields[0]) * 1e-9)
        poses.append(pose)
    return np.array(stamps), poses


def read_kitti(path, times_path):
    poses = []
    for line in data_lines(path):
        v = np.array([float(s) for s in line.split()])
        if v.size != 12:
            raise ValueError(f"{path}: expected 12 columns, got {v.size}")
        m = v.reshape(3, 4)
        pose = np.eye(4)
        pose[:3, :3] = project_to_rotation(m[:, :3])
        pose[:3, 3] = m[:, 3]
        poses.append(pose)
    if times_path:
        stamps = np.array([float(s) for s in data_lines(times_path)])
    else:
        stamps = 0.1 * np.arange(len(poses))
    return stamps, poses


def read(path, fmt, kitti_times):
    if fmt == "tum":
        return read_tum(path)
    if fmt == "euroc":
        return read_euroc_csv(path)
    if fmt == "kitti":
        return read_kitti(path, kitti_times)
    raise ValueError(f"unknown format {fmt}")


# ---------------------------------------------------------------- metrics

def associate(t_ref, t_est, max_diff, offset):
    """evo: the shorter list drives and takes the argmin of |diff| within max_diff."""
    t_est = t_est + offset
    if len(t_est) > len(t_ref):
        short, long_ = t_ref, t_est
        ref_drives = True
    else:
        short, long_ = t_est, t_ref
        ref_drives = False
    idx_short, idx_long = [], []
    for i, t in enumerate(short):
        diffs = np.abs(long_ - t)
        j = int(np.argmin(diffs))
        if diffs[j] <= max_diff:
            idx_short.append(i)
            idx_long.append(j)
    return (idx_short, idx_long) if ref_drives else (idx_long, idx_short)


def umeyama(x, y, with_scale):
    """x, y: 3xn; returns s, R, t with y ~ s R x + t."""
    n = x.shape[1]
    mx = x.mean(axis=1, keepdims=True)
    my = y.mean(axis=1, keepdims=True)
    xc = x - mx
    yc = y - my
    var_x = np.sum(xc * xc) / n
    cov = yc @ xc.T / n
    u, d, vt = np.linalg.svd(cov)
    s_diag = np.ones(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0.0:
        s_diag[2] = -1.0
    r = u @ np.diag(s_diag) @ vt
    s = float(d @ s_diag / var_x) if with_scale else 1.0
    t = my[:, 0] - s * r @ mx[:, 0]
    return s, r, t


def alignment(ref, est, mode, n_align):
    p_ref = np.array([p[:3, 3] for p in ref])
    p_est = np.array([p[:3, 3] for p in est])
    n = len(ref) if n_align < 0 else min(n_align, len(ref))
    if mode == "none":
        return 1.0, np.eye(3), np.zeros(3)
    if mode in ("se3", "sim3", "scale"):
        s, r, t = umeyama(p_est[:n].T, p_ref[:n].T, mode != "se3")
        if mode == "scale":
            return s, np.eye(3), np.zeros(3)
        return s, r, t
    if mode == "origin":
        m = ref[0] @ np.linalg.inv(est[0])
        return 1.0, m[:3, :3], m[:3, 3]
    if mode == "translation":
        return 1.0, np.eye(3), (p_ref[:n] - p_est[:n]).mean(axis=0)
    raise ValueError(mode)


def apply(s, r, t, poses):
    out = []
    for p in poses:
        q = np.eye(4)
        q[:3, :3] = r @ p[:3, :3]
        q[:3, 3] = s * (r @ p[:3, 3]) + t
        out.append(q)
    return out


def rotation_angle_deg(r):
    # atan2(sin, cos) with sin from the skew part and cos from the trace: precise at any angle,
    # unlike arccos of the trace near 0.
    c = np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)
    s = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
    return float(np.degrees(np.arctan2(s, c)))


def stats(e):
    e = np.asarray(e, dtype=float)
    return {
        "count": int(e.size),
        "rmse": float(np.sqrt(np.mean(e ** 2))),
        "mean": float(np.mean(e)),
        "median": float(np.median(e)),
        "std": float(np.std(e)),
        "min": float(np.min(e)),
        "max": float(np.max(e)),
        "sse": float(np.sum(e ** 2)),
    }


def inv(p):
    q = np.eye(4)
    q[:3, :3] = p[:3, :3].T
    q[:3, 3] = -p[:3, :3].T @ p[:3, 3]
    return q


def rpe_pairs(poses, delta, unit):
    if unit == "frames":
        ids = list(range(0, len(poses), int(delta)))
    else:
        positions = np.array([p[:3, 3] for p in poses])
        steps = np.concatenate([[0.0], np.linalg.norm(np.diff(positions, axis=0), axis=1)])
        ids, path = [], 0.0
        for i, step in enumerate(steps):
            path += step
            if path >= delta:
                ids.append(i)
                path = 0.0
    return list(zip(ids, ids[1:]))


def rpe(ref, est, delta, unit):
    pairs = rpe_pairs(est, delta, unit)
    trans, rot = [], []
    for i, j in pairs:
        e = inv(inv(ref[i]) @ ref[j]) @ (inv(est[i]) @ est[j])
        trans.append(float(np.linalg.norm(e[:3, 3])))
        rot.append(rotation_angle_deg(e[:3, :3]))
    return {"translation_m": stats(trans), "rotation_deg": stats(rot), "first_pair": pairs[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", required=True)
    ap.add_argument("--est", required=True)
    ap.add_argument("--ref-format", default="tum", choices=["tum", "euroc", "kitti"])
    ap.add_argument("--est-format", default="tum", choices=["tum", "euroc", "kitti"])
    ap.add_argument("--kitti-times", default="")
    ap.add_argument("--max-diff", type=float, default=0.01)
    ap.add_argument("--offset", type=float, default=0.0)
    ap.add_argument("--align", default="se3")
    ap.add_argument("--n-align", type=int, default=-1)
    ap.add_argument("--rpe-delta", type=float, default=1.0)
    ap.add_argument("--rpe-unit", default="frames", choices=["frames", "m"])
    ap.add_argument("--rpe-align", default="none")
    ap.add_argument("--keep-duplicate-stamps", action="store_true",
                    help="keep every pose of a repeated TUM stamp, as evo does")
    a = ap.parse_args()
    global KEEP_DUPLICATE_STAMPS
    KEEP_DUPLICATE_STAMPS = a.keep_duplicate_stamps

    t_ref, ref = read(a.ref, a.ref_format, a.kitti_times)
    t_est, est = read(a.est, a.est_format, a.kitti_times)
    i_ref, i_est = associate(t_ref, t_est, a.max_diff, a.offset)
    ref_m = [ref[i] for i in i_ref]
    est_m = [est[i] for i in i_est]

    s, r, t = alignment(ref_m, est_m, a.align, a.n_align)
    est_a = apply(s, r, t, est_m)
    ape_t = [float(np.linalg.norm(pe[:3, 3] - pr[:3, 3])) for pe, pr in zip(est_a, ref_m)]
    ape_r = [rotation_angle_deg(pe[:3, :3].T @ pr[:3, :3]) for pe, pr in zip(est_a, ref_m)]

    s2, r2, t2 = alignment(ref_m, est_m, a.rpe_align, a.n_align)
    rpe_result = rpe(ref_m, apply(s2, r2, t2, est_m), a.rpe_delta, a.rpe_unit)

    json.dump({
        "num_matches": len(i_ref),
        "first_match": [i_ref[0], i_est[0]],
        "scale": s,
        "ate": {"translation_m": stats(ape_t), "rotation_deg": stats(ape_r)},
        "rpe": rpe_result,
    }, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
