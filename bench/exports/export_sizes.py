#!/usr/bin/python3
"""File sizes of the AMR exports (Table 1 columns F, F_vtk, F_chombo, F_vdb, F_htg)
and the Chombo box figures per level, for one field at several eps.

usage: export_sizes.py WAVAMR FIELD.npy OUTDIR [--eps 1e-4,1e-3,1e-2,1e-1] [--periodic AXES] [--json OUT.json]
FIELD.npy: e.g. `wavamr sample convection -o conv.npy --n 128` (periodic x and y).
Encodes FIELD.npy at each eps (order 4), converts the wavelet file to .vtu
(six tetra per leaf, zlib), .hdf5 (Chombo, cell-centred, efficiency 0.7),
.vdb (levels) and .htg, and prints a Markdown table (sizes in MB = 1e6 bytes).
"""
import argparse
import json
import os
import platform
import subprocess
import sys


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("wavamr")
    p.add_argument("field")
    p.add_argument("outdir")
    p.add_argument("--eps", default="1e-4,1e-3,1e-2,1e-1")
    p.add_argument("--periodic", default="none", help="periodic axes for encode, e.g. xy")
    p.add_argument("--json")
    a = p.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    rows = []
    for eps in a.eps.split(","):
        w = os.path.join(a.outdir, "f_%s.wlt.h5" % eps)
        enc = run([a.wavamr, "encode", a.field, "-o", w, "--eps", eps, "--periodic", a.periodic, "--json"])
        row = {"eps": float(eps), "sigma": enc["sigma"], "F": enc["bytes"]}
        for ext, key in ((".vtu", "F_vtk"), (".hdf5", "F_chombo"), (".vdb", "F_vdb"), (".htg", "F_htg")):
            out = os.path.join(a.outdir, "f_%s%s" % (eps, ext))
            j = run([a.wavamr, "convert", w, "-o", out, "--json"])
            row[key] = j["bytes"]
            row["seconds_" + key] = j["seconds"]
            row["sigma_amr"] = j["sigma_amr"]
            if ext == ".hdf5":
                row["chombo_levels"] = j["chombo_levels"]
            if ext == ".vdb":
                row["vdb_active_voxels"] = j["active_voxels"]
            if ext == ".htg":
                row["htg_leaves"] = j["htg_leaves"]
            os.remove(out)
        rows.append(row)
    mb = lambda b: "%.2f" % (b / 1e6)
    print("| eps | sigma % | sigma_amr % | F | F_vtk | F_chombo | F_vdb | F_htg |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %g | %.2f | %.2f | %s | %s | %s | %s | %s |" % (r["eps"], 100 * r["sigma"], 100 * r["sigma_amr"], mb(r["F"]),
              mb(r["F_vtk"]), mb(r["F_chombo"]), mb(r["F_vdb"]), mb(r["F_htg"])))
    print()
    print("| eps | Chombo level: boxes, efficiency |")
    print("|---|---|")
    for r in rows:
        print("| %g | %s |" % (r["eps"], "; ".join("L%d: %d, %.2f" % (i, l["boxes"], l["efficiency"])
                                                    for i, l in enumerate(r["chombo_levels"]))))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"machine": {"node": platform.node(), "cores": os.cpu_count()}, "field": a.field, "periodic": a.periodic,
                       "command": "bench/exports/export_sizes.py " + " ".join(sys.argv[1:]), "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
