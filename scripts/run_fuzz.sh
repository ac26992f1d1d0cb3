#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer for a bounded time (the scene_fuzzer target of the
# instrumented build-asan/, shared with run_sanitizers.sh). Crashes are saved in build-asan/.
# Usage: bash scripts/run_fuzz.sh [SECONDS]   (default 60)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
seconds="${1:-60}"
bash scripts/sanitized_build.sh scene_fuzzer
mkdir -p build-asan/corpus
cp tests/fuzz/corpus/*.json build-asan/corpus/
cd build-asan
./scene_fuzzer -max_total_time="$seconds" -max_len=4096 -dict=../tests/fuzz/scene.dict -print_final_stats=1 corpus
