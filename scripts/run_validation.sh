#!/usr/bin/env bash
# Validation against experiments, each a sphlab study compared with the experiment by
# scripts/validation_report.py into docs/validation/ (figures and tables, quoted in
# docs/validation.md): the Lobovsky et al. (2014) dam break, H = 300 mm
# (studies/validation_lobovsky.json: wall models and treatments x two resolutions), and SPHERIC
# benchmark 2, the 3D dam break with a box (studies/validation_spheric2.json), and the 2D dam
# break against Martin & Moyce (studies/validation_martin_moyce.json). Run on a quiet
# machine; the wall times are in the tables.
# Usage: scripts/run_validation.sh [BUILD_DIR]   (default build)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
root=$(cd "$(dirname "$0")/.." && pwd)
build="${1:-$root/build}"
out="$root/results/validation/lobovsky"
"$build/sphlab" study "$root/studies/validation_lobovsky.json" --out "$out"
/usr/bin/python3 "$root/scripts/validation_report.py" lobovsky "$out" "$root/docs/validation"
spheric="$root/results/validation/spheric2"
"$build/sphlab" study "$root/studies/validation_spheric2.json" --out "$spheric"
/usr/bin/python3 "$root/scripts/validation_report.py" spheric2 "$spheric" "$root/docs/validation"
front="$root/results/validation/martin_moyce"
"$build/sphlab" study "$root/studies/validation_martin_moyce.json" --out "$front"
/usr/bin/python3 "$root/scripts/validation_report.py" martin_moyce "$front" "$root/docs/validation"
