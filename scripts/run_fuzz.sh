#!/usr/bin/env bash
# Builds the scene-loader libFuzzer target with clang (build-fuzz/) and fuzzes for a bounded
# time. Crashes are saved in build-fuzz/.
# Usage: bash scripts/run_fuzz.sh [SECONDS]   (default 60)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
seconds="${1:-60}"
bash scripts/setup.sh clang libomp-dev libclang-rt-14-dev
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSPHLAB_FUZZ=ON \
  -DSPHLAB_BUILD_TESTS=OFF > /dev/null
cmake --build build-fuzz -j"$(nproc 2>/dev/null || echo 2)" --target scene_fuzzer
mkdir -p build-fuzz/corpus
cp tests/fuzz/corpus/*.json build-fuzz/corpus/
cd build-fuzz
./scene_fuzzer -max_total_time="$seconds" -max_len=4096 -dict=../tests/fuzz/scene.dict -print_final_stats=1 corpus
