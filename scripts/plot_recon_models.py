"""Renders a `mavis recon` run (sparse model, and the fused dense points when there are any):
the points seen from one of the model's cameras, and a top view with the camera centres.

    /usr/bin/python3 scripts/plot_recon_models.py RUN_DIR TITLE OUT.png [REFERENCE_IMAGE_INDEX]

RUN_DIR holds sparse/{cameras,images}.txt, sparse.ply and optionally dense/fused.ply.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read_ply_vertices(path):
    with open(path, "rb") as f:
        header = b""
        while not header.endswith(b"end_header\n"):
            line = f.readline()
            if not line:
                raise ValueError(f"{path}: no end_header")
            header += line
        lines = header.decode().split("\n")
        fmt = next(l for l in lines if l.startswith("format")).split()[1]
        n = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
        props, in_vertex = [], False
        for l in lines:
            if l.startswith("element"):
                in_vertex = l.startswith("element vertex")
            elif l.startswith("property") and in_vertex:
                props.append(l.split())
        types = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8",
                 "uchar": "u1", "uint8": "u1", "int": "<i4", "int32": "<i4", "uint": "<u4"}
        dtype = np.dtype([(p[-1], types[p[1]]) for p in props])
        if fmt == "ascii":
            rows = [f.readline().split() for _ in range(n)]
            out = np.zeros(n, dtype=dtype)
            for k, p in enumerate(props):
                out[p[-1]] = [float(r[k]) for r in rows]
            return out
        return np.frombuffer(f.read(n * dtype.itemsize), dtype=dtype)


def quat_to_matrix(w, x, y, z):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def read_model(sparse):
    cameras = {}
    for line in open(os.path.join(sparse, "cameras.txt")):
        if line.startswith("#") or not line.strip():
            continue
        v = line.split()
        p = [float(x) for x in v[4:]]
        fx, fy, cx, cy = (p[0], p[0], p[1], p[2]) if v[1] in ("SIMPLE_PINHOLE",
                                                             "SIMPLE_RADIAL") else p[:4]
        cameras[int(v[0])] = (int(v[2]), int(v[3]), fx, fy, cx, cy)
    images = []
    lines = [l for l in open(os.path.join(sparse, "images.txt")) if not l.startswith("#")]
    for k in range(0, len(lines) - 1, 2):
        v = lines[k].split()
        if len(v) < 10:
            continue
        R = quat_to_matrix(*[float(x) for x in v[1:5]])
        t = np.array([float(x) for x in v[5:8]])
        images.append((v[9], R, t, cameras[int(v[8])]))
    return images


def main():
    run, title, out = sys.argv[1], sys.argv[2], sys.argv[3]
    ref = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    images = read_model(os.path.join(run, "sparse"))
    dense_path = os.path.join(run, "dense", "fused.ply")
    dense = os.path.exists(dense_path)
    v = read_ply_vertices(dense_path if dense else os.path.join(run, "sparse.ply"))
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(float)
    rgb = np.stack([v["red"], v["green"], v["blue"]], axis=1) / 255.0
    rng = np.random.default_rng(1)
    if len(xyz) > 300000:
        sel = rng.choice(len(xyz), 300000, replace=False)
        xyz, rgb = xyz[sel], rgb[sel]
    centres = np.array([-R.T @ t for _, R, t, _ in images])

    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    # Seen from the reference camera, far points first so near ones are drawn on top.
    name, R, t, (w, h, fx, fy, cx, cy) = images[min(ref, len(images) - 1)]
    p = xyz @ R.T + t
    keep = p[:, 2] > 1e-6
    p, c = p[keep], rgb[keep]
    u, vv = fx * p[:, 0] / p[:, 2] + cx, fy * p[:, 1] / p[:, 2] + cy
    inside = (u >= 0) & (u < w) & (vv >= 0) & (vv < h)
    order = np.argsort(-p[inside, 2])
    axes[0].scatter(u[inside][order], vv[inside][order], c=c[inside][order],
                    s=3.0 if dense else 6.0, marker=".", linewidths=0)
    axes[0].set_xlim(0, w)
    axes[0].set_ylim(h, 0)
    axes[0].set_aspect("equal")
    axes[0].set_facecolor("black")
    axes[0].set_title(f"{'fused dense' if dense else 'sparse'} points seen from {name}")
    # Top view: the plane spanned by the two main directions of the camera centres.
    mean = centres.mean(axis=0)
    _, _, vt = np.linalg.svd(centres - mean)
    basis = vt[:2] if len(centres) > 2 else np.eye(3)[:2]
    q, qc = (xyz - mean) @ basis.T, (centres - mean) @ basis.T
    lo, hi = np.percentile(q, 1, axis=0), np.percentile(q, 99, axis=0)
    axes[1].scatter(q[:, 0], q[:, 1], c=rgb, s=0.5, marker=".", linewidths=0)
    axes[1].plot(qc[:, 0], qc[:, 1], "r^", markersize=4, label="cameras")
    span = np.vstack([lo, hi, qc.min(axis=0), qc.max(axis=0)])
    pad = 0.05 * (span.max(axis=0) - span.min(axis=0))
    axes[1].set_xlim(span[:, 0].min() - pad[0], span[:, 0].max() + pad[0])
    axes[1].set_ylim(span[:, 1].min() - pad[1], span[:, 1].max() + pad[1])
    axes[1].set_aspect("equal")
    axes[1].legend(loc="upper right")
    axes[1].set_title(f"top view ({len(images)} cameras, {len(v)} points)")
    fig.suptitle(title)
    plt.tight_layout()
    plt.savefig(out, dpi=80)


if __name__ == "__main__":
    main()
