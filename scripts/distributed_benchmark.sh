#!/usr/bin/env bash
# The measurements behind docs/distributed.md: the 2D dam break (paper scheme, ghost walls,
# 125 000 fluid particles) and the 3D dam break with a box (wall particles, 42 240 fluid
# particles) on 1 rank x 1 thread, 1 rank x 2 threads and 2 ranks x 1 thread, the solver alone
# (no observers). Each run's run_summary.json gives the time per step, the halo bytes per step
# and the time in communication; scripts/distributed_model.py turns them into the tables and
# the model of a cluster run in docs/distributed.md. Under a minute on 2 cores (23 s in stop 38); run on a
# quiet machine.
# Usage: bash scripts/distributed_benchmark.sh [BUILD_DIR]   (default build)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
build="${1:-build}"
out=results/distributed
mkdir -p "$out"
mpirun_cmd=(mpirun --allow-run-as-root -np 2 --bind-to none)
common=(--no-progress -q --overwrite --set 'models.observers=[]' --set run.monitor.action=record)
case_2d=(scenes/dam_break_paper_5000.json --set fluid.0.spacing=0.004 --set 'run.time_step={"type":"cfl"}'
         --set run.t_end=0.004 --set output.interval=0.004)
case_3d=(scenes/dam_break_3d_box_obstacle.json --set fluid.0.spacing=0.025 --set run.t_end=0.006
         --set output.interval=0.006)
run_case() {  # NAME RANKS THREADS ARGS...
  local name="$1" ranks="$2" threads="$3"; shift 3
  local launcher=()
  [ "$ranks" -gt 1 ] && launcher=("${mpirun_cmd[@]}")
  local status=0
  "${launcher[@]}" "$build/sphlab" run "$@" "${common[@]}" --threads "$threads" --out "$out/$name" || status=$?
  if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then echo "run $name failed with exit code $status"; exit 1; fi
  echo "ran $name"
}
for layout in "1 1" "1 2" "2 1"; do
  read -r ranks threads <<< "$layout"
  run_case "2d_${ranks}x${threads}" "$ranks" "$threads" "${case_2d[@]}"
  run_case "3d_${ranks}x${threads}" "$ranks" "$threads" "${case_3d[@]}"
done
/usr/bin/python3 scripts/distributed_model.py "$out" docs/distributed.md
