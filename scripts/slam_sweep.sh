#!/usr/bin/env bash
# The thesis ch. 4 accuracy sweep of `mavis slam` (docs/slam.md): the room flights of
# scenarios/room_slam_{low,medium,high}.yaml (60 s, forward 640x360 camera at 20 Hz) with path
# seeds 1..5 (the noise seed follows), each
#   1. exported with `mavis sim` and run with `mavis slam --single-thread --save-map`: ATE after
#      Sim(3) alignment in % of the path, initialisation time after the camera starts moving;
#   2. run again with 1 s of black frames at 20 s: time to relocalise after the images return;
#   3. a second flight (6 s hovering, shaken, 0.3 m beside and 15 deg off where the first was at
#      10 s) relocalised into the saved map: success, time, and its error through the first
#      flight's alignment.
# Writes OUT/sweep.csv and prints a Markdown table. Needs the mavis binary and a python3 with
# numpy ($PYTHON, default python3).
#
#   scripts/slam_sweep.sh [--mavis build/bin/mavis] [--out runs/slam_sweep] [--levels "low"]
#                         [--seeds "1 2"] [--duration-s 60]
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
mavis="${here}/build/bin/mavis"
out="runs/slam_sweep"
levels="low medium high"
seeds="1 2 3 4 5"
duration=60
while [[ $# -gt 0 ]]; do
  case "$1" in
    --mavis) mavis="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --levels) levels="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --duration-s) duration="$2"; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -x "${mavis}" ]] || { echo "no mavis binary at ${mavis} (--mavis PATH)" >&2; exit 2; }
mkdir -p "${out}"
python="${PYTHON:-python3}"

# The second flight: a hover scenario written from the first flight's ground truth.
revisit_yaml() {  # groundtruth.tum scenario.yaml out.yaml
  "${python}" - "$1" "$2" "$3" <<'EOF'
import math, sys, numpy as np
gt = np.loadtxt(sys.argv[1], comments="#")
row = gt[np.searchsorted(gt[:, 0], gt[0, 0] + 10.0)]
x, y, z, qx, qy, qz, qw = row[1:8]
yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
text = open(sys.argv[2]).read()
head, _, rest = text.partition("    trajectory:\n")
_, _, sensors = rest.partition("    sensors:\n")
hover = (f"    trajectory:\n      type: hover\n"
         f"      position_world: [{x:.4f}, {y + 0.3:.4f}, {z + 0.1:.4f}]\n"
         f"      yaw_deg: {math.degrees(yaw) + 15.0:.3f}\n      duration_s: 6\n"
         f"      excitation: {{amplitude_m: 0.15, yaw_amplitude_deg: 6, frequency_hz: 0.4}}\n")
head = head.replace("duration_s: 60", "duration_s: 6")
open(sys.argv[3], "w").write(head + hover + "    sensors:\n" + sensors)
EOF
}

for level in ${levels}; do
  for seed in ${seeds}; do
    tag="${level}_s${seed}"
    d="${out}/${tag}"
    mkdir -p "${d}"
    sed "s/seed: 1  # path seed/seed: ${seed}  # path seed/" \
      "${here}/scenarios/room_slam_${level}.yaml" > "${d}/scenario.yaml"
    if [[ ! -f "${d}/data/mav0/cam0/data.csv" ]]; then
      "${mavis}" sim "${d}/scenario.yaml" --out "${d}/data" --seed "${seed}" \
        --duration-s "${duration}" --overwrite --no-progress > "${d}/sim.log"
    fi
    "${mavis}" slam "${d}/data" --out "${d}/run" --single-thread --overwrite --no-progress \
      --no-figure --save-map "${d}/map.bin" > "${d}/run.log" || true
    "${mavis}" slam "${d}/data" --out "${d}/blackout" --single-thread --overwrite \
      --no-progress --no-eval --black-frames 20:1 > "${d}/blackout.log" || true
    revisit_yaml "${d}/run/groundtruth.tum" "${d}/scenario.yaml" "${d}/revisit.yaml"
    if [[ ! -f "${d}/revisit_data/mav0/cam0/data.csv" ]]; then
      "${mavis}" sim "${d}/revisit.yaml" --out "${d}/revisit_data" --seed $((seed + 100)) \
        --overwrite --no-progress > "${d}/revisit_sim.log"
    fi
    "${mavis}" slam "${d}/revisit_data" --out "${d}/revisit" --single-thread --overwrite \
      --no-progress --no-eval --load-map "${d}/map.bin" > "${d}/revisit.log" || true
    echo "done ${tag}" >&2
  done
