#!/usr/bin/env python3
"""Plots of a finished `sphlab study` (called by it; also by hand).

usage: /usr/bin/python3 scripts/plot_study.py STUDY_OUTPUT_DIR

Writes pareto.png (each error metric the runs have against their cost in CPU seconds, one line per value of
the first axis through the other axes, the Pareto front of all runs dashed), convergence.png
(the errors against the particle count, where it varies) and time_series.png (the runs overlaid:
surge front with the experiment, wall force, energy, mean density; or the analytical cases'
errors), from results.json and each run's CSV files.
"""
import json
import math
import os
import sys

if __name__ == "__main__" and any(a in ("-h", "--help") for a in sys.argv[1:]):
    sys.exit(print(__doc__))  # before matplotlib, so help works without it

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from dam_break_metrics import columns as read_columns  # same folder
from plot_dam_break import moving_average

ERRORS = [("front_rms", "surge-front RMS error vs experiment (Z)"),
          ("front_rms_shifted", "same, at the best time shift"),
          ("front_vs_reference_rms", "surge-front RMS difference vs the fine reference run"),
          ("taylor_green_l1", "Taylor-Green L1 velocity error"),
          ("poiseuille_l1", "Poiseuille L1 velocity error")]


def columns(path):
    """The CSV's columns by name, or None when the run did not write the file."""
    return read_columns(path) if os.path.exists(path) else None


def stopped(run):
    """Whether the run stopped early or recorded stability breaches (lost fluid, density or
    speed out of band): its error is not a result."""
    verdict = run["metrics"].get("verdict")
    return run["metrics"].get("stopped_by") is not None or (verdict is not None and verdict != "completed")


def cost(run):
    """CPU seconds of the run, all threads (wall time on older runs that did not record it)."""
    return run["metrics"].get("cpu_time") or run["metrics"].get("wall_time")


