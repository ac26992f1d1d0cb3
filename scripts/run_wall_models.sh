#!/usr/bin/env bash
# Runs the boundary models side by side (docs/wall-models.md) and prints the tables:
#   hydrostatic tank (scenes/hydrostatic_tank.json) to t = 10 s, and
#   the paper's 5000-particle dam break (scenes/dam_break_paper_5000.json) to t = 2 s,
# each with ghost_mirror (the paper's, and with the hydrostatic ghost pressure),
# repulsive_force, dynamic_particles, modified_dynamic and generalised_wall. About 6 minutes
# on 2 cores (20 on 1 thread, in an earlier stop's measurement).
# usage: bash scripts/run_wall_models.sh [RESULTS_DIR [MODEL...]]   (default results/wall_models, all)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
out="${1:-results/wall_models}"
mkdir -p "$out"
declare -A boundary=(
  [ghost_mirror]='{"type": "ghost_mirror"}'
  [ghost_hydrostatic]='{"type": "ghost_mirror", "pressure": "hydrostatic"}'
  [repulsive_force]='{"type": "repulsive_force"}'
  [dynamic_particles]='{"type": "dynamic_particles"}'
  [modified_dynamic]='{"type": "modified_dynamic"}'
  [modified_dynamic_delta]='{"type": "modified_dynamic"}'
  [generalised_wall]='{"type": "generalised_wall"}'
)
# mDBC is usually run with density diffusion (DualSPHysics); without it the tank at rest drifts
# into a growing pressure oscillation after about 6 s (docs/wall-models.md).
declare -A extra=([modified_dynamic_delta]='models.density_diffusion=[{"type": "delta_sph", "delta": 0.1, "form": "fourtakas"}]')
models=(ghost_mirror ghost_hydrostatic repulsive_force dynamic_particles modified_dynamic modified_dynamic_delta
        generalised_wall)
[ $# -ge 2 ] && models=("${@:2}")  # a subset: bash scripts/run_wall_models.sh DIR model...
run() {  # scene, folder, boundary, extra --set arguments...
  local scene=$1 folder=$2 selection=$3
  shift 3
  local status=0
  build/sphlab run "$scene" --out "$folder" --overwrite -q --set "models.boundary=$selection" "$@" || status=$?
  # 3: a stability criterion stopped the run; its results up to there still count.
  if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then exit "$status"; fi
}
for m in "${models[@]}"; do
  run scenes/hydrostatic_tank.json "$out/hydrostatic_$m" "${boundary[$m]}" --set "${extra[$m]:-run.t_end=10}" \
    --set 'models.observers=["energy", "boundary_force", {"type": "snapshots", "every": 1.0}]'
done
for m in "${models[@]}"; do
  run scenes/dam_break_paper_5000.json "$out/dam_break_$m" "${boundary[$m]}" --set "${extra[$m]:-run.t_end=2}" \
    --set 'models.observers=["mean_density", "energy", "surge_front", "boundary_force", {"type": "snapshots", "every": 0.05}]'
done
/usr/bin/python3 scripts/wall_model_metrics.py "$out"
