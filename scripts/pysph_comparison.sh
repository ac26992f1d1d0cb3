#!/bin/bash
# sphlab against PySPH (Debian python3-pysph) on the 2D dam break at the same fluid particle
# count, one thread each, in one run of this script (docs/benchmarks.md).
#
# usage: bash scripts/pysph_comparison.sh [TF]      # TF: PySPH simulated time, default 0.1 s
#
# PySPH: its example dam_break_2d.py (WCSPH, Wendland quintic, h = 1.3 dx, Tait, Monaghan
# alpha 0.1, PEC integrator: one rate evaluation per step) at dx = 0.02 (5151 fluid, 2452
# boundary particles), fixed dt = 0.125 h / c0, serial (no --openmp), output off; its own
# "Run took" time (Cython compilation and setup excluded). sphlab: sphlab-bench case at the
# same fluid count, the paper's scheme with improved Euler (two evaluations per step) and with
# Verlet (one). Particle-steps count fluid particles only.
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
root=$(cd "$(dirname "$0")/.." && pwd)
tf=${1:-0.1}
bench="$root/build/sphlab-bench"
[ -x "$bench" ] || { echo "build first: bash scripts/setup.sh" >&2; exit 2; }
if ! /usr/bin/python3 -c "import pysph" 2>/dev/null; then
  echo "installing python3-pysph" >&2
  apt-get install -y python3-pysph >/dev/null
fi
example=$(/usr/bin/python3 -c "import pysph, os; print(os.path.join(os.path.dirname(pysph.__file__), 'examples', 'dam_break_2d.py'))")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A first short run compiles PySPH's kernels (cached in ~/.pysph); the timed run follows.
OMP_NUM_THREADS=1 /usr/bin/python3 "$example" --dx 0.02 --tf 0.001 --no-adaptive-timestep --disable-output \
  -d "$work/warm" >/dev/null 2>&1
OMP_NUM_THREADS=1 /usr/bin/python3 "$example" --dx 0.02 --tf "$tf" --no-adaptive-timestep --disable-output \
  -d "$work/run" >"$work/pysph.log" 2>&1
fluid=$(awk '/fluid:/ {print $2; exit}' "$work/pysph.log")
seconds=$(awk '/Run took:/ {print $3; exit}' "$work/pysph.log")
/usr/bin/python3 - "$bench" "$fluid" "$seconds" "$tf" <<'PY'
import json, math, subprocess, sys
bench, fluid, seconds, tf = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
dx = 0.02
h, c0 = 1.3 * dx, 10 * math.sqrt(2 * 9.81 * 2.0)
steps = math.ceil(tf / (0.125 * h / c0) - 1e-9)
pysph = fluid * steps / seconds
def case(variant):
    out = subprocess.run([bench, "case", "--particles", str(fluid), "--threads", "1", "--variant", variant],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out[out.rfind("{"):])
euler, verlet = case("solver"), case("solver_verlet")
print(f"| code | scheme | rate evaluations per step | fluid particles | M particle-steps/s | sphlab / PySPH |")
print(f"|---|---|---|---|---|---|")
print(f"| PySPH | WCSPH dam_break_2d, Wendland quintic, PEC | 1 | {fluid} | {pysph / 1e6:.3f} | 1 |")
for name, r, k in (("improved Euler", euler, 2), ("Verlet", verlet, 1)):
    rate = r["particle_steps_per_s"]
    print(f"| sphlab | paper scheme, cubic spline, {name} | {k} | {r['particles']} | {rate / 1e6:.3f} | {rate / pysph:.2f} |")
print(f"\nPySPH: {steps} steps of {0.125 * h / c0:.3g} s in {seconds:.2f} s.")
PY
