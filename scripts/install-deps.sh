#!/usr/bin/env bash
# Installs the Debian 12 packages mavis needs to build, test and plot. Idempotent: when every
# package is already installed it only checks and returns in about a second.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # libraries (DESIGN.md section 4)
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev libcli11-dev libspdlog-dev
  libfmt-dev nlohmann-json3-dev libtbb-dev libapriltag-dev
  # reconstruction: 2D constrained Delaunay (CGAL), Poisson surface (Open3D)
  libcgal-dev libopen3d-dev
  # simulator: OpenGL through a surfaceless EGL context (Mesa llvmpipe or a GPU), Embree rays,
  # mesh files through assimp
  libegl-dev libgl-dev libegl1-mesa-dev libgl1-mesa-dri libgles-dev libembree-dev libassimp-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # figures (scripts run /usr/bin/python3 with Debian's numpy and matplotlib)
  python3 python3-numpy python3-matplotlib
  # style checks
  clang-format clang-tidy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
