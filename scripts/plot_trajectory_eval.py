#!/usr/bin/env python3
"""Figure of a trajectory evaluation written by `mavis eval` / `mavis demo`.

Left: top view (x-y) of the reference and of the aligned estimate, the estimate coloured by its
error. Right: the error over time with its rmse, mean and median. Inputs are the files of the run
folder: <metric>_reference.tum and <metric>_estimate.tum (registered pairs, row k with row k) and
<metric>_errors.csv (t_s, translation_error_m, rotation_error_deg).

Uses Debian's numpy and matplotlib (Agg backend, no display). Exit code 3 when they are missing,
so that the caller can tell the user what to install; the metrics never depend on this figure.
"""

import argparse
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"plot_trajectory_eval.py: {error}; install python3-matplotlib and python3-numpy",
          file=sys.stderr)
    sys.exit(3)


def read_tum_positions(path):
    rows = [line.split() for line in open(path, encoding="utf-8")
            if line.strip() and not line.startswith("#")]
    data = np.array([[float(v) for v in row[:4]] for row in rows])
    return data[:, 0], data[:, 1:4]


def read_errors(path):
    data = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    return data[:, 0], data[:, 1], data[:, 2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", required=True, help="TUM file of the reference poses")
    ap.add_argument("--estimate", required=True, help="TUM file of the aligned estimate")
    ap.add_argument("--errors", required=True, help="csv: t_s, translation_error_m, ...")
    ap.add_argument("--metric", default="ATE", help="label of the error (ATE, RPE)")
    ap.add_argument("--title", default="", help="figure title")
    ap.add_argument("--out", required=True, help="PNG to write")
    args = ap.parse_args()

    _, p_ref = read_tum_positions(args.reference)
    _, p_est = read_tum_positions(args.estimate)
    t_err, e_trans, _ = read_errors(args.errors)
    t0 = t_err[0] if t_err.size else 0.0

    fig, (ax_top, ax_err) = plt.subplots(
        1, 2, figsize=(10.0, 4.2), gridspec_kw={"width_ratios": [1.0, 1.3]})
    # The reference is drawn thin on top so that the estimate's offset from it stays visible.
    ax_top.plot(p_ref[:, 0], p_ref[:, 1], color="black", lw=0.6, label="reference", zorder=4)
    if args.metric.upper() == "ATE" and len(e_trans) == len(p_est):
        points = ax_top.scatter(p_est[:, 0], p_est[:, 1], c=e_trans, s=5, cmap="viridis",
                                linewidths=0, label="estimate (aligned)", zorder=3)
        fig.colorbar(points, ax=ax_top, fraction=0.046, pad=0.02, label="error (m)")
    else:
        ax_top.plot(p_est[:, 0], p_est[:, 1], color="tab:blue", lw=1.6,
                    label="estimate (aligned)", zorder=3)
    ax_top.set_aspect("equal", adjustable="datalim")
    ax_top.set_xlabel("x (m)")
    ax_top.set_ylabel("y (m)")
    ax_top.set_title("top view")
    ax_top.legend(loc="best", fontsize=8)
    ax_top.grid(alpha=0.3)

    ax_err.plot(t_err - t0, e_trans, color="tab:blue", lw=0.9, label="error")
    if e_trans.size:
        rmse = float(np.sqrt(np.mean(e_trans ** 2)))
        for value, style, name in ((rmse, "-", "rmse"), (float(np.mean(e_trans)), "--", "mean"),
                                   (float(np.median(e_trans)), ":", "median")):
            ax_err.axhline(value, color="tab:red", ls=style, lw=1.0,
                           label=f"{name} {value:.4g} m")
    ax_err.set_xlabel("time since first pose (s)")
    ax_err.set_ylabel(f"{args.metric} translation (m)")
    ax_err.set_title(f"{args.metric} over time")
    ax_err.set_ylim(bottom=0.0)
    ax_err.legend(loc="upper left", fontsize=8)
    ax_err.grid(alpha=0.3)

    if args.title:
        fig.suptitle(args.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
