#!/usr/bin/env bash
# A/B of two builds on a scene as users run it: alternates `sphlab run SCENE` of build A and
# build B (ABAB..., one at a time, one thread unless THREADS is set, --set overrides passed on
# to both) and prints the median particle-steps/s of each (run_summary.json, setup and output
# included), the median of B's rate over A's in each pair of runs and their range, and the same
# for the pair sweep's ms per step (run.log). A run that ends with breaches recorded (exit 3, such as the
# paper's dam break losing particles) counts; any other failure stops the script. The scenes'
# results are not kept. A_SET / B_SET: one more KEY=VALUE override for that side only, so that
# one build can be compared with itself under two settings.
# Usage: [THREADS=N] [A_SET=KEY=VALUE] [B_SET=KEY=VALUE] bash scripts/run_ab.sh BUILD_A BUILD_B PAIRS SCENE [--set KEY=VALUE ...]
#   e.g. bash scripts/run_ab.sh /tmp/base/build build 3 scenes/taylor_green_delta_plus.json --set run.t_end=0.25
#        A_SET=run.cell_size=support/2 bash scripts/run_ab.sh build build 3 scenes/dam_break_paper_5000.json --set run.t_end=0.3
# Run on a quiet machine: other jobs make the timings meaningless (docs/benchmarks.md).
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
if [ $# -lt 4 ]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" >&2; exit 2; fi
a="$1"; b="$2"; pairs="$3"; shift 3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
for ((k = 0; k < pairs; ++k)); do
  for side in A B; do
    build="$a"; own="${A_SET:-}"
    if [ "$side" = B ]; then build="$b"; own="${B_SET:-}"; fi
    own_set=(); [ -z "$own" ] || own_set=(--set "$own")
    out="$work/$side"
    status=0
    "$build/sphlab" run "$@" "${own_set[@]}" --threads "${THREADS:-1}" --no-progress --overwrite --out "$out" > "$work/log" 2>&1 || status=$?
    if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then  # 3: finished with breaches recorded (timed all the same)
      echo "run_ab.sh: $build/sphlab run exited $status:"; tail -3 "$work/log"; exit 1
    fi
    sweep=$(sed -n 's/.*ms per step: pair sweep \([0-9.]*\),.*/\1/p' "$out/run.log" | tail -1)
    if [ -z "$sweep" ]; then echo "run_ab.sh: no \"ms per step\" line in $out/run.log ($build/sphlab)"; exit 1; fi
    echo "$side $(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["particle_steps_per_second"])' "$out/run_summary.json") $sweep" >> "$work/rows"
  done
done
/usr/bin/python3 - "$work/rows" "$a${A_SET:+ (--set $A_SET)}" "$b${B_SET:+ (--set $B_SET)}" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
a = [(float(r[1]), float(r[2])) for r in rows if r[0] == "A"]
b = [(float(r[1]), float(r[2])) for r in rows if r[0] == "B"]
for name, side in ((sys.argv[2], a), (sys.argv[3], b)):  # the builds, with A_SET / B_SET
    print(f"{name}: {len(side)} runs, median {statistics.median(r for r, _ in side) / 1e6:.3f} M particle-steps/s, "
          f"pair sweep {statistics.median(s for _, s in side):.3f} ms/step")
rate = [y[0] / x[0] for x, y in zip(a, b)]
sweep = [x[1] / y[1] for x, y in zip(a, b)]  # A's time over B's: above 1 when B is faster
print(f"B / A rate per pair of runs: median {statistics.median(rate):.3f} ({min(rate):.3f}-{max(rate):.3f})")
print(f"A / B pair sweep time: median {statistics.median(sweep):.3f} ({min(sweep):.3f}-{max(sweep):.3f})")
PY
