#!/usr/bin/env bash
# Every figure and table in docs/, from the current build, each by the script that owns it;
# docs/generated.md records which command made what, at which commit, when and how long it took.
#   --full   (hours; run on a quiet machine, one job at a time): regenerates docs/plugins.md,
#            docs/paper-solver/ (scripts/paper_solver_runs.sh), docs/studies/ (every study in
#            studies/ but the validation ones, and scripts/run_accuracy_study.sh), docs/validation/
#            (scripts/run_validation.sh) and docs/benchmarks.csv + docs/benchmarks-table.md
#            (sphlab-bench). The prose quoting them is then checked by hand against the diff.
#   --quick  (about 3 minutes; CI runs it): docs/plugins.md against the registry, and the
#            paper-solver runs to t = 0.6 s with their divergence and particle-loss times
#            checked against docs/paper-solver/runs.json, plus the main job's plot script on
#            one of them. Writes nothing into docs/. Exit 1 if a doc no longer holds.
# Usage: bash scripts/reproduce_docs.sh --quick|--full [BUILD_DIR]   (default build)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
cd "$(dirname "$0")/.."
mode="${1:-}"
build="${2:-build}"
if [ "$mode" != "--quick" ] && [ "$mode" != "--full" ]; then
  echo "usage: bash scripts/reproduce_docs.sh --quick|--full [BUILD_DIR]"; exit 2
fi
[ "$build" != build ] || bash scripts/setup.sh python3-matplotlib  # the plot scripts need it
commit="$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . ':!docs' || echo -dirty)"

if [ "$mode" = "--quick" ]; then
  fresh=$(mktemp); trap 'rm -f "$fresh"' EXIT
  "$build/sphlab" plugins --markdown > "$fresh"
  if ! cmp -s "$fresh" docs/plugins.md; then
    echo "docs/plugins.md is stale: regenerate it with $build/sphlab plugins --markdown > docs/plugins.md"; exit 1
  fi
  bash scripts/paper_solver_runs.sh --quick "$build"
  echo "docs: quick check passed at $commit"
  exit 0
fi

log=docs/generated.md
{
  echo "# How docs/ was generated"
  echo
  echo "Written by \`bash scripts/reproduce_docs.sh --full\`; each row is one generator, run on the build of"
  echo "the commit given (\"-dirty\": with uncommitted changes outside docs/)."
  echo
  echo "| files | command | commit | date | wall time |"
  echo "|---|---|---|---|---|"
} > "$log"
step() {  # FILES COMMAND...
  local files="$1"; shift
  local start; start=$(date +%s)
  echo "== $*"
  "$@"
  echo "| $files | \`$*\` | $commit | $(date -u +%Y-%m-%d) | $(( $(date +%s) - start )) s |" >> "$log"
}
study() {  # NAME: a study's tables and plots copied into docs/studies/
  local name="$1" out="results/studies/$1"
  local status=0
  "$build/sphlab" study "studies/$name.json" --out "$out" || status=$?
  [ "$status" -eq 0 ] || [ "$status" -eq 5 ] || return "$status"  # 5: some runs failed, they are in the table
  cp "$out/results.md" "docs/studies/$name.md"
  cp "$out/results.csv" "docs/studies/$name.csv"
  cp "$out/pareto.png" "docs/studies/${name}_pareto.png"
  for plot in time_series convergence; do
    [ ! -f "$out/$plot.png" ] || cp "$out/$plot.png" "docs/studies/${name}_$plot.png"
  done
}
plugins_md() { "$build/sphlab" plugins --markdown > docs/plugins.md; }
step docs/plugins.md plugins_md
step docs/paper-solver/ bash scripts/paper_solver_runs.sh "$build"
for name in viscosity_treatments speed_vs_error taylor_green wall_models_treatments; do
  step "docs/studies/$name.*" study "$name"
done
step "docs/studies/accuracy_treatments*" bash scripts/run_accuracy_study.sh "$build"
step docs/validation/ bash scripts/run_validation.sh "$build"
step "docs/benchmarks.csv, docs/benchmarks-table.md" \
  "$build/sphlab-bench" --csv docs/benchmarks.csv --markdown docs/benchmarks-table.md
echo "docs regenerated at $commit; see $log and git diff docs/"
