#!/usr/bin/env bash
# A/B benchmark of two builds: alternates `sphlab-bench case` runs of build A and build B
# (ABAB..., one at a time, one thread unless THREADS is set; THREADS_B sets B's alone) and
# prints the median particle-steps/s, ns per pair and binning time per step of each (with the
# host's stolen CPU time during each run), and the median of B's rate over A's in each pair of
# runs. BUSY=1 keeps one core busy with another process during every run (a shared machine);
# REPS sets the repetitions per run (3). A_ARGS / B_ARGS: more case arguments for that side only
# (one build against itself under two settings); none of them may repeat a CASE ARG, --threads
# or --reps (the bench refuses an option given twice).
# Usage: [THREADS=N] [THREADS_B=M] [BUSY=1] [REPS=R] [A_ARGS=..] [B_ARGS=..] scripts/bench_ab.sh BUILD_A BUILD_B [PAIRS] [CASE ARGS...]
#   e.g. scripts/bench_ab.sh /tmp/old/build build 5 --particles 100000 --dimension 2
#        THREADS_B=2 scripts/bench_ab.sh build build 5 --particles 10000   (2 threads against 1)
#        A_ARGS="--cell-size support/2" scripts/bench_ab.sh build build 3 --particles 46656 --dimension 3
# Run on a quiet machine: other jobs make the timings meaningless (docs/benchmarks.md).
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
a="$1"; b="$2"; pairs="${3:-5}"; shift 3 || shift $#
args=("$@"); [ ${#args[@]} -eq 0 ] && args=(--particles 100000)
out=$(mktemp); spinner=""
trap 'rm -f "$out"; [ -n "$spinner" ] && kill "$spinner" 2>/dev/null; true' EXIT
threads_a="${THREADS:-1}"; threads_b="${THREADS_B:-$threads_a}"
read -r -a own_a <<< "${A_ARGS:-}"; read -r -a own_b <<< "${B_ARGS:-}"
for ((k = 0; k < pairs; ++k)); do
  for side in A B; do
    build="$a"; threads="$threads_a"; own=("${own_a[@]}")
    if [ "$side" = B ]; then build="$b"; threads="$threads_b"; own=("${own_b[@]}"); fi
    if [ "${BUSY:-0}" = 1 ]; then yes > /dev/null & spinner=$!; fi
    echo "$side $("$build/sphlab-bench" case "${args[@]}" "${own[@]}" --threads "$threads" --reps "${REPS:-3}" 2>/dev/null | tail -1)" >> "$out"
    if [ -n "$spinner" ]; then kill "$spinner" 2>/dev/null || true; wait "$spinner" 2>/dev/null || true; spinner=""; fi
  done
done
/usr/bin/python3 - "$out" "$a, threads $threads_a${A_ARGS:+, $A_ARGS}" "$b, threads $threads_b${B_ARGS:+, $B_ARGS}" <<'PY'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    side, record = line.split(" ", 1)
    rows.setdefault(side, []).append(json.loads(record))
for side, build in (("A", sys.argv[2]), ("B", sys.argv[3])):
    r = rows[side]
    rate = statistics.median(x["particle_steps_per_s"] for x in r) / 1e6
    pair = statistics.median(x["ns_per_pair"] for x in r)
    binning = statistics.median(x["binning_s"] for x in r) * 1e3
    rates = ", ".join("%.2f" % (x["particle_steps_per_s"] / 1e6) for x in r)
    # the host's stolen time during each run (builds before the bench recorded it: -)
    steal = ", ".join("-" if x.get("host_steal_fraction") is None else "%.0f" % (100 * x["host_steal_fraction"]) for x in r)
    print(f"{build}: {len(r)} runs, median {rate:.3f} M particle-steps/s, {pair:.2f} ns/pair, binning {binning:.3f} ms/step (rates {rates}; host steal % {steal})")
ratios = [y["particle_steps_per_s"] / x["particle_steps_per_s"] for x, y in zip(rows["A"], rows["B"])]
print(f"B / A per pair of runs: median {statistics.median(ratios):.2f} ({', '.join('%.2f' % q for q in ratios)})")
PY
