#!/usr/bin/env bash
# The main job on its built-in default: installs what is missing, builds, and flies the simulated
# AR.Drone 2 around a 2 m square in the room on its own monocular SLAM, the scale-estimating EKF
# and the PID path follower (thesis ch. 4) with `mavis fly scenarios/ardrone_square.yaml`,
# writing the run folder (reference, estimated and true trajectories, scale, metrics, timings,
# figures) to runs/fly. Extra arguments go to `mavis fly`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./"${MAVIS_BUILD_DIR:-build}"/bin/mavis fly scenarios/ardrone_square.yaml --out runs/fly \
  --overwrite "$@"
