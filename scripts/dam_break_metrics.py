#!/usr/bin/env python3
"""Figures of merit of dam-break runs, printed as a Markdown table (and JSON with --json).

usage: /usr/bin/python3 scripts/dam_break_metrics.py RESULTS_DIR... [--json]

Per run: mean-density variation (largest |mean rho / rho0 - 1|), energy (final E / E0 and the
largest rise between two samples relative to E0), the first breach of each stability criterion,
and the surge-front error Z_sph - Z_exp against Martin & Moyce (1952) and Koshizuka & Oka (1996)
at T = 1, 2, 3 (experiment interpolated linearly) and as an RMS over the experimental points
before the front reaches the far wall (Z < tank length / a).
"""
import csv
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "dambreak_2d")


def columns(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    reader = csv.reader(lines)
    header = [h.split(" [")[0] for h in next(reader)]  # "t [s]" is column "t"
    data = {h: [] for h in header}
    for row in reader:
        for h, v in zip(header, row):
            data[h].append(float(v))
    return data


def interpolate(xs, ys, x):
    if x < xs[0] or x > xs[-1]:
        return math.nan
    for k in range(1, len(xs)):
        if xs[k] >= x:
            f = (x - xs[k - 1]) / (xs[k] - xs[k - 1]) if xs[k] > xs[k - 1] else 0.0
            return ys[k - 1] + f * (ys[k] - ys[k - 1])
    return ys[-1]


def front_errors(run, reference, z_wall):
    errors = {}
    for T in (1.0, 2.0, 3.0):
        z_ref = interpolate(reference["T"], reference["Z"], T)
        z_run = interpolate(run["T"], run["Z"], T)
        errors["T%g" % T] = z_run - z_ref
    squares = [(interpolate(run["T"], run["Z"], T) - Z) ** 2 for T, Z in zip(reference["T"], reference["Z"])
               if Z < z_wall and T <= run["T"][-1]]
    errors["rms"] = math.sqrt(sum(squares) / len(squares)) if squares else math.nan
    errors["points"] = len(squares)
    return errors


def height_errors(run, reference):
    """Residual column height eta = h / H against Martin & Moyce at their points within the run:
    the mean difference (sphlab - experiment), its largest value and the RMS."""
    d = [interpolate(run["tau"], run["eta"], tau) - eta for tau, eta in zip(reference["tau"], reference["eta"])
         if run["tau"][0] <= tau <= run["tau"][-1]]
    d = [v for v in d if not math.isnan(v)]
    if not d:
        return {"mean": math.nan, "max": math.nan, "rms": math.nan, "points": 0}
    return {"mean": sum(d) / len(d), "max": max(d), "rms": math.sqrt(sum(v * v for v in d) / len(d)), "points": len(d)}


def metrics(folder):
    scene = json.load(open(os.path.join(folder, "scene.resolved.json")))
    summary = json.load(open(os.path.join(folder, "run_summary.json")))
    derived = json.load(open(os.path.join(folder, "composition.json")))["derived"]
    out = {"run": os.path.basename(os.path.normpath(folder)), "t_end": summary["time"],
           "particles": derived["fluid_particles"], "wall_s": summary["wall_seconds"], "breaches": {b["criterion"]: round(b["time"], 4) for b in summary["breaches"]},
           "wall_corrections": summary.get("wall_corrections", 0)}
    md = os.path.join(folder, "mean_density.csv")
    if os.path.exists(md):
        out["max_mean_density_variation"] = max(abs(v) for v in columns(md)["relative_deviation"])
    en = os.path.join(folder, "energy.csv")
    if os.path.exists(en):
        e = columns(en)["total"]
        out["energy_final_over_start"] = e[-1] / e[0]
        out["energy_largest_rise_over_start"] = max(0.0, max(e[k + 1] - e[k] for k in range(len(e) - 1))) / e[0]
    sf = os.path.join(folder, "surge_front.csv")
    if os.path.exists(sf):
        run = columns(sf)
        a = scene["fluid"][0]["max"][0] - scene["fluid"][0]["min"][0]
        z_wall = (scene["domain"]["max"][0] - scene["domain"]["min"][0]) / a
        out["front_vs_martin_moyce"] = front_errors(run, columns(os.path.join(DATA, "martin_moyce_1952_front.csv")), z_wall)
        out["front_vs_koshizuka_oka"] = front_errors(run, columns(os.path.join(DATA, "koshizuka_oka_1996_front.csv")), z_wall)
        out["height_vs_martin_moyce"] = height_errors(run, columns(os.path.join(DATA, "martin_moyce_1952_height.csv")))
    return out


def fmt(v, spec="%.3f"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else spec % v


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        sys.exit(__doc__)
    rows = [metrics(folder) for folder in args]
    if "--json" in sys.argv:
        print(json.dumps(rows, indent=2))
        return
    print("| run | t_end | max mean-density variation | E_end/E0 | largest E rise/E0 | first breaches (s) | "
          "MM dZ T=1 / 2 / 3 | MM RMS | KO dZ T=1 / 2 / 3 | KO RMS |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        mm, ko = r.get("front_vs_martin_moyce", {}), r.get("front_vs_koshizuka_oka", {})
        breaches = ", ".join("%s %.3f" % kv for kv in sorted(r["breaches"].items(), key=lambda kv: kv[1])) or "none"
        print("| %s | %.2f | %s | %s | %s | %s | %s / %s / %s | %s | %s / %s / %s | %s |" % (
            r["run"], r["t_end"], fmt(r.get("max_mean_density_variation"), "%.4f"), fmt(r.get("energy_final_over_start")),
            fmt(r.get("energy_largest_rise_over_start"), "%.4f"), breaches,
            fmt(mm.get("T1"), "%+.2f"), fmt(mm.get("T2"), "%+.2f"), fmt(mm.get("T3"), "%+.2f"), fmt(mm.get("rms"), "%.3f"),
            fmt(ko.get("T1"), "%+.2f"), fmt(ko.get("T2"), "%+.2f"), fmt(ko.get("T3"), "%+.2f"), fmt(ko.get("rms"), "%.3f")))


if __name__ == "__main__":
    if any(a in ("-h", "--help") for a in sys.argv[1:]):
        print(__doc__)
        sys.exit(0)
    main()
