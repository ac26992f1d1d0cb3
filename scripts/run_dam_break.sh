#!/usr/bin/env bash
# The main job: the paper's dam break (5000 particles, XSPH eps 0.03 + alpha 0.06, dt 1e-4 s,
# to t = 2 s) with its plots. Results and PNGs go to results/dam_break_paper_5000/ (or $1).
# Usage: bash scripts/run_dam_break.sh [RESULTS_DIR]
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
bash scripts/setup.sh python3-matplotlib
out="${1:-results/dam_break_paper_5000}"
status=0
build/sphlab run scenes/dam_break_paper_5000.json --out "$out" --overwrite || status=$?
# Exit code 3 (a stability criterion breached) still leaves complete results to plot.
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then exit "$status"; fi
/usr/bin/python3 scripts/plot_dam_break.py "$out"
echo "results and plots in $out"
# The verdict last, where it is read: the paper's ghost walls lose fluid at the toe.
/usr/bin/python3 - "$out/run_summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
breaches = ", ".join(f"{b['criterion']} at t = {b['time']:.3f} s" for b in s.get("breaches", []))
print(f"verdict: {s['verdict']}; {s['escaped_particles']} fluid particles lost" + (f"; breaches: {breaches}" if breaches else ""))
PY
exit "$status"
