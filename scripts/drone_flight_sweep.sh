#!/usr/bin/env bash
# The toy-drone closed-loop sweep of thesis ch. 4 (Table 4.2 style): every ardrone path (hover,
# square, circle, diamond) over 5 seeds, flown on the estimate and with the controller fed the
# ground truth (the bound of what estimation costs), and the square with the EKF's delay plans A,
# B and C at 75 ms and 200 ms of video latency. Writes OUT/table.md (mean over the seeds, the
# worst seed in brackets) and one run folder per flight.
#
#   scripts/drone_flight_sweep.sh BUILD_DIR [OUT_DIR] [SEEDS] [PATHS]
#     SEEDS default "1 2 3 4 5", PATHS default "hover square circle diamond";
#     PLANS=0 skips the delay-plan part, PLAN_SEEDS (default SEEDS) sets its seeds.
# Each flight takes ~1-2x real time on one core (rendering + SLAM); run it niced.
set -euo pipefail
build=${1:?usage: drone_flight_sweep.sh BUILD_DIR [OUT_DIR] [SEEDS] [PATHS]}
out=${2:-runs/drone_flight_sweep}
seeds=${3:-"1 2 3 4 5"}
paths=${4:-"hover square circle diamond"}
plan_seeds=${PLAN_SEEDS:-$seeds}
root=$(cd "$(dirname "$0")/.." && pwd)
mavis="$build/bin/mavis"
[ -x "$mavis" ] || mavis="$build/apps/mavis"
[ -x "$mavis" ] || { echo "no mavis binary under $build" >&2; exit 2; }
mkdir -p "$out"

fly() {  # scenario run_dir extra-args...
  local scenario=$1 dir=$2
  shift 2
  if [ ! -f "$dir/metrics.json" ]; then
    "$mavis" fly "$scenario" --out "$dir" --overwrite --no-figures --no-progress "$@" \
      > "$dir.log" 2>&1 || echo "FAILED: $scenario $* (see $dir.log)" >&2
  fi
}

for p in $paths; do
  for s in $seeds; do
    for input in estimate truth; do
      fly "$root/scenarios/ardrone_$p.yaml" "$out/${p}_${input}_seed$s" --seed "$s" \
        --controller-input "$input"
    done
  done
done

if [ "${PLANS:-1}" != 0 ]; then
  for latency in 0.075 0.200; do
    scenario="$out/ardrone_square_latency_${latency}.yaml"
    sed "s/latency_s: 0.075/latency_s: $latency/; s/^name: ardrone_square/name: ardrone_square_$latency/" \
      "$root/scenarios/ardrone_square.yaml" > "$scenario"
    for plan in A B C; do
      for s in $plan_seeds; do
        fly "$scenario" "$out/plan${plan}_${latency}_seed$s" --seed "$s" --plan "$plan"
      done
    done
  done
fi

/usr/bin/python3 - "$out" "$seeds" "$paths" "$plan_seeds" <<'PY'
import json, os, sys
out, seeds, paths, plan_seeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()

def scale_until_landing(run, true_scale):
    """(error at the path's end, seconds from the scale's start until it stays within 2 %)."""
    first = last = last_out = None
    t_first_after = None
    samples = []
    for line in open(os.path.join(run, "flight.csv")):
        if line[0] == "#":
            continue
        r = line.split(",")
        if r[1] == "landing":
            break
        scale = float(r[26])
        if scale > 0 and true_scale > 0:
            samples.append((float(r[0]), scale / true_scale - 1.0))
    if not samples:
        return float("nan"), float("nan")
    outside = [t for t, e in samples if abs(e) > 0.02]
    settled = samples[0][0] if not outside else next((t for t, e in samples if t > outside[-1]), None)
    return samples[-1][1], (settled - samples[0][0]) if settled is not None else float("nan")


def load(name, seed_list=None):
    rows = []
    for s in seed_list or seeds:
        run = os.path.join(out, f"{name}_seed{s}")
        f = os.path.join(run, "metrics.json")
        if os.path.exists(f):
            m = json.load(open(f))
            err, settle = scale_until_landing(run, m["scale"]["true"])
            m["scale"]["path_end_error"], m["scale"]["settle_s"] = err, settle
            rows.append(m)
    return rows

def cell(rows, get, scale=100.0, fmt="{:.1f}"):
    vals = [get(r) for r in rows]
    if not vals:
        return "-"
    worst = max(vals, key=abs)
    return f"{fmt.format(scale * sum(vals) / len(vals))} ({fmt.format(scale * worst)})"

lines = ["| path | controller input | runs completed | RMS [cm] | max [cm] | estimate RMS [cm] "
         "| scale error at path end [%] | scale within 2 % after init [s] |",
         "|---|---|---|---|---|---|---|---|"]
for p in paths:
    for inp in ("estimate", "truth"):
        rows = load(f"{p}_{inp}")
        done = sum(1 for r in rows if r["completed"])
        lines.append(f"| {p} | {inp} | {done}/{len(rows)} | {cell(rows, lambda r: r['tracking']['rms_m'])} "
                     f"| {cell(rows, lambda r: r['tracking']['max_m'])} "
                     f"| {cell(rows, lambda r: r['estimate']['rms_m'])} "
                     f"| {cell(rows, lambda r: r['scale']['path_end_error'], fmt='{:+.2f}')} "
                     f"| {cell(rows, lambda r: r['scale']['settle_s'], scale=1.0)} |")
lines += ["", "| plan | video latency | runs completed | RMS [cm] | max [cm] | estimate RMS [cm] |",
          "|---|---|---|---|---|---|"]
for latency in ("0.075", "0.200"):
    for plan in "ABC":
        rows = load(f"plan{plan}_{latency}", plan_seeds)
        if not rows:
            continue
        done = sum(1 for r in rows if r["completed"])
        lines.append(f"| {plan} | {float(latency) * 1000:.0f} ms | {done}/{len(rows)} "
                     f"| {cell(rows, lambda r: r['tracking']['rms_m'])} "
                     f"| {cell(rows, lambda r: r['tracking']['max_m'])} "
                     f"| {cell(rows, lambda r: r['estimate']['rms_m'])} |")
text = "\n".join(lines) + "\n"
open(os.path.join(out, "table.md"), "w").write(text)
print(text)
PY
