#!/usr/bin/env bash
# The runs behind docs/paper-solver.md's tables: the paper's 800-particle dam breaks (alpha 0.01,
# alpha 0.06, XSPH 0.03 alone), the main job (5000 particles) and the Koshizuka & Oka scale case
# at 1250 and 5000 particles, each as shipped, then scripts/paper_solver_table.py writes
# docs/paper-solver/runs.md and runs.json (with the commit that made them). About 7 minutes on
# 2 cores; run on a quiet machine (the wall times are in the table).
# With --quick the same runs stop at t = 0.6 s and go to a scratch folder; the table is written
# there and its divergence and particle-loss times are checked against docs/paper-solver/runs.json
# for the window the quick runs cover (a run's first 0.6 s are bit for bit those of the full run).
# Usage: bash scripts/paper_solver_runs.sh [--quick] [BUILD_DIR]   (default build)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
quick=0
if [ "${1:-}" = "--quick" ]; then quick=1; shift; fi
build="${1:-build}"
if [ "$quick" -eq 1 ]; then
  out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
  extra=(--set run.t_end=0.6)
else
  out=results/paper_solver; extra=()
fi
mkdir -p "$out"
run() {  # NAME SCENE [--set ...]
  local name="$1" scene="$2"; shift 2
  local status=0
  "$build/sphlab" run "scenes/$scene.json" --out "$out/$name" --overwrite --no-progress -q "$@" "${extra[@]}" || status=$?
  # 3: the run recorded breaches (lost fluid, density or energy out of band); it is a result here.
  if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then echo "run $name failed with exit code $status"; exit 1; fi
}
run paper_800_alpha0.01 dam_break_paper_800_alpha0.01
run paper_800_alpha0.06 dam_break_paper_800_alpha0.06
run paper_800_xsph0.03 dam_break_paper_800_xsph0.03
run paper_5000 dam_break_paper_5000
run koshizuka_oka_1250 dam_break_koshizuka_oka
run koshizuka_oka_5000 dam_break_koshizuka_oka --set fluid.0.spacing=0.00292 --set run.time_step.dt=5e-5
if [ "$quick" -eq 1 ]; then
  /usr/bin/python3 scripts/plot_dam_break.py "$out/paper_5000" > /dev/null  # the main job's plots still work
  /usr/bin/python3 scripts/paper_solver_table.py "$out" "$out" --check docs/paper-solver/runs.json
else
  /usr/bin/python3 scripts/paper_solver_table.py "$out" docs/paper-solver
fi
