#!/usr/bin/env bash
# The main job on its built-in default: installs what is missing, builds, and flies the simulated
# 50 g quadrotor around a square on its own optical-flow odometry (thesis ch. 3) with
# `mavis fly scenarios/ultralight_square.yaml`, writing the run folder (estimated and true
# trajectories, metrics, timings, figures) to runs/fly. Extra arguments go to `mavis fly`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./"${MAVIS_BUILD_DIR:-build}"/bin/mavis fly scenarios/ultralight_square.yaml --out runs/fly \
  --overwrite "$@"
