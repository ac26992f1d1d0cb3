#!/usr/bin/env python3
"""Plots of a dam-break run (paper Figs. 6-9 style) into its output folder.

usage: /usr/bin/python3 scripts/plot_dam_break.py RESULTS_DIR

Writes snapshots.png (particles coloured by pressure), surge_front.png (front and column
height against Martin & Moyce 1952 and Koshizuka & Oka 1996), mean_density.png, energy.png
and wall_force.png. Needs Debian's python3-matplotlib.
"""
import csv
import json
import math
import os
import sys

if __name__ == "__main__" and any(a in ("-h", "--help") for a in sys.argv[1:]):
    sys.exit(print(__doc__))  # before matplotlib, so help works without it

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "dambreak_2d")


def read_columns(lines):
    reader = csv.reader(lines)
    header = next(reader)
    data = {h: [] for h in header}
    for row in reader:
        for h, v in zip(header, row):
            try:
                data[h].append(float(v))
            except ValueError:
                data[h].append(v)
    return data


def savefig(fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def plot_snapshots(out, scene):
    frames_path = os.path.join(out, "particles", "frames.csv")
    if not os.path.exists(frames_path):
        return
    frames = read_columns(open(frames_path).readlines())
    wanted = [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 2.0]
    chosen = []
    for t in wanted:
        k = min(range(len(frames["t"])), key=lambda i: abs(frames["t"][i] - t))
        if abs(frames["t"][k] - t) < 0.03 and k not in chosen:
            chosen.append(k)
    if not chosen:
        return
    lo, hi = scene["domain"]["min"], scene["domain"]["max"]
    column = max(b["max"][1] - b["min"][1] for b in scene["fluid"])
    height = min(hi[1], 1.6 * column)
    p_max = 9.81 * scene["material"]["rho0"] * column / 1000.0  # hydrostatic, kPa
    cols = 3
    rows = (len(chosen) + cols - 1) // cols
    aspect = (hi[0] - lo[0]) / (height - lo[1])
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols + 1.2, 3.6 / aspect * rows + 0.4), squeeze=False)
    for ax, k in zip(axes.flat, chosen):
        p = read_columns(open(os.path.join(out, "particles", frames["file"][k])).readlines())
        sc = ax.scatter(p["x"], p["y"], c=[v / 1000.0 for v in p["p"]], s=1.5, cmap="jet", vmin=0, vmax=p_max)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], height)
        ax.set_aspect("equal")
        ax.set_title("t = %.2f s" % frames["t"][k])
    for ax in list(axes.flat)[len(chosen):]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes, shrink=0.8, label="pressure [kPa]")
    fig.savefig(os.path.join(out, "snapshots.png"), dpi=110)
    plt.close(fig)
    print("wrote", os.path.join(out, "snapshots.png"))


def read_reference(name):
    return read_columns([line for line in open(os.path.join(DATA, name)) if not line.startswith("#")])


def plot_front(out):
    path = os.path.join(out, "surge_front.csv")
    if not os.path.exists(path):
        return
    s = read_columns(open(path).readlines())
    mm = read_reference("martin_moyce_1952_front.csv")
    ko = read_reference("koshizuka_oka_1996_front.csv")
    mh = read_reference("martin_moyce_1952_height.csv")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.plot(s["T"], s["Z"], "-", label="sphlab")
    a.plot(mm["T"], mm["Z"], "o", mfc="none", label="Martin & Moyce 1952")
    a.plot(ko["T"], ko["Z"], "s", mfc="none", label="Koshizuka & Oka 1996")
    a.set_xlabel("T = t sqrt(2g/a)")
    a.set_ylabel("Z = front / a")
    a.set_xlim(0, 3.5)
    a.set_ylim(1, 4.2)
    a.legend()
    a.set_title("surge front")
    b.plot(s["tau"], s["eta"], "-", label="sphlab")
    b.plot(mh["tau"], mh["eta"], "o", mfc="none", label="Martin & Moyce 1952")
    b.set_xlabel("tau = t sqrt(g/a)")
    b.set_ylabel("eta = height / H")
    b.set_xlim(0, 3.5)
    b.legend()
    b.set_title("residual column height")
    savefig(fig, out, "surge_front.png")


def plot_series(out, name, columns, ylabel, png, scale=1.0):
    path = os.path.join(out, name)
    if not os.path.exists(path):
        return
    s = read_columns(open(path).readlines())
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for col, label in columns:
        ax.plot(s["t"], [v * scale for v in s[col]], label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    if len(columns) > 1:
        ax.legend()
    savefig(fig, out, png)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    scene = json.load(open(os.path.join(out, "scene.resolved.json")))
    plot_snapshots(out, scene)
    plot_front(out)
    plot_series(out, "mean_density.csv", [("mean_rho", "mean density")], "mean density [kg/m^3]", "mean_density.png")
    plot_series(out, "energy.csv", [("total", "total"), ("potential", "potential"), ("kinetic", "kinetic")],
                "energy [J/m]", "energy.png")
    plot_series(out, "wall_force_right.csv", [("force", "F = int P dl, right wall")], "force [kN/m]",
                "wall_force.png", 1e-3)


if __name__ == "__main__":
    main()
