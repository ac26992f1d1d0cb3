#!/usr/bin/env bash
# The main job: the paper's dam break (5000 particles, XSPH eps 0.03 + alpha 0.06, dt 1e-4 s,
# to t = 2 s) with its plots. Results and PNGs go to results/dam_break_paper_5000/ (or $1).
# Usage: bash scripts/run_dam_break.sh [RESULTS_DIR]
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
SPHLAB_TARGETS=sphlab bash scripts/setup.sh python3-matplotlib
out="${1:-results/dam_break_paper_5000}"
status=0
build/sphlab run scenes/dam_break_paper_5000.json --out "$out" --overwrite || status=$?
# Exit code 3 (a stability criterion breached) still leaves complete results to plot.
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then exit "$status"; fi
/usr/bin/python3 scripts/plot_dam_break.py "$out"
# The verdict last, where it is read: lost fluid, breaches, the headline figures against the
# experiment, where the plots are.
/usr/bin/python3 - "$out" <<'PY'
import json, os, subprocess, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "run_summary.json")))
m = json.loads(subprocess.run(["/usr/bin/python3", os.path.join("scripts", "dam_break_metrics.py"), out, "--json"],
                              check=True, capture_output=True, text=True).stdout)[0]
lost = [row.split(",") for row in open(os.path.join(out, "escaped_particles.csv")).read().splitlines()[1:]]
first_loss = f", the first at t = {float(lost[0][0]):.3f} s" if lost else ""
breaches = ", ".join(f"{b['criterion']} at t = {b['time']:.3f} s" for b in s.get("breaches", [])) or "none"
front, height = m.get("front_vs_martin_moyce", {}), m.get("height_vs_martin_moyce", {})
print("\n==== verdict: %s ====" % s["verdict"])
print(f"fluid particles lost: {s['escaped_particles']} of {s['escaped_particles'] + s['fluid_particles']}{first_loss}")
print(f"stability breaches: {breaches}")
print(f"surge front vs Martin & Moyce 1952: RMS {front.get('rms', float('nan')):.3f} in Z = x/a "
      f"({front.get('points', 0)} points before the far wall)")
print(f"column height vs Martin & Moyce 1952: mean {height.get('mean', float('nan')):+.3f}, "
      f"largest {height.get('max', float('nan')):+.3f}, RMS {height.get('rms', float('nan')):.3f} in eta = h/H")
print(f"run: {s['steps']} steps in {s['wall_seconds']:.0f} s wall, {s.get('cpu_seconds', 0):.0f} s CPU")
print(f"results and plots: {out}/ (snapshots.png, surge_front.png, energy.png, mean_density.png, wall_force.png)")
PY
exit "$status"
