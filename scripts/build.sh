#!/usr/bin/env bash
# Configures and builds mavis in ./build (Ninja, ccache when present). Extra arguments go to
# CMake, e.g. scripts/build.sh -DMAVIS_BUILD_BENCHMARKS=OFF.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${MAVIS_BUILD_DIR:-build}
# Paths relative to the checkout in ccache's hashes, so that every clone shares one cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMAVIS_WARNINGS_AS_ERRORS="$werror" "$@"
cmake --build "$build_dir" --parallel "$(nproc)"
