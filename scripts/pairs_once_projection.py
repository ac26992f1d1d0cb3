#!/usr/bin/env python3
"""What each pair evaluated once would give the solver, from a sphlab-bench CSV.

usage: /usr/bin/python3 scripts/pairs_once_projection.py [BENCH_CSV]   (default docs/benchmarks.csv)

For the "solver" and "solver_verlet" cases (one thread), prints a markdown table: ns per pair
of one composed rate evaluation (composed_eval_s) and of the bench's pairs-once evaluation of
the same rates (pairs_once_eval_s), each over the fluid particles times their neighbours, both
directions counted (the bench's own ns per pair times the pair-sweep phase instead), and the particle-steps per second of a step whose evaluations took the pairs-once
time instead: wall_per_step_s - e (composed_eval_s - pairs_once_eval_s), e = 2 evaluations
per step with improved Euler, 1 with Verlet (docs/benchmarks.md, "Each pair once").
"""
import csv
import sys

if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
    print(__doc__.strip())
    sys.exit(0)
path = sys.argv[1] if len(sys.argv) > 1 else "docs/benchmarks.csv"
print("| case | particles | ns per pair, composed / once | M particle-steps/s, now / with pairs once |")
print("|---|---|---|---|")
with open(path) as bench_csv:
    rows = list(csv.DictReader(bench_csv))
for row in rows:
    if row["variant"] not in ("solver", "solver_verlet") or not float(row.get("pairs_once_eval_s") or 0) > 0:
        continue
    n, neighbours = float(row["particles"]), float(row["neighbours_per_particle"])
    step, composed, once = (float(row[k]) for k in ("wall_per_step_s", "composed_eval_s", "pairs_once_eval_s"))
    evaluations = 2 if row["variant"] == "solver" else 1
    with_once = step - evaluations * (composed - once)
    print("| %sD %s | %d | %.2f / %.2f | %.2f / %.2f |" % (
        row["dimension"], row["variant"], n, 1e9 * composed / (n * neighbours), 1e9 * once / (n * neighbours),
        n / step / 1e6, n / with_once / 1e6))
