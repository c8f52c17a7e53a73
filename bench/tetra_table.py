#!/usr/bin/python3
"""Markdown tables of bench/results/tetra.json for docs/results.md.

usage: bench/tetra_table.py [RESULTS.json]
"""
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
d = json.load(open(sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results", "tetra.json")))
names = {"tetra": "six-tetra", "conforming": "conforming", "delaunay": "Delaunay"}
for sample in ("hydrogen", "convection"):
    rs = [r for r in d["runs"] if r["sample"] == sample]
    if not rs:
        continue
    print("%s, %d^3%s:\n" % (sample.capitalize(), d["n"], " (periodic x and y)" if sample == "convection" else ""))
    print("| eps | kind | leaves | tetrahedra | x six | added points | cracks | min dihedral ° | < 20° % | mean R/3r | max R/3r | mesh s (1 thread) | x six | convert s | x six | peak MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rs, key=lambda r: (-r["eps"], ["tetra", "conforming", "delaunay"].index(r["kind"]))):
        below = r.get("cells_below_20deg")
        print("| %g | %s | %d | %d | %.3f | %d | %d | %.1f | %s | %.3f | %.2f | %.4f | %.2f | %.3f | %.2f | %.0f |" % (
            r["eps"], names[r["kind"]], r["leaves"], r["cells"], r["cells_over_six"], r["extra_points"], r["unmatched_interior_faces"],
            r["min_dihedral_deg"], "%.2f" % (100.0 * below / r["cells"]) if below is not None else "-", r["mean_aspect"], r["max_aspect"],
            r.get("mesh_seconds_1t", r["seconds_mesh"]), r.get("mesh_1t_over_six", r["mesh_seconds_over_six"]), r["seconds_total"], r["total_seconds_over_six"], r["peak_rss_bytes"] / 1e6))
    print()
