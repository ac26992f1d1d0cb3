#!/usr/bin/python3
"""Shipped scenes run as shipped (observers, trackers, monitor, output), one thread, against
the benchmark's solver rate at the same fluid particle count (docs/benchmarks.md).

usage: /usr/bin/python3 scripts/observed_runs.py [--t-end 0.05] [--repeats 3] [--build build] [--markdown FILE]

Each scene runs to --t-end (its own dt); its rate is particle_steps_per_second of
run_summary.json (setup and output included). The bench column is `sphlab-bench case
--particles N --threads 1 --dimension D --variant V --steps S --reps 1`, S the scene's steps, so
that both time the flow early on (the bench times steps S + 2 to 2 S + 2 from rest, after as
many with the per-particle sweep; its default, about 4 million particle-steps, is 5000 steps at
800 particles: 0.5 s of a collapsing column, with a fifth fewer neighbours per particle): the
paper's scheme with no observers and
the scene's boundary treatment where the bench has it (V = solver for ghost walls,
solver_dynamic_particles, solver_modified_dynamic, solver_generalised_wall), in the bench's
tank (its own wall particles), and the bench's delta+ SPH composition for ghost-wall scenes
that shift their particles (V = solver_delta_plus). Other differences of scheme remain in the
ratio. Scene and bench runs alternate, --repeats times each; the table gives their medians and
the range of the ratios of each scene-bench pair of runs. The neighbours per fluid particle are
the scene's (the mean of run.log's counts at its start and end) and the bench's.
"""
import argparse
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--t-end", type=float, default=0.05)
parser.add_argument("--repeats", type=int, default=3)
parser.add_argument("--build", default="build")
parser.add_argument("--markdown")
args = parser.parse_args()

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sphlab = os.path.join(root, args.build, "sphlab")
bench = os.path.join(root, args.build, "sphlab-bench")
variants = {"ghost_mirror": "solver", "dynamic_particles": "solver_dynamic_particles",
            "modified_dynamic": "solver_modified_dynamic", "generalised_wall": "solver_generalised_wall"}
rows = []
with tempfile.TemporaryDirectory() as work:
    for scene in sorted(glob.glob(os.path.join(root, "scenes", "*.json"))):
        name = os.path.basename(scene)[:-5]
        runs, benches = [], []
        for repeat in range(args.repeats):
            out = os.path.join(work, f"{name}_{repeat}")
            run = subprocess.run([sphlab, "run", scene, "--out", out, "--threads", "1", "--no-progress",
                                  "--set", f"run.t_end={args.t_end}"], capture_output=True, text=True)
            summary_path = os.path.join(out, "run_summary.json")
            if run.returncode != 0 or not os.path.exists(summary_path):
                sys.exit(f"{name}: the run failed (exit {run.returncode}): {run.stderr[-500:]}")
            summary = json.load(open(summary_path))
            scene_json = json.load(open(os.path.join(out, "scene.resolved.json")))
            boundary = scene_json["models"]["boundary"]
            boundary = boundary["type"] if isinstance(boundary, dict) else boundary
            variant = variants.get(boundary, "solver")
            corrections = [c["type"] if isinstance(c, dict) else c for c in scene_json["models"].get("corrections", [])]
            if "particle_shifting" in corrections and boundary == "ghost_mirror":
                variant = "solver_delta_plus"
            n = int(summary["particle_steps"] / max(1, summary["steps"]))
            case = subprocess.run([bench, "case", "--particles", str(max(n, 100)), "--threads", "1", "--reps", "1",
                                   "--steps", str(summary["steps"]), "--dimension", str(scene_json["dimension"]),
                                   "--variant", variant], capture_output=True, text=True, check=True)
            solver = json.loads(case.stdout[case.stdout.rfind("{"):])
            runs.append(summary["particle_steps_per_second"])
            benches.append(solver["particle_steps_per_s"])
            log = open(os.path.join(out, "run.log")).read()
            counts = [float(m) for m in re.findall(r"neighbours per fluid particle: min \S+, mean ([0-9.]+)", log)]
            neighbours = (statistics.mean(counts) if counts else float("nan"), solver["neighbours_per_particle"])
        ratios = [r / b for r, b in zip(runs, benches)]
        rows.append((name, scene_json["dimension"], n, summary.get("wall_particles", 0), summary["steps"],
                     statistics.median(runs), variant, statistics.median(benches), solver["particles"],
                     min(ratios), max(ratios), neighbours))
        print(f"{name}: {statistics.median(runs) / 1e6:.3f} M/s, bench {variant} {statistics.median(benches) / 1e6:.3f}",
              file=sys.stderr)

lines = [f"| scene | D | fluid | wall particles | steps | run, M particle-steps/s | bench variant | bench at the same "
         f"count and steps (its N) | neighbours, run / bench | run / bench (median of {args.repeats}; range) |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for name, dim, n, walls, steps, rate, variant, solver, bench_n, low, high, (run_k, bench_k) in rows:
    lines.append(f"| {name} | {dim} | {n} | {walls} | {steps} | {rate / 1e6:.3f} | {variant} | {solver / 1e6:.3f} "
                 f"({bench_n}) | {run_k:.1f} / {bench_k:.1f} | {rate / solver:.2f} ({low:.2f}-{high:.2f}) |")
table = "\n".join(lines) + "\n"
print(table)
if args.markdown:
    open(args.markdown, "w").write(table)
