#!/usr/bin/env bash
# Two builds on a machine that other jobs share (docs/benchmarks.md, "A shared machine"):
# alternates builds A and B (ABAB..., PAIRS times) in two situations, each `sphlab run SCENE` with
# the default thread count (chosen from the machine's load) and the --set overrides given:
#   together:   two runs of the build started at once (both see an idle machine at their start);
#   busy later: one run, with a process that keeps one core busy from 2 s after its start.
# Prints each run's wall time (run_summary.json), the thread changes its log reports, and per
# situation the median of A's wall time over B's (B's speed-up) with its range. A run that ends
# with breaches recorded (exit 3) counts; any other failure stops the script.
# Usage: bash scripts/shared_machine_runs.sh BUILD_A BUILD_B PAIRS SCENE [--set KEY=VALUE ...]
#   e.g. bash scripts/shared_machine_runs.sh /tmp/base/build build 3 scenes/dam_break_paper_5000.json --set run.t_end=0.4
# Nothing else may run meanwhile: the only other load must be the one the script makes.
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
if [ $# -lt 4 ]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" >&2; exit 2; fi
a="$1"; b="$2"; pairs="$3"; shift 3
work=$(mktemp -d); spinner=""; first=""
trap '[ -n "$first" ] && kill "$first" 2>/dev/null; [ -n "$spinner" ] && kill "$spinner" 2>/dev/null; wait; rm -rf "$work"; true' EXIT
run() {  # BUILD OUT: one run, its wall time and thread changes appended to OUT.row
  local status=0
  "$1/sphlab" run "${scene[@]}" --no-progress --overwrite --out "$2" > "$2.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then  # 3: finished with breaches recorded
    echo "shared_machine_runs.sh: $1/sphlab run exited $status:"; tail -3 "$2.log"; exit 1
  fi
}
wall() { /usr/bin/python3 -c 'import json, sys; print(round(json.load(open(sys.argv[1]))["wall_seconds"], 2))' "$1/run_summary.json"; }
changes() { grep -h "threads: " "$1/run.log" | sed 's/.*threads: \([0-9]* -> [0-9]*\) at t = \([0-9.]*\) s.*/\1 at \2 s/' | paste -sd ';' || true; }
scene=("$@")
for ((k = 0; k < pairs; ++k)); do
  for side in A B; do
    build="$a"; [ "$side" = B ] && build="$b"
    run "$build" "$work/one" & first=$!
    run "$build" "$work/two"
    wait "$first"; first=""
    echo "together $side $(wall "$work/one") $(wall "$work/two") [$(changes "$work/one") | $(changes "$work/two")]" >> "$work/rows"
    (sleep 2; exec yes > /dev/null) & spinner=$!
    run "$build" "$work/one"
    kill "$spinner" 2>/dev/null || true; wait "$spinner" 2>/dev/null || true; spinner=""
    echo "busy_later $side $(wall "$work/one") - [$(changes "$work/one")]" >> "$work/rows"
  done
done
/usr/bin/python3 - "$work/rows" "$a" "$b" <<'PY'
import statistics, sys
rows = [line.split(" ", 4) for line in open(sys.argv[1])]
for situation, title in (("together", "two runs started together (wall s of each)"),
                         ("busy_later", "one run, a core kept busy from 2 s on (wall s)")):
    print(title + ":")
    own = {"A": [], "B": []}
    for name, side, first, second, changes in rows:
        if name != situation:
            continue
        walls = [float(first)] + ([float(second)] if second != "-" else [])
        own[side].append(max(walls))  # together: the pair's time to solution
        print("  %s (%s): %s  threads %s" % (side, sys.argv[2] if side == "A" else sys.argv[3],
                                            " / ".join("%.2f" % w for w in walls), changes.strip()))
    ratios = [x / y for x, y in zip(own["A"], own["B"])]
    print("  A / B (the later of each pair's runs): median %.2f (%s)" % (statistics.median(ratios), ", ".join("%.2f" % r for r in ratios)))
PY
