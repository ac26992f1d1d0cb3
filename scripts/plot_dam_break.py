#!/usr/bin/env python3
"""Plots of a dam-break run (paper Figs. 6-9 style) into its output folder.

usage: /usr/bin/python3 scripts/plot_dam_break.py RESULTS_DIR

Writes snapshots.png (particles coloured by pressure at six times spread over the run),
surge_front.png (front and column
height against Martin & Moyce 1952 and Koshizuka & Oka 1996), mean_density.png, energy.png
and wall_force.png (raw, and a 20 ms centred moving average). Needs Debian's python3-matplotlib.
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

from dam_break_metrics import height_errors  # noqa: E402  (same folder)

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "dambreak_2d")


def read_columns(lines):
    reader = csv.reader(lines)
    header = [h.split(" [")[0] for h in next(reader)]  # "t [s]" is column "t"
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


def plot_snapshots(out, scene, panels=6):
    """Particles coloured by pressure at `panels` times spread over the run's frames. The axes
    hold every particle (the run-up jet too); the colour scale spans the 1-99 % range of the
    pressures shown, values beyond it are drawn at its ends."""
    frames_path = os.path.join(out, "particles", "frames.csv")
    if not os.path.exists(frames_path):
        return
    frames = read_columns(open(frames_path).readlines())
    count = len(frames["t"])
    if count == 0:
        return
    chosen = sorted({round(k * (count - 1) / max(1, panels - 1)) for k in range(panels)})
    snapshots = [read_columns(open(os.path.join(out, "particles", frames["file"][k])).readlines()) for k in chosen]
    pressures = sorted(v / 1000.0 for p in snapshots for v in p["p"])
    p_lo, p_hi = pressures[int(0.01 * (len(pressures) - 1))], pressures[int(0.99 * (len(pressures) - 1))]
    lo, hi = scene["domain"]["min"], scene["domain"]["max"]
    x_lo = min([lo[0]] + [min(p["x"]) for p in snapshots])
    x_hi = max([hi[0]] + [max(p["x"]) for p in snapshots])
    y_lo = min([lo[1]] + [min(p["y"]) for p in snapshots])
    y_hi = max(max(p["y"]) for p in snapshots) * 1.05
    cols = 3
    rows = (len(chosen) + cols - 1) // cols
    aspect = (x_hi - x_lo) / (y_hi - y_lo)
    fig, axes = plt.subplots(rows, cols, figsize=(3.8 * cols + 1.4, 3.8 / aspect * rows + 0.8), squeeze=False)
    for ax, k, p in zip(axes.flat, chosen, snapshots):
        sc = ax.scatter(p["x"], p["y"], c=[v / 1000.0 for v in p["p"]], s=1.5, cmap="viridis", vmin=p_lo, vmax=p_hi)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        ax.set_aspect("equal")
        ax.set_title("t = %.2f s" % frames["t"][k], fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    for ax in list(axes.flat)[len(chosen):]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes, shrink=0.8, label="pressure [kPa] (1-99 %% range: %.1f to %.1f)" % (p_lo, p_hi))
    fig.savefig(os.path.join(out, "snapshots.png"), dpi=110)
    plt.close(fig)
    print("wrote", os.path.join(out, "snapshots.png"))


def moving_average(t, values, window):
    """Centred moving average over `window` seconds (the samples need not be uniform)."""
    out, lo, hi, total = [], 0, 0, 0.0
    for k, tk in enumerate(t):
        while hi < len(t) and t[hi] <= tk + window / 2:
            total += values[hi]
            hi += 1
        while t[lo] < tk - window / 2:
            total -= values[lo]
            lo += 1
        out.append(total / (hi - lo))
    return out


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
    offset = height_errors(s, mh)
    b.set_title("residual column height; sphlab - M&M: mean %+.3f, RMS %.3f" % (offset["mean"], offset["rms"]),
                fontsize=9)
    savefig(fig, out, "surge_front.png")


def plot_series(out, name, columns, ylabel, png, scale=1.0, filter_window=None):
    """Columns of a CSV series against t. With filter_window (s) each is drawn raw (thin) and
    filtered by a centred moving average over that window (bold)."""
    path = os.path.join(out, name)
    if not os.path.exists(path):
        return
    s = read_columns(open(path).readlines())
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for col, label in columns:
        values = [v * scale for v in s[col]]
        if filter_window:
            raw, = ax.plot(s["t"], values, lw=0.5, alpha=0.5, label=label + ", raw")
            ax.plot(s["t"], moving_average(s["t"], values, filter_window), lw=1.8, color=raw.get_color(),
                    label="%s, moving average over %g ms" % (label, 1e3 * filter_window))
        else:
            ax.plot(s["t"], values, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if len(columns) > 1 or filter_window:
        ax.legend(fontsize=9)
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
                "wall_force.png", 1e-3, filter_window=0.02)


if __name__ == "__main__":
    main()
