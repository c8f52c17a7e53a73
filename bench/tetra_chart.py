#!/usr/bin/python3
"""Chart of bench/results/tetra.json: mesh-stage speed against mesh size and
quality (share of cells with a dihedral angle below 20 degrees, mean radius ratio) for the six-tetra, conforming and Delaunay cell kinds.

usage: bench/tetra_chart.py [RESULTS.json] [OUT.png]
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results", "tetra.json")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "docs", "tetra_chart.png")
d = json.load(open(src))
runs = d["runs"]
colors = {"tetra": "#d62728", "conforming": "#1f77b4", "delaunay": "#2ca02c"}
labels = {"tetra": "six-tetra split (cracks)", "conforming": "conforming (built-in)", "delaunay": "Delaunay (CGAL)"}
markers = {"hydrogen": "o", "convection": "s"}

fig, ax = plt.subplots(1, 3, figsize=(16, 4.8))
for kind in ("tetra", "conforming", "delaunay"):
    for sample in ("hydrogen", "convection"):
        rs = sorted([r for r in runs if r["kind"] == kind and r["sample"] == sample], key=lambda r: r["cells"])
        if not rs:
            continue
        lab = labels[kind] if sample == "hydrogen" else None
        cells = [r["cells"] for r in rs]
        secs = [r.get("mesh_seconds_1t", r["seconds_mesh"]) for r in rs]
        rate = [c / t / 1e6 for c, t in zip(cells, secs)]
        ax[0].plot(cells, secs, marker=markers[sample], color=colors[kind], label=lab)
        ax[1].plot([100.0 * r.get("cells_below_20deg", 0) / r["cells"] for r in rs], rate, marker=markers[sample], color=colors[kind],
                   linestyle="none", label=lab)
        ax[2].plot([r["mean_aspect"] for r in rs], rate, marker=markers[sample], color=colors[kind], linestyle="none", label=lab)
ax[0].set_xscale("log")
ax[0].set_yscale("log")
ax[0].set_xlabel("tetrahedra")
ax[0].set_ylabel("mesh stage seconds (1 thread, least of %d)" % d.get("repeat", 1))
ax[0].set_title("speed against size")
for a in ax[1:]:
    a.set_yscale("log")
    a.set_ylabel("million tetrahedra per second (mesh stage, 1 thread)")
ax[1].set_xlabel("tetrahedra with a dihedral angle below 20 degrees (%, lower is better)")
ax[1].set_title("speed against the share of poor cells")
ax[2].set_xlabel("mean radius ratio R/3r (1 is regular, lower is better)")
ax[2].set_title("speed against mean quality")
for a in ax:
    a.grid(True, which="both", alpha=0.3)
ax[0].legend(loc="upper left", fontsize=9)
fig.text(0.5, 0.005, "circles: hydrogen, squares: convection; %d^3, eps %s; %s, %s cores; %s" % (
    d["n"], ", ".join(sorted({"%g" % r["eps"] for r in runs})), d["machine"]["cpu"], d["machine"]["cores"], d["command"]),
    ha="center", fontsize=8, color="#555")
fig.tight_layout(rect=(0, 0.03, 1, 1))
fig.savefig(out, dpi=110)
print("wrote " + out)