def pareto(ax, runs, error_key, error_label):
    """Error against cost (CPU seconds), one line per value of the first axis; the Pareto front
    dashed. Runs that stopped early or breached are drawn hollow and never enter the front."""
    groups = {}
    for r in runs:
        groups.setdefault(r["labels"][0], []).append(r)
    points = []
    for label, group in groups.items():
        rows = sorted((cost(r), r["metrics"][error_key], stopped(r)) for r in group
                      if r["metrics"].get(error_key) and cost(r))  # the reference's own 0 left out
        if not rows:
            continue
        line, = ax.plot([p[0] for p in rows], [p[1] for p in rows], "-", label=label)
        for x, y, early in rows:
            ax.plot(x, y, "o", color=line.get_color(), markerfacecolor="none" if early else line.get_color())
        points += [(x, y) for x, y, early in rows if not early]
    if any(stopped(r) for r in runs):
        ax.plot([], [], "o", color="gray", markerfacecolor="none", label="stopped or breached (not a result)")
    front, best = [], math.inf
    for x, y in sorted(points):
        if y < best:
            front.append((x, y))
            best = y
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
    ax.set_xscale("log")
    ax.set_xlabel("cost: CPU time, all threads [s]")
    ax.set_ylabel(error_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def convergence(ax, runs, error_key, error_label):
    """Error against fluid particle count (log-log), one line per value of the first axis; runs
    that stopped or breached hollow."""
    groups = {}
    for r in runs:
        groups.setdefault(r["labels"][0], []).append(r)
    for label, group in groups.items():
        rows = sorted((r["metrics"]["fluid_particles"], r["metrics"][error_key], stopped(r)) for r in group
                      if r["metrics"].get(error_key) and r["metrics"].get("fluid_particles"))
        if len(rows) < 2:
            continue
        line, = ax.plot([p[0] for p in rows], [p[1] for p in rows], "-", label=label)
        for x, y, early in rows:
            ax.plot(x, y, "o", color=line.get_color(), markerfacecolor="none" if early else line.get_color())
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("fluid particles")
    ax.set_ylabel(error_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)


def main(out):
    results = json.load(open(os.path.join(out, "results.json")))
    runs = results["runs"]
    keys = [(k, l) for k, l in ERRORS if any(r["metrics"].get(k) is not None for r in runs)]
    if keys:
        fig, axes = plt.subplots(1, len(keys), figsize=(6.5 * len(keys), 5), squeeze=False)
        for ax, (error_key, error_label) in zip(axes[0], keys):
            pareto(ax, runs, error_key, error_label)
        fig.suptitle(results["study"])
        fig.tight_layout()
        fig.savefig(os.path.join(out, "pareto.png"), dpi=120)
        plt.close(fig)
    # Convergence: where the particle count varies within a treatment.
    varying = [(k, l) for k, l in keys
               if any(len({r["metrics"].get("fluid_particles") for r in runs if r["labels"][0] == g
                           and r["metrics"].get(k)}) > 1 for g in {r["labels"][0] for r in runs})]
    if varying:
        fig, axes = plt.subplots(1, len(varying), figsize=(6.5 * len(varying), 5), squeeze=False)
        for ax, (error_key, error_label) in zip(axes[0], varying):
            convergence(ax, runs, error_key, error_label)
        fig.suptitle(results["study"] + ": convergence with resolution")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "convergence.png"), dpi=120)
        plt.close(fig)

    panels = [("surge_front.csv", "T", "Z", "surge front", "T = t sqrt(2g/a)", "Z = x / a"),
              ("wall_force_right.csv", "t", "force", "right-wall force, 20 ms moving average", "t [s]",
               "force [N/m]"),
              ("energy.csv", "t", "total", "total energy", "t [s]", "E / E0"),
              ("mean_density.csv", "t", "relative_deviation", "mean density", "t [s]", "mean rho / rho0 - 1"),
              ("taylor_green.csv", "t", "max_speed", "Taylor-Green max |u| (dashed: exact)", "t [s]",
               "max |u| [m/s]"),
              ("poiseuille.csv", "t", "max_ux", "Poiseuille max u_x (dashed: exact centre line)", "t [s]",
               "max u_x [m/s]")]
    present = [p for p in panels if any(os.path.exists(os.path.join(out, r["folder"], p[0])) for r in runs)]
    if not present:
        return
    # Distinct colours for up to 20 runs, then line styles on top; stopped or breached runs dotted.
    palette = plt.cm.tab10.colors if len(runs) <= 10 else plt.cm.tab20.colors
    styles = ["-", "--", "-.", ":"]
    fig, axes = plt.subplots(len(present), 1, figsize=(11, 3.2 * len(present)), squeeze=False)
    for ax, (name, x, y, title, xlabel, ylabel) in zip(axes[:, 0], present):
        for k, r in enumerate(runs):
            data = columns(os.path.join(out, r["folder"], name))
            if not data:
                continue
            values = data[y]
            if name == "energy.csv" and values and values[0] != 0:
                values = [v / values[0] for v in values]
            if name == "wall_force_right.csv":
                values = moving_average(data[x], values, 0.02)
            style = ":" if stopped(r) else styles[(k // len(palette)) % len(styles)]
            label = " / ".join(r["labels"]) + (" (stopped or breached)" if stopped(r) else "")
            line, = ax.plot(data[x], values, style, lw=1.2, color=palette[k % len(palette)], label=label)
            if name == "taylor_green.csv":
                ax.plot(data[x], data["exact_max_speed"], "--", lw=0.8, color=line.get_color())
            if name == "poiseuille.csv":
                ax.plot(data[x], data["exact_centre_ux"], "--", lw=0.8, color=line.get_color())
        if name == "surge_front.csv" and results.get("experiment"):
            exp = columns(results["experiment"])
            if exp:
                ax.plot(exp["T"], exp["Z"], "ks", ms=4, label="experiment")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "time_series.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
