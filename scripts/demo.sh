#!/usr/bin/env bash
# The main job on its built-in default: installs what is missing, builds, and runs `mavis demo`,
# which writes its run folder (trajectories, metrics, figure) to runs/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./"${MAVIS_BUILD_DIR:-build}"/bin/mavis demo --out runs/demo "$@"
