#!/usr/bin/env python3
"""Tables of docs/distributed.md from scripts/distributed_benchmark.sh's runs: the measured
time per step on 1 rank x 1 thread, 1 x 2 and 2 x 1, the halo traffic, and a model of the time
per step of a 3D run at 1e8 particles on 64 and 512 ranks built from the measured per-particle
compute cost and halo bytes per halo particle (network latency and bandwidth are assumptions,
stated in the table). Rewrites the section between the markers of DOC.

Usage: distributed_model.py RUNS_DIR DOC
"""
import json
import math
import os
import subprocess
import sys
import time

if len(sys.argv) != 3 or sys.argv[1] in ("-h", "--help"):
    print(__doc__.strip())
    sys.exit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)

runs_dir, doc = sys.argv[1], sys.argv[2]

# Stated assumptions of the cluster model (InfiniBand EDR-class network, one rank per core).
LATENCY_S = 1.5e-6
BANDWIDTH_B_PER_S = 12.5e9
CELLS_PER_SUPPORT = 2  # cells of R/2: run.cell_size auto in 3D, and in 2D before stop 48 (now R in 2D)
BAND_CELLS = 3  # halo band: the search reach (2 cells) plus one for drift


def load(name):
    with open(os.path.join(runs_dir, name, "run_summary.json")) as f:
        return json.load(f)


def per_step(summary):
    return summary["wall_seconds"] / max(1, summary["steps"])


rows = []
measured = {}
for case, label in (("2d", "2D dam break, ghost walls"), ("3d", "3D dam break with a box, wall particles")):
    base = load(f"{case}_1x1")
    particles = base["fluid_particles"] + base["wall_particles"]
    measured[case] = {"base": base, "particles": particles}
    for layout, ranks, threads in (("1x1", 1, 1), ("1x2", 1, 2), ("2x1", 2, 1)):
        s = load(f"{case}_{layout}")
        r = s.get("ranks", {})
        step = per_step(s)
        rows.append(
            "| {} | {} rank{} x {} thread{} | {:,} + {:,} | {:.4f} | {:.2f} | {} | {} | {} | {} |".format(
                label, ranks, "s" if ranks > 1 else "", threads, "s" if threads > 1 else "", s["fluid_particles"],
                s["wall_particles"], step, per_step(base) / step,
                "{:.2f}".format(r["halo_bytes_per_step_all_ranks"] / 1e6) if r else "-",
                "{:.0f}".format(r["halo_particles_per_rank_mean"]) if r else "-",
                "{:.4f}".format(r["communication_seconds_max"] / max(1, s["steps"])) if r else "-",
                "{:.3f}".format(r["imbalance"]) if r else "-"))
        if layout == "2x1":
            measured[case]["two_ranks"] = s

# The model: 3D, a cube of N particles (n = N^(1/3) per side), one rank per core.
three = measured["3d"]
compute_s = per_step(three["base"]) / three["particles"]  # one core, per particle-step
two = three["two_ranks"]["ranks"]
# Bytes per halo particle per step: what the halos and their field updates cost, measured.
bytes_per_halo_particle = two["halo_bytes_per_step_all_ranks"] / two["ranks"] / two["halo_particles_per_rank_mean"]
exchanges = two["exchanges_per_step"]
# The decomposition's own work (scans, packing, histograms): the 2-rank run's time outside
# communication against half the 1-rank time.
overhead = (per_step(three["two_ranks"]) - two["communication_seconds_max"] / three["two_ranks"]["steps"]) / (
    per_step(three["base"]) / 2)
reductions = two["reductions_per_step"]
# The halo band in particle spacings: 3 cells of R/2, R = 2 h = 2.6 dx in the shipped scenes.
band_dx = BAND_CELLS * 2.6 / CELLS_PER_SUPPORT
min_slab_dx = (2 * BAND_CELLS + 1) * 2.6 / CELLS_PER_SUPPORT


