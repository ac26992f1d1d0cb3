#!/usr/bin/env bash
# Builds the instrumented tree build-asan/ with clang: AddressSanitizer + UBSan for the test
# suite and libFuzzer coverage for the scene fuzzer, one build for both (run_sanitizers.sh,
# run_fuzz.sh). clang compiles this code 2-3x faster than g++ under the sanitizers. It is a
# portable build (SPHLAB_NATIVE=OFF): the main suite tests the AVX2 paths of this machine,
# this one the scalar fallbacks (framework/src/neighbours.cpp).
# Usage: bash scripts/sanitized_build.sh [TARGET...]   (default: everything)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
bash scripts/setup.sh clang libomp-dev libclang-rt-14-dev
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DSPHLAB_SANITIZE=ON -DSPHLAB_FUZZ=ON -DSPHLAB_NATIVE=OFF > /dev/null
targets=()
for target in "$@"; do targets+=(--target "$target"); done
cmake --build build-asan -j"$(nproc 2>/dev/null || echo 2)" "${targets[@]}"
