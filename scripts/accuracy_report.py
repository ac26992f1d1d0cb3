#!/usr/bin/python3
"""Convergence plot of the accuracy-treatments study and its comparison with PySPH.

Usage: accuracy_report.py STUDY_OUTPUT DOCS_STUDIES
Reads STUDY_OUTPUT/results.json (sphlab study) and STUDY_OUTPUT/pysph/*/results.npz with
wall_times.txt (scripts/run_accuracy_study.sh). Writes accuracy_treatments_convergence.png (L1
velocity error against particle count, one line per treatment) and accuracy_treatments_pysph.md
(the 2500-particle runs beside PySPH's, with both error definitions).
"""
import json
import os
import sys

if __name__ == "__main__" and any(a in ("-h", "--help") for a in sys.argv[1:]):
    sys.exit(print(__doc__))  # before matplotlib, so help works without it

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 3 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 else 2)
    study, docs = sys.argv[1], sys.argv[2]
    runs = json.load(open(os.path.join(study, "results.json")))["runs"]
    by_treatment = {}
    for run in runs:
        treatment, particles = run["labels"]
        by_treatment.setdefault(treatment, []).append((int(particles), run["metrics"]))
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for treatment, rows in by_treatment.items():
        rows.sort()
        n = [r[0] for r in rows]
        ax.loglog(n, [r[1]["taylor_green_l1"] for r in rows], "o-", label=treatment)
    ax.set_xlabel("particles")
    ax.set_ylabel("L1 velocity error at t = 0.5 s")
    ax.set_title("Taylor-Green, Re 100: error against resolution")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "accuracy_treatments_convergence.png"), dpi=120)

    walls = {}
    wall_file = os.path.join(study, "pysph", "wall_times.txt")
    if os.path.exists(wall_file):
        for line in open(wall_file):
            name, seconds = line.split()
            walls[name] = float(seconds)
    lines = ["| code | treatment (50 x 50, t = 0.5 s) | L1 speed error (PySPH's l1) | L1 velocity error | "
             "kinetic energy decay rate error | wall time [s] |",
             "|---|---|---|---|---|---|"]
    for treatment, rows in by_treatment.items():
        for particles, m in rows:
            if particles != 2500:
                continue
            lines.append(f"| sphlab | {treatment} | {m['taylor_green_l1_speed']:.4f} | {m['taylor_green_l1']:.4f} | "
                         f"{100 * m['taylor_green_energy_decay_error']:+.2f} % | {m['wall_time']:.1f} |")
    exact_rate = 16 * np.pi ** 2 / 100
    for name in ("wcsph", "tvf", "wcsph_kgc_shift"):
        path = os.path.join(study, "pysph", name, "results.npz")
        if not os.path.exists(path):
            continue
        d = np.load(path)
        t, ke = d["t"], d["ke"]
        keep = (t > 0) & (ke > 0)
        rate = -np.polyfit(t[keep], np.log(ke[keep]), 1)[0]
        lines.append(f"| PySPH | {name} | {d['l1'][-1]:.4f} | - | {100 * (rate / exact_rate - 1):+.2f} % | "
                     f"{walls.get(name, float('nan')):.1f} |")
    with open(os.path.join(docs, "accuracy_treatments_pysph.md"), "w") as f:
        f.write("# Taylor-Green, Re 100, 50 x 50: sphlab's treatments beside PySPH's taylor_green example\n\n"
                "Written by scripts/accuracy_report.py from scripts/run_accuracy_study.sh. PySPH's `l1` is the "
                "L1 error of the speed |u|; sphlab's `taylor_green_l1` is that of the velocity vector (stricter). "
                "Both ran one at a time on this machine; sphlab with 2 threads (the study's jobs 1), PySPH with one (no --openmp) and its start-up included in its wall time.\n\n")
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