def model(n_total, ranks, decomposition, aspect=1.0):
    """A box of n_total particles, `aspect` times longer along the cut axis than across."""
    n = (n_total / aspect) ** (1 / 3)  # particles across
    owned = n_total / ranks
    if decomposition == "slabs":
        thickness = aspect * n / ranks
        if thickness < min_slab_dx:
            return None
        halo = 2 * n * n * band_dx
        peers = 2
        messages = ranks  # as implemented: all-to-all exchanges (every rank, mostly empty)
    else:  # cubes: a 3D grid of ranks, 26 neighbours
        side = n / ranks ** (1 / 3)
        halo = (side + 2 * band_dx) ** 3 - side ** 3
        peers = 26
        messages = peers
    compute = owned * compute_s * overhead
    transfer = halo * bytes_per_halo_particle / BANDWIDTH_B_PER_S
    latency = exchanges * messages * LATENCY_S + reductions * math.log2(ranks) * 2 * LATENCY_S
    return {"owned": owned, "halo": halo, "compute": compute, "transfer": transfer, "latency": latency,
            "total": compute + transfer + latency, "peers": peers}


model_rows = []
for decomposition, aspect, what in (("slabs", 1.0, "slabs (as implemented: all-to-all exchange), cube"),
                                    ("slabs", 8.0, "slabs (as implemented), tank 8:1:1 cut along its length"),
                                    ("cubes", 1.0, "3D blocks, neighbour exchange (not implemented), cube")):
    for ranks in (64, 512):
        m = model(1e8, ranks, decomposition, aspect)
        if m is None:
            longest = aspect * (1e8 / aspect) ** (1 / 3)
            model_rows.append(f"| {what} | {ranks} | - | - | - | - | - | - | slabs thinner than "
                              f"{min_slab_dx:.1f} dx: refused (at most {int(longest / min_slab_dx)} ranks) |")
            continue
        efficiency = m["owned"] * compute_s / m["total"]  # against a perfect split of the 1-rank time
        model_rows.append(
            "| {} | {} | {:.3g} | {:.3g} | {:.3f} | {:.4f} | {:.4f} | {:.3f} | {:.0%} |".format(
                what, ranks, m["owned"], m["halo"], m["compute"], m["transfer"], m["latency"], m["total"],
                efficiency))

commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                       text=True).stdout.strip()
section = [
    "<!-- begin distributed tables: generated by scripts/distributed_benchmark.sh (scripts/distributed_model.py) "
    f"at commit {commit}{'-dirty' if dirty else ''}, {time.strftime('%Y-%m-%d')} -->",
    "",
    "### Measured on this machine (2 cores; the solver alone, no observers)",
    "",
    "| case | layout | fluid + wall particles | s per step | speed-up vs 1 x 1 | halo MB per step (all ranks) "
    "| halo particles per rank | communication s per step (slowest rank) | imbalance |",
    "|---|---|---|---|---|---|---|---|---|",
    *rows,
    "",
    "### Model of a 3D run at 1e8 particles",
    "",
    f"From the 3D case above: compute {compute_s * 1e9:.0f} ns per particle-step on one core (1 x 1), "
    f"times {overhead:.2f} for the decomposition's own work (the 2-rank run outside communication against half "
    f"the 1-rank time), {bytes_per_halo_particle:.0f} bytes per halo particle per step (the 2-rank run: halos and their field "
    f"updates), {exchanges:.1f} exchanges and {reductions:.1f} reductions per step. Assumed: a cube of particles, "
    f"one rank per core, network latency {LATENCY_S * 1e6:.1f} us and bandwidth {BANDWIDTH_B_PER_S / 1e9:.1f} "
    f"GB/s per rank, a halo band of {band_dx:.1f} particle spacings, slabs at least {min_slab_dx:.1f} spacings thick, reductions as trees (2 log2 P latencies).",
    "",
    "| decomposition | ranks | particles per rank | halo particles per rank | compute s | halo transfer s "
    "| latency s | s per step | parallel efficiency |",
    "|---|---|---|---|---|---|---|---|---|",
    *model_rows,
    "",
    "<!-- end distributed tables -->",
]
with open(doc) as f:
    text = f.read()
begin = text.index("<!-- begin distributed tables")
end = text.index("<!-- end distributed tables -->") + len("<!-- end distributed tables -->")
with open(doc, "w") as f:
    f.write(text[:begin] + "\n".join(section) + text[end:])
print(f"wrote {doc}")
