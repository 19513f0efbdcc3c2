#!/usr/bin/env python3
"""The map and keyframe trajectory of a `mavis slam` run folder, as a figure.

    /usr/bin/python3 scripts/plot_slam.py RUN [--out PNG] [--title TEXT]

Reads RUN/map.ply (points and their colours: age or uncertainty), RUN/keyframes.tum,
RUN/frames.tum and, when the run had ground truth, RUN/groundtruth.tum and the Sim(3) alignment
S_world_map of RUN/metrics.json: then everything is drawn in the world frame (z up) with the
true path, else in the map frame (the first keyframe's camera: x right, y down, z forward).
Two panels: top view and side view. Default output: RUN/figures/slam_map.png.
"""

import argparse
import json
import os
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4",
             "uint": "u4", "float": "f4", "double": "f8", "int8": "i1", "uint8": "u1",
             "int16": "i2", "uint16": "u2", "int32": "i4", "uint32": "u4", "float32": "f4",
             "float64": "f8"}


def read_ply(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ValueError(f"{path}: not a PLY file")
        fmt, count, props, element = None, 0, [], None
        while True:
            line = f.readline().decode("ascii").strip()
            if line == "end_header":
                break
            parts = line.split()
            if parts[0] == "format":
                fmt = parts[1]
            elif parts[0] == "element":
                element = parts[1]
                if element == "vertex":
                    count = int(parts[2])
            elif parts[0] == "property" and element == "vertex":
                props.append((parts[2], PLY_TYPES[parts[1]]))
        if fmt == "ascii":
            data = np.loadtxt(f, max_rows=count, ndmin=2)
            return {name: data[:, i] for i, (name, _) in enumerate(props)}
        endian = "<" if fmt == "binary_little_endian" else ">"
        dtype = np.dtype([(name, endian + t) for name, t in props])
        data = np.frombuffer(f.read(dtype.itemsize * count), dtype=dtype, count=count)
        return {name: data[name].astype(float) for name, _ in props}


def read_tum(path):
    if not os.path.exists(path):
        return np.zeros((0, 8))
    data = np.loadtxt(path, comments="#", ndmin=2)
    return data if data.size else np.zeros((0, 8))


def quat_wxyz_to_matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("--out")
    parser.add_argument("--title")
    args = parser.parse_args()
    run = args.run
    metrics = json.load(open(os.path.join(run, "metrics.json")))
    ply = read_ply(os.path.join(run, "map.ply"))
    points = np.stack([ply["x"], ply["y"], ply["z"]], axis=1) if "x" in ply else np.zeros((0, 3))
    colours = (np.stack([ply["red"], ply["green"], ply["blue"]], axis=1) / 255.0
               if "red" in ply else "k")
    keyframes = read_tum(os.path.join(run, "keyframes.tum"))[:, 1:4]
    frames = read_tum(os.path.join(run, "frames.tum"))[:, 1:4]
    truth = read_tum(os.path.join(run, "groundtruth.tum"))[:, 1:4]

    errors = metrics.get("frame_errors", {})
    world = bool(errors.get("ok"))
    if world:
        S = errors["S_world_map"]
        R = quat_wxyz_to_matrix(S["rotation_wxyz"])
        t = np.array(S["translation"])
        def to_world(p):
            return S["scale"] * p @ R.T + t if len(p) else p
        points, keyframes, frames = to_world(points), to_world(keyframes), to_world(frames)
        if metrics.get("format") == "kitti":  # KITTI's world is camera 0's: y down, z forward
            views = [((0, 2), "x [m]", "z [m]", "top view (world: KITTI camera 0 of frame 0)"),
                     ((0, 1), "x [m]", "y [m] (down)", "side view")]
        else:
            views = [((0, 1), "x [m]", "y [m]", "top view (world)"),
                     ((0, 2), "x [m]", "z [m]", "side view (world)")]
    else:
        views = [((0, 2), "x [map]", "z [map]", "top view (map frame: x right, z forward)"),
                 ((0, 1), "x [map]", "y [map] (down)", "side view (map frame)")]

    # Keep the figure on the map: drop far outliers (points seen once at a grazing angle).
    if len(points) > 20:
        centre = np.median(points, axis=0)
        dist = np.linalg.norm(points - centre, axis=1)
        keep = dist <= np.percentile(dist, 98)
        points = points[keep]
        if not isinstance(colours, str):
            colours = colours[keep]

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    for ax, ((i, j), xl, yl, title) in zip(axes, views):
        ax.scatter(points[:, i], points[:, j], s=1.5, c=colours, linewidths=0, alpha=0.7,
                   label=f"{len(points)} map points")
        if world and len(truth):
            ax.plot(truth[:, i], truth[:, j], color="0.3", lw=1.0, ls="--", label="true path")
        if len(frames):
            ax.plot(frames[:, i], frames[:, j], color="tab:blue", lw=0.8,
                    label="per-frame poses")
        if len(keyframes):
            ax.plot(keyframes[:, i], keyframes[:, j], "o-", color="k", ms=3, lw=1.2,
                    label=f"{len(keyframes)} keyframes")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(title)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
    axes[0].legend(loc="best", fontsize=8, markerscale=4)
    summary = f"{os.path.basename(os.path.normpath(metrics['dataset']))} ({metrics['camera']})"
    if world:
        summary += (f": ATE {errors['ate_sim3_rmse_m']:.3f} m = "
                    f"{errors['ate_percent_of_path']:.2f} % of the "
                    f"{errors.get('path_length_m', metrics['path_length_m']):.1f} m tracked "
                    f"(of {metrics['path_length_m']:.1f} m, Sim3), {metrics['keyframes']} keyframes")
    fig.suptitle(args.title or summary)
    fig.tight_layout()
    out = args.out or os.path.join(run, "figures", "slam_map.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
