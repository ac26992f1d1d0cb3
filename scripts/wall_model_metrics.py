#!/usr/bin/env python3
"""Tables of scripts/run_wall_models.sh's runs (docs/wall-models.md).

usage: /usr/bin/python3 scripts/wall_model_metrics.py RESULTS_DIR

Hydrostatic tank, per boundary model, at the last snapshot (t = 10 s): the bottom row's mean
pressure against rho0 g (H - y) (relative to rho0 g H), the pressure noise (RMS over all
particles of p - rho0 g (H - y), relative to rho0 g H), the vertical boundary force against the
fluid's weight, the largest particle drift (matched by id) and the fluid removed after leaving
the tank.

Dam break, per boundary model: fluid outside the tank in any snapshot (beyond a wall face;
the largest count over the frames), fluid removed (run_summary.json), mean-density variation,
final energy over the initial, the surge front against Martin & Moyce at T = 1 and 2, and the
largest horizontal boundary force (the impact on the right wall) per metre of depth.
"""
import csv
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from dam_break_metrics import columns, interpolate  # noqa: E402

MODELS = ["ghost_mirror", "ghost_hydrostatic", "repulsive_force", "dynamic_particles", "modified_dynamic",
          "modified_dynamic_delta", "generalised_wall"]


def rows(path):
    """Rows by column name without the unit ("t [s]" is "t")."""
    return [{k.split(" [")[0]: v for k, v in row.items()} for row in csv.DictReader(open(path))]


def frames(folder):
    listing = rows(os.path.join(folder, "particles", "frames.csv"))
    return [(float(f["t"]), rows(os.path.join(folder, "particles", f["file"]))) for f in listing]


def outside_tank(particles, scene):
    lo, hi = scene["domain"]["min"], scene["domain"]["max"]
    walls = scene["domain"]["walls"]
    count = 0
    for r in particles:
        x, y = float(r["x"]), float(r["y"])
        count += ("left" in walls and x < lo[0]) or ("right" in walls and x > hi[0]) or ("bottom" in walls and y < lo[1])
    return count


def hydrostatic(folder):
    scene = json.load(open(os.path.join(folder, "scene.resolved.json")))
    summary = json.load(open(os.path.join(folder, "run_summary.json")))
    rho0, g = scene["material"]["rho0"], -scene["material"]["gravity"][1]
    block = scene["fluid"][0]
    H, dx = block["max"][1] - block["min"][1], block["spacing"]
    scale = rho0 * g * H
    snapshots = frames(folder)
    first, last = snapshots[0][1], snapshots[-1][1]
    bottom = [r for r in last if float(r["y"]) < dx]
    bottom_error = sum(float(r["p"]) - rho0 * g * (H - float(r["y"])) for r in bottom) / len(bottom) / scale
    noise = math.sqrt(sum((float(r["p"]) - rho0 * g * (H - float(r["y"]))) ** 2 for r in last) / len(last)) / scale
    start = {r["id"]: (float(r["x"]), float(r["y"])) for r in first}
    drift = max(math.hypot(float(r["x"]) - start[r["id"]][0], float(r["y"]) - start[r["id"]][1]) for r in last) / dx
    force = columns(os.path.join(folder, "boundary_force.csv"))
    mass = sum(float(r["mass"]) for r in first)
    return {"t": snapshots[-1][0], "bottom": bottom_error, "noise": noise,
            "force": force["fy_N"][-1] / (mass * g), "drift": drift, "removed": summary["escaped_particles"],
            "outside": outside_tank(last, scene), "stopped": summary["stopped_by"]}


def dam_break(folder):
    scene = json.load(open(os.path.join(folder, "scene.resolved.json")))
    summary = json.load(open(os.path.join(folder, "run_summary.json")))
    outside = max(outside_tank(p, scene) for _, p in frames(folder))
    density = columns(os.path.join(folder, "mean_density.csv"))
    energy = columns(os.path.join(folder, "energy.csv"))
    front = columns(os.path.join(folder, "surge_front.csv"))
    experiment = columns(os.path.join(HERE, "..", "data", "dambreak_2d", "martin_moyce_1952_front.csv"))
    xs, ys = experiment[list(experiment)[0]], experiment[list(experiment)[1]]
    dz = [interpolate(front["T"], front["Z"], T) - interpolate(xs, ys, T) for T in (1.0, 2.0)]
    force = columns(os.path.join(folder, "boundary_force.csv"))
    return {"t": summary["time"], "outside": outside, "removed": summary["escaped_particles"],
            "density": max(abs(v) for v in density["relative_deviation"]),
            "energy": energy["total"][-1] / energy["total"][0], "dz1": dz[0], "dz2": dz[1],
            "fx": max(force["fx_N"]), "stopped": summary["stopped_by"]}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    print("Hydrostatic tank (2 m x 1 m of water, dx = 0.04 m), last snapshot:\n")
    print("| boundary | t [s] | bottom p error / (rho0 g H) | p noise RMS / (rho0 g H) | F_y / weight | "
          "max drift / dx | removed | outside walls | stopped by |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in MODELS:
        folder = os.path.join(root, "hydrostatic_" + m)
        if not os.path.isdir(folder):
            continue
        h = hydrostatic(folder)
        print("| %s | %.2f | %+.4f | %.4f | %.4f | %.2f | %d | %d | %s |" % (
            m, h["t"], h["bottom"], h["noise"], h["force"], h["drift"], h["removed"], h["outside"], h["stopped"] or "-"))
    print("\nDam break, 5000 particles, to t = 2 s:\n")
    print("| boundary | t [s] | max outside tank (frames) | removed | max abs mean-density dev. | E_end / E_0 | "
          "Z - Z_MM at T = 1 | at T = 2 | max F_x [N/m] | stopped by |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for m in MODELS:
        folder = os.path.join(root, "dam_break_" + m)
        if not os.path.isdir(folder):
            continue
        d = dam_break(folder)
        print("| %s | %.2f | %d | %d | %.4f | %.4f | %+.3f | %+.3f | %.4g | %s |" % (
            m, d["t"], d["outside"], d["removed"], d["density"], d["energy"], d["dz1"], d["dz2"], d["fx"],
            d["stopped"] or "-"))


if __name__ == "__main__":
    if any(a in ("-h", "--help") for a in sys.argv[1:]):
        print(__doc__)
        sys.exit(0)
    main()
