#!/usr/bin/python3
"""A `mavis sim` export as a Middlebury-style image folder with ground-truth cameras.

    sim_to_middlebury.py EXPORT OUT [--name NAME]

Every mav*/cam0 of EXPORT (pinhole, no distortion) goes into OUT/NAME/: its images, renamed
<mav>_<index>.png, and NAME_par.txt, one line per image, "file k11 .. k33 r11 .. r33 t1 t2 t3"
with x = K (R X + t) (R, t: world to camera), from groundtruth.tum (T_world_body) at the image
stamp and the camera's T_BS. `mavis recon` and scripts/compare_colmap.sh read such a folder and
score the sparse models against these cameras, as for the Middlebury rings.
"""
import argparse
import pathlib
import shutil
import sys

import numpy as np


def fail(path, line, what):
    sys.exit(f"{path}:{line}: {what}")


def read_tum(path):
    rows = []
    for n, text in enumerate(path.read_text().splitlines(), 1):
        if not text.strip() or text.startswith("#"):
            continue
        v = text.split()
        if len(v) != 8:
            fail(path, n, f"expected 8 values (t x y z qx qy qz qw), got {len(v)}")
        rows.append([float(x) for x in v])
    if not rows:
        fail(path, 0, "no poses")
    a = np.array(rows)
    if np.any(np.diff(a[:, 0]) <= 0):
        fail(path, 0, "stamps do not increase")
    return a


def quat_to_matrix(qx, qy, qz, qw):
    q = np.array([qw, qx, qy, qz])
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def pose_at(gt, t_s, path):
    """T_world_body at t_s: the sample at the stamp (within 1 us), else between its neighbours."""
    i = int(np.searchsorted(gt[:, 0], t_s))
    for j in (i - 1, i):
        if 0 <= j < len(gt) and abs(gt[j, 0] - t_s) < 1e-6:
            row = gt[j]
            break
    else:
        if i == 0 or i == len(gt):
            fail(path, 0, f"image stamp {t_s:.6f} s outside the ground truth")
        a, b = gt[i - 1], gt[i]
        w = (t_s - a[0]) / (b[0] - a[0])
        qa, qb = a[4:8], b[4:8] if np.dot(a[4:8], b[4:8]) >= 0 else -b[4:8]
        row = np.concatenate([[t_s], (1 - w) * a[1:4] + w * b[1:4], (1 - w) * qa + w * qb])
    T = np.eye(4)
    T[:3, :3] = quat_to_matrix(*row[4:8])
    T[:3, 3] = row[1:4]
    return T


def read_camera(path):
    """intrinsics and T_BS of a mavis sim sensor.yaml (no YAML module needed for its layout)."""
    text = path.read_text()
    if "camera_model: pinhole" not in text or "distortion_coefficients: []" not in text:
        fail(path, 0, "only undistorted pinhole cameras are supported")
    fx = fy = cx = cy = None
    data = []
    in_tbs = False
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if s.startswith("intrinsics:"):
            fx, fy, cx, cy = [float(v) for v in s.split("[")[1].split("]")[0].split(",")]
        if s.startswith("T_BS:"):
            in_tbs = True
        if in_tbs and ("data:" in s or data):
            body = s.split("data:")[-1].replace("[", "").replace("]", "")
            data += [float(v) for v in body.split(",") if v.strip()]
            if "]" in s:
                in_tbs = False
    if fx is None or len(data) != 16:
        fail(path, 0, "no intrinsics or no 4x4 T_BS")
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]]), np.array(data).reshape(4, 4)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("export", type=pathlib.Path)
    ap.add_argument("out", type=pathlib.Path)
    ap.add_argument("--name", default="structure")
    args = ap.parse_args()
    mavs = sorted(p for p in args.export.iterdir() if (p / "cam0" / "data.csv").is_file())
    if not mavs:
        sys.exit(f"{args.export}: no mav*/cam0/data.csv")
    folder = args.out / args.name
    folder.mkdir(parents=True, exist_ok=True)
    lines = []
    for mav in mavs:
        K, T_body_cam = read_camera(mav / "cam0" / "sensor.yaml")
        gt_path = mav / "groundtruth.tum"
        gt = read_tum(gt_path)
        csv = mav / "cam0" / "data.csv"
        index = 0
        for n, text in enumerate(csv.read_text().splitlines(), 1):
            if not text.strip() or text.startswith("#"):
                continue
            parts = [p.strip() for p in text.split(",")]
            if len(parts) != 2:
                fail(csv, n, "expected 'timestamp,filename'")
            source = mav / "cam0" / "data" / parts[1]
            if not source.is_file():
                fail(csv, n, f"image {source.name} does not exist")
            T_world_cam = pose_at(gt, int(parts[0]) * 1e-9, gt_path) @ T_body_cam
            R = T_world_cam[:3, :3].T
            t = -R @ T_world_cam[:3, 3]
            name = f"{mav.name}_{index:04d}.png"
            shutil.copyfile(source, folder / name)
            values = list(K.ravel()) + list(R.ravel()) + list(t)
            lines.append(name + " " + " ".join(f"{v:.12g}" for v in values))
            index += 1
    (folder / f"{args.name}_par.txt").write_text(f"{len(lines)}\n" + "\n".join(lines) + "\n")
    print(f"{folder}: {len(lines)} images from {len(mavs)} vehicle(s)")


if __name__ == "__main__":
    main()
