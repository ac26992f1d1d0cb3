#!/usr/bin/env python3
"""Each pair evaluated once: the solver's two sweeps and the hand-written bound, from a sphlab-bench CSV.

usage: /usr/bin/python3 scripts/pairs_once_projection.py [BENCH_CSV]   (default docs/benchmarks.csv)

For the one-thread cases that run each pair once (pairs_once), prints a markdown table: ns per
pair of one composed rate evaluation with the per-particle sweep (composed_eval_s), with each
pair once (composed_once_eval_s) and of the bench's hand-written pairs-once evaluation of the
same rates (pairs_once_eval_s), each over the fluid particles times their neighbours (both
directions counted, as the bench's ns per pair); the solver's particle-steps per second with
the per-particle sweep and with each pair once (both measured, alternated in one case run),
and projected for a step whose evaluations took the hand-written time: wall_per_step_s - e
(composed_once_eval_s - pairs_once_eval_s), e = 2 evaluations per step with improved Euler, 1
with Verlet (docs/benchmarks.md, "Each pair once").
"""
import csv
import sys

if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
    print(__doc__.strip())
    sys.exit(0)
path = sys.argv[1] if len(sys.argv) > 1 else "docs/benchmarks.csv"
print("| case | particles | ns per pair: composed per particle / composed once / hand-written once | "
      "M particle-steps/s: per-particle sweep / each pair once / with the hand-written evaluation |")
print("|---|---|---|---|")
with open(path) as bench_csv:
    rows = list(csv.DictReader(bench_csv))
for row in rows:
    if row.get("pairs_once") != "true" or not float(row.get("composed_once_eval_s") or 0) > 0:
        continue
    if not float(row.get("pairs_once_eval_s") or 0) > 0:
        continue
    n, neighbours = float(row["particles"]), float(row["neighbours_per_particle"])
    step, per_particle, composed_once, hand = (
        float(row[k]) for k in ("wall_per_step_s", "composed_eval_s", "composed_once_eval_s", "pairs_once_eval_s"))
    evaluations = 1 if "verlet" in row["variant"] else 2
    with_hand = step - evaluations * (composed_once - hand)
    ns = lambda seconds: 1e9 * seconds / (n * neighbours)
    print("| %sD %s | %d | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f |" % (
        row["dimension"], row["variant"], n, ns(per_particle), ns(composed_once), ns(hand),
        float(row["per_particle_sweep_steps_per_s"]) / 1e6, n / step / 1e6, n / with_hand / 1e6))
