#!/usr/bin/python3
"""Figure of a `mavis sim` export: a mosaic of cam0 frames and the ground-truth path.

Usage: /usr/bin/python3 scripts/plot_sim_export.py EXPORT_DIR OUT.png [NUM_FRAMES]
EXPORT_DIR is the --out folder of `mavis sim`; the first mav folder (mav0) is plotted: frames
evenly spaced over mav0/cam0 (NUM_FRAMES, default 6) and mav0/groundtruth.tum seen from above
and as height over time, with the frame positions marked.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_frames(cam_dir):
    rows = []
    with open(f"{cam_dir}/data.csv") as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            stamp, name = line.strip().split(",")
            rows.append((int(stamp), name))
    return rows


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    export, out = argv[1], argv[2]
    num_frames = int(argv[3]) if len(argv) == 4 else 6
    mav = f"{export}/mav0"
    frames = read_frames(f"{mav}/cam0")
    gt = np.loadtxt(f"{mav}/groundtruth.tum", comments="#")
    if not frames or gt.size == 0:
        print(f"{mav}: no frames or no ground truth", file=sys.stderr)
        return 2
    picks = np.linspace(0, len(frames) - 1, num_frames).round().astype(int)
    t0 = gt[0, 0]

    cols = 3
    rows = (num_frames + cols - 1) // cols
    fig = plt.figure(figsize=(12, 2.6 * rows + 3.2))
    grid = fig.add_gridspec(rows + 1, cols * 2, height_ratios=[1] * rows + [1.25])
    marks = []
    for k, i in enumerate(picks):
        stamp, name = frames[i]
        ax = fig.add_subplot(grid[k // cols, 2 * (k % cols):2 * (k % cols) + 2])
        image = mpimg.imread(f"{mav}/cam0/data/{name}")
        ax.imshow(image, cmap="gray" if image.ndim == 2 else None, vmin=0, vmax=1)
        t = stamp * 1e-9 - t0
        ax.set_title(f"cam0  t = {t:.2f} s", fontsize=9)
        ax.axis("off")
        j = min(np.searchsorted(gt[:, 0], stamp * 1e-9), len(gt) - 1)
        marks.append((gt[j, 1], gt[j, 2], t, gt[j, 3]))

    top = fig.add_subplot(grid[rows, 0:3])
    top.plot(gt[:, 1], gt[:, 2], lw=1.2, label="ground truth (body)")
    for n, (x, y, _, _) in enumerate(marks):
        top.plot(x, y, "o", color="C3", ms=4)
        top.annotate(str(n + 1), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("path seen from above (frames numbered)", fontsize=9)
    top.grid(alpha=0.3)

    side = fig.add_subplot(grid[rows, 3:6])
    side.plot(gt[:, 0] - t0, gt[:, 3], lw=1.2)
    side.plot([m[2] for m in marks], [m[3] for m in marks], "o", color="C3", ms=4)
    side.set_xlabel("t [s]")
    side.set_ylabel("z [m]")
    side.set_title("height", fontsize=9)
    side.grid(alpha=0.3)

    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
