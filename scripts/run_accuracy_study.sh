#!/usr/bin/env bash
# The accuracy-treatments study (studies/accuracy_treatments.json: Taylor-Green, Re 100,
# treatments x resolution) and PySPH's taylor_green example beside it (Debian python3-pysph,
# 50 x 50, t = 0.5 s: WCSPH, TVF, WCSPH with kernel gradient correction and shifting). Writes
# docs/studies/accuracy_treatments.{md,csv,_pareto.png,_time_series.png,_convergence.png} and
# docs/studies/accuracy_treatments_pysph.md; then the same treatments on the dam break and
# start-up Poiseuille (studies/accuracy_treatments_{dam_break,poiseuille}.json) into
# docs/studies/accuracy_treatments_{dam_break,poiseuille}.*. Run on a quiet machine; about 12
# minutes on 2 cores.
# Usage: scripts/run_accuracy_study.sh [BUILD_DIR]   (default build)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
root=$(cd "$(dirname "$0")/.." && pwd)
build="${1:-$root/build}"
out="$root/results/studies/accuracy_treatments"
if ! /usr/bin/python3 -c "import pysph" 2>/dev/null; then apt-get install -y python3-pysph >/dev/null; fi
"$build/sphlab" study "$root/studies/accuracy_treatments.json" --out "$out"
pysph="$out/pysph"
rm -rf "$pysph" && mkdir -p "$pysph"
for config in "wcsph|--scheme wcsph" "tvf|--scheme tvf" \
              "wcsph_kgc_shift|--scheme wcsph --kernel-correction gradient --shift-freq 1"; do
  name=${config%%|*}
  read -r -a options <<< "${config#*|}"
  start=$EPOCHREALTIME
  (cd "$pysph" && /usr/bin/python3 -m pysph.examples.taylor_green "${options[@]}" --nx 50 --re 100 --tf 0.5 \
     -d "$name" > "$name.log" 2>&1)
  awk -v name="$name" -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { print name, b - a }' >> "$pysph/wall_times.txt"
done
cp "$out/results.md" "$root/docs/studies/accuracy_treatments.md"
cp "$out/results.csv" "$root/docs/studies/accuracy_treatments.csv"
cp "$out/pareto.png" "$root/docs/studies/accuracy_treatments_pareto.png"
cp "$out/time_series.png" "$root/docs/studies/accuracy_treatments_time_series.png"
/usr/bin/python3 "$root/scripts/accuracy_report.py" "$out" "$root/docs/studies"
for case in dam_break poiseuille; do
  folder="$root/results/studies/accuracy_treatments_$case"
  "$build/sphlab" study "$root/studies/accuracy_treatments_$case.json" --out "$folder"
  for f in results.md:.md results.csv:.csv pareto.png:_pareto.png time_series.png:_time_series.png; do
    cp "$folder/${f%%:*}" "$root/docs/studies/accuracy_treatments_$case${f#*:}"
  done
done
