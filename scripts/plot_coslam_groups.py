#!/usr/bin/python3
"""Figure of the camera-groups scenario (tests/e2e/coslam_groups_e2e_test.cc).

    MAVIS_GROUPS_CSV_DIR=DIR build/bin/e2e_coslam_groups_test
    plot_coslam_groups.py DIR [OUT.png]

DIR holds groups.csv (with the map merge) and groups_without_merge.csv, one row per step and
camera: t_s, camera, group, valid, estimated x y z, true x y z (world, metres). Left: both
runs' estimated camera positions over the truth, from above, coloured by the camera's group in
the merged run. Right: the error of the camera 1 - camera 0 position difference over time with
and without the map merge, with the split and merge times.
"""

import csv
import sys

import numpy as np


def read(path):
    rows = list(csv.DictReader(open(path)))
    out = {}
    for c in sorted({int(r["camera"]) for r in rows}):
        rc = [r for r in rows if int(r["camera"]) == c]
        out[c] = {k: np.array([float(r[k]) for r in rc])
                  for k in ("t_s", "group", "valid", "x", "y", "z", "x_true", "y_true", "z_true")}
    return out


def relative_error(run):
    a, b = run[0], run[1]
    ok = (a["valid"] > 0) & (b["valid"] > 0)
    est = np.stack([b[k] - a[k] for k in ("x", "y", "z")], axis=1)
    true = np.stack([b[k + "_true"] - a[k + "_true"] for k in ("x", "y", "z")], axis=1)
    return a["t_s"][ok], np.linalg.norm(est - true, axis=1)[ok]


def group_changes(run):
    g = run[0]["group"] == run[1]["group"]
    t = run[0]["t_s"]
    return [(t[i], "merge" if g[i] else "split") for i in range(1, len(t)) if g[i] != g[i - 1]]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else folder + "/coslam_groups.png"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    merged = read(folder + "/groups.csv")
    apart = read(folder + "/groups_without_merge.csv")
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.2))
    colours = {0: "tab:blue", 1: "tab:orange"}
    for c, d in merged.items():
        ax.plot(d["x_true"], d["y_true"], color="0.6", lw=4, alpha=0.5,
                label="truth" if c == 0 else None)
        ok = d["valid"] > 0
        ax.plot(apart[c]["x"][ok], apart[c]["y"][ok], "--", color=colours[c], lw=1,
                label=f"camera {c}, without the map merge")
        ax.plot(d["x"][ok], d["y"][ok], "-", color=colours[c], lw=1.6,
                label=f"camera {c}, with the map merge")
        ax.plot(d["x_true"][0], d["y_true"][0], "o", color=colours[c])
        ax.plot(d["x_true"][-1], d["y_true"][-1], "s", color=colours[c])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("camera positions from above (o start, square end)")
    ax.legend(fontsize=7, loc="lower right")

    for run, label, style in ((merged, "with the map merge", "-"),
                              (apart, "without", "--")):
        t, e = relative_error(run)
        ax2.plot(t, e, style, label=label)
    for t, kind in group_changes(merged):
        ax2.axvline(t, color="k" if kind == "split" else "g", lw=0.8)
        ax2.text(t, ax2.get_ylim()[1] * 0.95, " " + kind, fontsize=8)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("error of camera 1 - camera 0 position [m]")
    ax2.set_title("the two cameras relative to each other")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
