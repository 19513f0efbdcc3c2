#!/usr/bin/python3
"""Plots docs/figures/sim_scenarios.png: top views (x-y) of the shipped scenarios.

The CSV comes from the test ShippedScenarios.WriteTheirTrajectoriesForTheFigure:
  MAVIS_SCENARIO_CSV=$PWD/build/scenarios.csv \\
      build/bin/sim_scenario_test --gtest_filter='*ForTheFigure'
  /usr/bin/python3 scripts/plot_scenarios.py build/scenarios.csv docs/figures/sim_scenarios.png
Columns: scenario, scene, kind (vehicle | target), name, t_s, x, y, z. A vehicle without a
trajectory (closed loop) has one row: its start point.
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

# Outlines of the built-in scenes (scene_generators.h), metres: (x0, y0, width, depth, label).
SCENE_OUTLINES = {
    "room": [(-5, -4, 10, 8, "room walls")],
    "floor": [(-4, -4, 8, 8, "centre floor patch")],
    "arena_robots": [(-8, -6, 16, 12, "arena walls")],
    "arena": [(-8, -6, 16, 12, "arena walls")],
    "structure": [(-4, -3, 8, 6, "house")],
}


def main():
    path, output = sys.argv[1], sys.argv[2]
    data = OrderedDict()
    with open(path) as f:
        for row in csv.DictReader(f):
            scenario = data.setdefault(row["scenario"], {"scene": row["scene"], "tracks": {}})
            track = scenario["tracks"].setdefault((row["kind"], row["name"]), ([], []))
            track[0].append(float(row["x"]))
            track[1].append(float(row["y"]))

    n = len(data)
    cols = 4
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 3.3 * rows), dpi=80)
    axes = axes.ravel()
    for ax, (name, scenario) in zip(axes, data.items()):
        for x0, y0, w, h, label in SCENE_OUTLINES.get(scenario["scene"], []):
            ax.add_patch(patches.Rectangle((x0, y0), w, h, fill=False, ec="0.6", lw=1,
                                           ls="--", label=label))
        colour = 0
        for (kind, vehicle), (xs, ys) in scenario["tracks"].items():
            if kind == "target":
                ax.plot(xs, ys, color="k", lw=2, alpha=0.5, label=f"target '{vehicle}'")
            elif len(xs) == 1:
                ax.plot(xs, ys, "o", color=f"C{colour}", label=f"{vehicle} (closed loop)")
                colour += 1
            else:
                ax.plot(xs, ys, color=f"C{colour}", lw=1.2, label=vehicle)
                ax.plot(xs[0], ys[0], ">", color=f"C{colour}", ms=6)
                colour += 1
        ax.set_title(f"{name}  ({scenario['scene']})", fontsize=10)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.margins(0.08)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7, loc="upper right", framealpha=0.8)
    for ax in axes[n:]:
        ax.axis("off")
    fig.supxlabel("x [m]", fontsize=9)
    fig.supylabel("y [m]", fontsize=9)
    fig.tight_layout()
    fig.savefig(output)


if __name__ == "__main__":
    main()
