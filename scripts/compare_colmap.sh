#!/usr/bin/env bash
# Side-by-side sparse reconstruction: COLMAP (CPU SIFT, exhaustive matcher, incremental mapper)
# and `mavis recon --sparse-only` on the same images and the same fixed intrinsics. Both models
# are scored by mavis against the dataset's ground-truth cameras (COLMAP's through
# `mavis recon --from-colmap`), and a table is printed: registered images, mean reprojection
# error, camera centre and rotation error after Sim3 alignment, wall time.
#
#   scripts/compare_colmap.sh DATASET [MAX_SIZE_PX] [WORK_DIR]
#
# DATASET is a folder `mavis recon` accepts (e.g. ../shared/data/middlebury_templeSparseRing).
# MAX_SIZE_PX (default 0: full size) downscales for both (COLMAP: SiftExtraction.max_image_size).
# Environment: MAVIS (the mavis binary, default build/bin/mavis), COLMAP (default colmap),
# THREADS (default 2), MAPPER_TIMEOUT (seconds, default 900), INIT_PAIR ("ID1,ID2": COLMAP image
# ids of the initial pair, which skips COLMAP's own search for one).
set -euo pipefail

dataset=${1:?usage: compare_colmap.sh DATASET [MAX_SIZE_PX] [WORK_DIR]}
max_size=${2:-0}
work=${3:-$(mktemp -d)}
mavis=${MAVIS:-build/bin/mavis}
colmap=${COLMAP:-colmap}
threads=${THREADS:-2}
mkdir -p "$work"

# The image folder and its intrinsics (K.txt of Strecha, or the first line of a Middlebury par).
first_image=$(find "$dataset" -maxdepth 3 -type f \( -iname '*.jpg' -o -iname '*.png' \) | sort | head -1)
images=$(dirname "$first_image")
(cd "$images" && ls | grep -iE '\.(jpg|jpeg|png)$' | sort) > "$work/image_list.txt"
par=$(ls "$images"/*_par.txt 2>/dev/null | head -1 || true)
if [[ -f "$images/K.txt" ]]; then
  read -r fx _ cx _ fy cy < <(tr '\n' ' ' < "$images/K.txt" | awk '{print $1, $2, $3, $4, $5, $6}')
elif [[ -n "$par" ]]; then
  read -r fx cx fy cy < <(awk 'NR == 2 {print $2, $4, $6, $7}' "$par")
else
  echo "no K.txt or *_par.txt next to the images in $images" >&2
  exit 2
fi
# COLMAP's pixel origin is the corner of the top-left pixel, OpenCV's (and these files') its centre.
camera_params=$(awk -v fx="$fx" -v fy="$fy" -v cx="$cx" -v cy="$cy" \
  'BEGIN {printf "%.6f,%.6f,%.6f,%.6f", fx, fy, cx + 0.5, cy + 0.5}')

now() { date +%s.%N; }

echo "COLMAP on $images ($(wc -l < "$work/image_list.txt") images), work folder $work" >&2
rm -rf "$work/colmap" && mkdir -p "$work/colmap/sparse" "$work/colmap/txt"
max_size_arg=()
if [[ "$max_size" -gt 0 ]]; then max_size_arg=(--SiftExtraction.max_image_size "$max_size"); fi
t0=$(now)
"$colmap" feature_extractor --database_path "$work/colmap/db.db" --image_path "$images" \
  --image_list_path "$work/image_list.txt" \
  --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 \
  --ImageReader.camera_params "$camera_params" \
  --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads "$threads" "${max_size_arg[@]}" \
  > "$work/colmap/log.txt" 2>&1
"$colmap" exhaustive_matcher --database_path "$work/colmap/db.db" \
  --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads" >> "$work/colmap/log.txt" 2>&1
# Debian's COLMAP 3.8 can spin forever in "Finding good initial image pair" (colmap issues #1345,
# #1911): bound it.
init_arg=()
if [[ -n "${INIT_PAIR:-}" ]]; then
  init_arg=(--Mapper.init_image_id1 "${INIT_PAIR%,*}" --Mapper.init_image_id2 "${INIT_PAIR#*,}")
fi
if ! timeout "${MAPPER_TIMEOUT:-900}" "$colmap" mapper --database_path "$work/colmap/db.db" --image_path "$images" \
  --output_path "$work/colmap/sparse" --Mapper.num_threads "$threads" \
  --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0 \
  --Mapper.ba_refine_extra_params 0 "${init_arg[@]}" >> "$work/colmap/log.txt" 2>&1; then
  echo "colmap mapper failed or timed out (MAPPER_TIMEOUT=${MAPPER_TIMEOUT:-900} s); see $work/colmap/log.txt" >&2
  exit 1
fi
t1=$(now)
# The mapper may split the images into several models: take the largest.
largest=$(dirname "$(ls -S "$work"/colmap/sparse/*/images.bin | head -1)")
"$colmap" model_converter --input_path "$largest" --output_path "$work/colmap/txt" \
  --output_type TXT >> "$work/colmap/log.txt" 2>&1
colmap_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.1f", b - a}')

echo "mavis on the same images" >&2
t0=$(now)
"$mavis" recon "$dataset" --out "$work/mavis" --sparse-only --overwrite --no-progress \
  --max-size "$max_size" --threads "$threads" > "$work/mavis.txt"
t1=$(now)
mavis_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.1f", b - a}')
"$mavis" recon "$dataset" --out "$work/colmap_eval" --from-colmap "$work/colmap/txt" \
  --sparse-only --overwrite --no-progress --max-size "$max_size" > "$work/colmap_eval.txt"

/usr/bin/python3 - "$work" "$colmap_s" "$mavis_s" <<'PY'
import json, sys
work, colmap_s, mavis_s = sys.argv[1], sys.argv[2], sys.argv[3]
rows = [("COLMAP 3.8", json.load(open(f"{work}/colmap_eval/metrics.json")), colmap_s),
        ("mavis", json.load(open(f"{work}/mavis/metrics.json")), mavis_s)]
print("| method | registered | points | mean reproj. px | centre err. mean | centre err. max "
      "| rot. err. mean deg | rot. err. max deg | reproj. with true cameras px | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, m, wall in rows:
    s, g = m["sfm"], m.get("ground_truth", {})
    f = lambda k, d=4: f"{g[k]:.{d}f}" if k in g else "-"
    print(f"| {name} | {s['num_registered']}/{m['num_images']} | {s['num_points']} "
          f"| {s['mean_reprojection_error_px']:.3f} | {f('mean_center_error')} "
          f"| {f('max_center_error')} | {f('mean_rotation_error_deg', 3)} "
          f"| {f('max_rotation_error_deg', 3)} | {f('mean_truth_reprojection_px', 2)} | {wall} |")
PY
