#!/usr/bin/env python3
"""Hydrostatic-tank figures of a run folder (scenes/hydrostatic_tank.json).

usage: /usr/bin/python3 scripts/hydrostatic_metrics.py RESULTS_DIR...

Per run, from the first and last CSV snapshot and energy.csv: the pressure error of the
bottom particle row against rho0 g (H - y) (relative to rho0 g H), the RMS of the profile
error over 10 depth bins, the mean and largest particle drift, the largest kinetic energy,
and the number of particles outside the tank walls.
"""
import csv
import json
import math
import os
import sys


def rows(path):
    """Rows by column name without the unit ("t [s]" is "t")."""
    return [{k.split(" [")[0]: v for k, v in row.items()} for row in csv.DictReader(open(path))]


def metrics(folder):
    scene = json.load(open(os.path.join(folder, "scene.resolved.json")))
    frames = rows(os.path.join(folder, "particles", "frames.csv"))
    first = rows(os.path.join(folder, "particles", frames[0]["file"]))
    last = rows(os.path.join(folder, "particles", frames[-1]["file"]))
    rho0, g = scene["material"]["rho0"], -scene["material"]["gravity"][1]
    block = scene["fluid"][0]
    H, dx = block["max"][1] - block["min"][1], block["spacing"]
    scale = rho0 * g * H
    bottom = [r for r in last if float(r["y"]) < dx]
    bottom_error = sum(float(r["p"]) - rho0 * g * (H - float(r["y"])) for r in bottom) / len(bottom) / scale
    bins = [[] for _ in range(10)]
    for r in last:
        y = float(r["y"])
        if 0 <= y < H:
            bins[min(9, int(y / H * 10))].append(float(r["p"]) - rho0 * g * (H - y))
    profile_rms = math.sqrt(sum((sum(b) / len(b)) ** 2 for b in bins if b) / sum(1 for b in bins if b)) / scale
    drift = [math.hypot(float(a["x"]) - float(b["x"]), float(a["y"]) - float(b["y"])) for a, b in zip(first, last)]
    energy = rows(os.path.join(folder, "energy.csv"))
    lo, hi = scene["domain"]["min"], scene["domain"]["max"]
    outside = sum(1 for r in last if float(r["x"]) < lo[0] or float(r["x"]) > hi[0] or float(r["y"]) < lo[1])
    return {"run": os.path.basename(os.path.normpath(folder)), "t": float(frames[-1]["t"]),
            "bottom_pressure_error": bottom_error, "profile_rms_error": profile_rms,
            "mean_drift_over_dx": sum(drift) / len(drift) / dx, "max_drift_over_dx": max(drift) / dx,
            "max_kinetic_J": max(float(e["kinetic"]) for e in energy), "final_kinetic_J": float(energy[-1]["kinetic"]),
            "outside_walls": outside}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("| run | t | bottom p error / (rho0 g H) | profile RMS / (rho0 g H) | mean drift / dx | max drift / dx | "
          "max KE [J/m] | final KE [J/m] | outside walls |")
    print("|---|---|---|---|---|---|---|---|---|")
    for folder in sys.argv[1:]:
        m = metrics(folder)
        print("| %s | %.1f | %+.4f | %.4f | %.3f | %.3f | %.3g | %.3g | %d |" % (
            m["run"], m["t"], m["bottom_pressure_error"], m["profile_rms_error"], m["mean_drift_over_dx"],
            m["max_drift_over_dx"], m["max_kinetic_J"], m["final_kinetic_J"], m["outside_walls"]))


if __name__ == "__main__":
    if any(a in ("-h", "--help") for a in sys.argv[1:]):
        print(__doc__)
        sys.exit(0)
    main()
