"""Renders docs/figures/mvs_structure.png from the fused points and Poisson surface (PLY) of the
structure_mvs run: python3 mvs_structure.py POINTS.ply SURFACE.ply OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read_ply_vertices(path):
    with open(path, "rb") as f:
        header = b""
        while not header.endswith(b"end_header\n"):
            header += f.readline()
        lines = header.decode().split("\n")
        n = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
        props = []
        in_vertex = False
        for l in lines:
            if l.startswith("element"):
                in_vertex = l.startswith("element vertex")
            elif l.startswith("property") and in_vertex:
                props.append(l.split())
        types = {"float": "<f4", "double": "<f8", "uchar": "u1", "int": "<i4"}
        dtype = np.dtype([(p[2], types[p[1]]) for p in props])
        return np.frombuffer(f.read(n * dtype.itemsize), dtype=dtype)


points = read_ply_vertices(sys.argv[1])
surface = read_ply_vertices(sys.argv[2])
rng = np.random.default_rng(1)
sel = rng.choice(len(points), size=min(len(points), 120000), replace=False)
p = points[sel]
colour = np.stack([p["red"], p["green"], p["blue"]], axis=1) / 255.0
fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
axes[0].scatter(p["x"], p["y"], c=colour, s=0.2)
axes[0].set_title("fused points, top view")
axes[1].scatter(p["x"], p["z"], c=colour, s=0.2)
axes[1].set_title("fused points, side view (y up)")
s = surface[rng.choice(len(surface), size=min(len(surface), 120000), replace=False)]
axes[2].scatter(s["x"], s["z"], c=s["z"], s=0.2, cmap="viridis")
axes[2].set_title("Poisson surface vertices, side view")
for a in axes:
    a.set_aspect("equal")
    a.set_xlim(-12, 12)
    a.set_xlabel("x [m]")
axes[0].set_ylim(-12, 12)
axes[1].set_ylim(-0.5, 7)
axes[2].set_ylim(-0.5, 7)
plt.tight_layout()
plt.savefig(sys.argv[3], dpi=80)
