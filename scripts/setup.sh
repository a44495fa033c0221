#!/usr/bin/env bash
# Set-up, step 1 of 2 (README): installs what is missing (Debian packages, a Python venv),
# configures and builds Release into build/, then runs the main job on the built-in synthetic
# sequence, writing its outputs to out/default/.
set -euo pipefail
cd "$(dirname "$0")/.."

apt_packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev libpng-dev libdeflate-dev libjpeg-dev zlib1g-dev libcpp-httplib-dev chromium clang-14 libclang-rt-14-dev
  libtbb-dev libhwy-dev libgtest-dev libgmock-dev libbenchmark-dev
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libopenni2-dev
  postgresql python3 python3-venv python3-dev
)
missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Python tools (evaluation cross-checks, DSE driver, analysis) in a venv inside the build folder.
bash scripts/setup_python.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DKF_PYTHON="$PWD/build/venv/bin/python" \
  -DKF_WITH_PYTHON_MODULE=ON
cmake --build build -j"$(nproc)"

./build/knobfusion run --out out/default
echo "setup: done; the default run's outputs are in out/default/"
