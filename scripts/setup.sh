#!/usr/bin/env bash
# Installs the Debian packages sphlab needs (if missing) and builds it in build/.
# Usage: [SPHLAB_TARGETS="sphlab ..."] bash scripts/setup.sh [extra Debian packages...]
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."

packages=(cmake g++ make binutils python3 nlohmann-json3-dev libspdlog-dev libfmt-dev libeigen3-dev libcli11-dev catch2 libopenmpi-dev openmpi-bin "$@")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
# SPHLAB_TARGETS="sphlab" builds only those targets (the main job needs no tests or benchmark).
targets=()
for t in ${SPHLAB_TARGETS:-}; do targets+=(--target "$t"); done
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
echo "building ${SPHLAB_TARGETS:-all targets} in build/ with $jobs jobs (log: build/build.log)"
start=$(date +%s)
if ! cmake --build build -j"$jobs" "${targets[@]}" > build/build.log 2>&1; then
  tail -n 40 build/build.log
  echo "build failed: the whole log is build/build.log"
  exit 1
fi
echo "built in $(( $(date +%s) - start )) s"
