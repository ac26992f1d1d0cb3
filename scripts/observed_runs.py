#!/usr/bin/python3
"""Shipped scenes run as shipped (observers, trackers, monitor, output), one thread, against
the benchmark's solver rate at the same fluid particle count (docs/benchmarks.md).

usage: /usr/bin/python3 scripts/observed_runs.py [--t-end 0.05] [--build build] [--markdown FILE]

Each scene runs to --t-end (its own dt); its rate is particle_steps_per_second of
run_summary.json (setup and output included). The bench column is `sphlab-bench case
--particles N --threads 1 --variant solver`: the paper's ghost-wall scheme with no observers, so
for a scene with another scheme (wall particles, 3D) the two differ by that scheme's cost too.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--t-end", type=float, default=0.05)
parser.add_argument("--build", default="build")
parser.add_argument("--markdown")
args = parser.parse_args()

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sphlab = os.path.join(root, args.build, "sphlab")
bench = os.path.join(root, args.build, "sphlab-bench")
rows = []
with tempfile.TemporaryDirectory() as work:
    for scene in sorted(glob.glob(os.path.join(root, "scenes", "*.json"))):
        name = os.path.basename(scene)[:-5]
        out = os.path.join(work, name)
        run = subprocess.run([sphlab, "run", scene, "--out", out, "--threads", "1", "--no-progress",
                              "--set", f"run.t_end={args.t_end}"], capture_output=True, text=True)
        summary_path = os.path.join(out, "run_summary.json")
        if not os.path.exists(summary_path):
            sys.exit(f"{name}: no run_summary.json (exit {run.returncode}): {run.stderr[-500:]}")
        summary = json.load(open(summary_path))
        scene_json = json.load(open(os.path.join(out, "scene.resolved.json")))
        n = int(summary["particle_steps"] / max(1, summary["steps"]))
        case = subprocess.run([bench, "case", "--particles", str(max(n, 100)), "--threads", "1", "--reps", "1",
                               "--dimension", str(scene_json["dimension"])], capture_output=True, text=True, check=True)
        solver = json.loads(case.stdout[case.stdout.rfind("{"):])
        rows.append((name, scene_json["dimension"], n, summary.get("wall_particles", 0), summary["steps"],
                     summary["particle_steps_per_second"], solver["particle_steps_per_s"], solver["particles"]))
        print(f"{name}: {summary['particle_steps_per_second'] / 1e6:.3f} M/s, bench {solver['particle_steps_per_s'] / 1e6:.3f}",
              file=sys.stderr)

lines = ["| scene | D | fluid | wall particles | steps | run, M particle-steps/s | bench solver at the same count "
         "(its N) | run / bench |", "|---|---|---|---|---|---|---|---|"]
for name, dim, n, walls, steps, rate, solver, bench_n in rows:
    lines.append(f"| {name} | {dim} | {n} | {walls} | {steps} | {rate / 1e6:.3f} | {solver / 1e6:.3f} ({bench_n}) | "
                 f"{rate / solver:.2f} |")
table = "\n".join(lines) + "\n"
print(table)
if args.markdown:
    open(args.markdown, "w").write(table)