done

"${python}" - "${out}" ${levels// / } -- ${seeds} <<'EOF'
import json, math, sys, numpy as np
out = sys.argv[1]
split = sys.argv.index("--")
levels, seeds = sys.argv[2:split], sys.argv[split + 1:]

def load(path):
    try:
        return json.load(open(path))
    except OSError:
        return None

def tum(path):
    try:
        a = np.atleast_2d(np.loadtxt(path, comments="#"))
    except (OSError, ValueError):
        return np.zeros((0, 8))
    return a if a.shape[-1] == 8 else np.zeros((0, 8))  # an empty file: no pose

def quat_to_matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])

rows = []
for level in levels:
    for seed in seeds:
        d = f"{out}/{level}_s{seed}"
        run, bo, rv = load(f"{d}/run/metrics.json"), load(f"{d}/blackout/metrics.json"), \
            load(f"{d}/revisit/metrics.json")
        r = dict(level=level, seed=seed)
        if run:
            fe = run.get("frame_errors", {})
            r.update(path_m=run.get("path_length_m", float("nan")),
                     ate_m=fe.get("ate_sim3_rmse_m", float("nan")),
                     ate_pct=fe.get("ate_percent_of_path", float("nan")),
                     init_s=run.get("init_after_motion_s", float("nan")),
                     lost=run.get("lost_frames", -1), to_end=run.get("tracked_to_end", False),
                     maps=run.get("maps", 1),
                     kfs=run.get("keyframes", 0), ms=run["timings"].get("total", {}).get(
                         "median_ms", float("nan")))
        gt_run = tum(f"{d}/run/groundtruth.tum")
        if run and run.get("initialised") and len(gt_run):
            # The motion start of metrics.json is the first 2 cm (or 2 deg) from the start, which
            # the shake of the "low" flights reaches before the path starts; this one is the
            # first 5 cm of travel.
            travel = np.linalg.norm(gt_run[:, 1:4] - gt_run[0, 1:4], axis=1)
            if (travel > 0.05).any():
                start_s = gt_run[np.argmax(travel > 0.05), 0] - gt_run[0, 0]
                r.update(init5_s=run["init_s"] - start_s)
        if bo and bo["blackouts"]:
            b = bo["blackouts"][0]
            r.update(bo_ok=b["recovered"] and b["relocalised"] and b["recovery_s"] <= 1.0,
                     bo_s=b["recovery_s"])
        if rv and run and run.get("frame_errors", {}).get("ok"):
            S = run["frame_errors"]["S_world_map"]
            est, gt = tum(f"{d}/revisit/frames.tum"), tum(f"{d}/revisit/groundtruth.tum")
            err = float("nan")
            if len(est) and len(gt):
                R = quat_to_matrix(S["rotation_wxyz"])
                p = S["scale"] * est[:, 1:4] @ R.T + np.array(S["translation"])
                idx = np.searchsorted(gt[:, 0], est[:, 0])
                ok = (idx < len(gt)) & (np.abs(gt[np.minimum(idx, len(gt) - 1), 0] - est[:, 0]) < 1e-3)
                if ok.any():
                    err = float(np.sqrt(np.mean(np.sum(
                        (p[ok] - gt[idx[ok], 1:4]) ** 2, axis=1))))
            first = rv["init_s"] if rv.get("relocalisations", 0) > 0 else float("nan")
            r.update(reloc_ok=rv.get("relocalisations", 0) > 0 and first <= 2.0 and err <= 0.1,
                     reloc_s=first, reloc_err_m=err)
        rows.append(r)

keys = ["level", "seed", "path_m", "ate_m", "ate_pct", "init_s", "init5_s", "lost", "maps",
        "to_end", "kfs", "ms", "bo_ok", "bo_s", "reloc_ok", "reloc_s", "reloc_err_m"]
with open(f"{out}/sweep.csv", "w") as f:
    f.write(",".join(keys) + "\n")
    for r in rows:
        f.write(",".join(str(r.get(k, "")) for k in keys) + "\n")
fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)
print("| level | seed | path m | ATE m | ATE % | init s after motion | init s after 5 cm | "
      "lost frames | maps | to end | "
      "keyframes | ms/frame | blackout ok | reloc after s | revisit ok | revisit reloc s | "
      "revisit error m |")
print("|" + "---|" * len(keys))
for r in rows:
    print("| " + " | ".join(fmt(r.get(k, "-")) for k in keys) + " |")
EOF
