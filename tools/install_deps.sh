#!/usr/bin/env bash
# Installs every build, test and benchmark dependency of rotowarp from Debian 12 packages.
# Safe to run twice: apt-get install skips what is already there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libvulkan-dev vulkan-tools mesa-vulkan-drivers vulkan-validationlayers
  glslang-tools spirv-tools
  libglm-dev libstb-dev nlohmann-json3-dev libcli11-dev catch2 libeigen3-dev
  libsuitesparse-dev libopenblas-dev  # CHOLMOD, the composite grid's direct solve, on OpenBLAS
  libopencv-dev
  opencv-doc  # examples/data/Megamind.avi: the real footage the tracking tests run on (tests/data)
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
  libxxhash-dev
  libglfw3-dev libimgui-dev xvfb xauth
  clang-14 libclang-rt-14-dev  # the fuzz targets (tests/fuzz): libFuzzer and its sanitizer runtimes
)

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
