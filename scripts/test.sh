#!/usr/bin/env bash
# Installs what is missing, builds everything and runs every test (unit, e2e, real data).
# Tests that need ../shared/data skip with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir "${MAVIS_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" --timeout 600
