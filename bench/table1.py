#!/usr/bin/python3
"""Table 1 of the seed paper for our samples: eps, sigma %, sigma_amr %, F (MB
of *.wlt.h5), F_vtk (MB of the tetra .vtu), F_voxel (MB of the voxel .vtu),
conversion seconds and peak memory, by running the CLI.

For each sample it writes the volume (`wavamr sample NAME --n N`), then per eps
encodes it (`wavamr encode`, F), converts the *.wlt.h5 to six-tetra .vtu (zlib,
the default: F_vtk, seconds, peak RSS), to legacy binary .vtk (the paper's kind
of file) and to voxel .vtu (F_voxel). Records bench/results/table1.json (with
the machine and the command) and rewrites the block between the markers
<!-- table1:begin --> and <!-- table1:end --> of docs/results.md.

Convection is run at the issue's eps 5e-4 ... 0.5 (periodic x and y, as the
paper's data); hydrogen at the paper's own eps 1e-7 ... 1e-1 (at 5e-4 and above
its wavelet grid is little more than the coarse grid).

usage: bench/table1.py [--build DIR] [--n 256] [--samples convection,hydrogen] [--no-docs]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EPS = {
    "convection": [5e-4, 1e-3, 5e-3, 1e-2, 5e-2, 0.1, 0.5],
    "hydrogen": [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1],
}
PERIODIC = {"convection": "xy", "hydrogen": "none"}
# The paper's Table 1 (convection): eps -> (sigma %, sigma_amr %, F MB, F_vtk MB)
PAPER = {
    "convection": {5e-4: (22.5, 87.1, 101, 2199), 1e-3: (16.7, 74.9, 75, 1847), 5e-3: (6.85, 39.9, 31, 915),
                   1e-2: (4.51, 27.3, 21, 607), 5e-2: (1.99, 8.15, 9.0, 167), 0.1: (1.72, 3.82, 7.8, 83),
                   0.5: (1.56, 1.55, 7.1, 38)},
    "hydrogen": {1e-7: (8.12, 28.8, 37, 706), 1e-6: (3.69, 12.9, 17, 306), 1e-5: (1.84, 4.71, 8.3, 109),
                 1e-4: (1.21, 1.65, 5.5, 41), 1e-3: (0.83, 1.04, 3.8, 26), 1e-2: (0.41, 0.60, 1.9, 15),
                 1e-1: (0.10, 0.22, 0.5, 5)},
}


def run(cmd: list) -> dict:
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return json.loads(r.stdout) if r.stdout.strip() else {}


def machine() -> dict:
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return {"cpu": cpu, "cores": os.cpu_count(), "load_before": open("/proc/loadavg").read().split()[:3]}


def interpolate_at(rows: list, key: str, target: float, value: str) -> float:
    """Log-log interpolation of rows[value] at rows[key] == target (None outside)."""
    pts = sorted((r[key], r[value]) for r in rows if r[key] > 0 and r[value] > 0)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= target <= x1:
            t = (math.log(target) - math.log(x0)) / (math.log(x1) - math.log(x0)) if x1 > x0 else 0.0
            return math.exp(math.log(y0) + t * (math.log(y1) - math.log(y0)))
    return None


def markdown(result: dict) -> str:
    mb = lambda b: "%.1f" % (b / 1e6) if b < 1e8 else "%.0f" % (b / 1e6)
    out = []
    m = result["machine"]
    out.append("Measured by `%s` on %s (%d cores, load %s before), %s; %d^3 samples from `wavamr sample`, "
               "order 4. F: the *.wlt.h5; F_vtk: six-tetra .vtu (appended, zlib level 1, Int32 ids); "
               "F_vtk legacy: the same mesh as legacy binary .vtk; F_voxel: voxel .vtu; seconds and peak: "
               "`wavamr convert F.wlt.h5 -o F_vtk.vtu` (read, complete, node values, mesh, write). "
               "Paper columns: its Table 1." % (result["command"], m["cpu"], m["cores"], " ".join(m["load_before"]),
                                                 result["date"], result["n"]))
    out.append("")
    for sample, rows in result["samples"].items():
        out.append("**%s**" % sample)
        out.append("")
        out.append("| eps | sigma % | sigma_amr % | F MB | F_vtk MB | F_vtk legacy MB | F_voxel MB | cells (tetra) | seconds | peak MB "
                   "| paper sigma % | paper sigma_amr % | paper F MB | paper F_vtk MB |")
        out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            pp = PAPER.get(sample, {}).get(r["eps"])
            paper = " | ".join(str(x) for x in pp) if pp else " | | | "
            out.append("| %g | %.3g | %.3g | %s | %s | %s | %s | %d | %.2f | %.0f | %s |" % (
                r["eps"], 100 * r["sigma"], 100 * r["sigma_amr"], mb(r["F"]), mb(r["F_vtk"]), mb(r["F_vtk_legacy"]),
                mb(r["F_voxel"]), r["cells"], r["seconds"], r["peak_rss_bytes"] / 1e6, paper))
        out.append("")
        cmp = result["at_paper_sigma_amr"].get(sample)
        if cmp:
            out.append("At the paper's sigma_amr = %.1f %% (its F_vtk %d MB), ours interpolates to F_vtk = %s MB "
                       "(.vtu, zlib) and %s MB (legacy .vtk)." % (
                           cmp["sigma_amr_percent"], cmp["paper_F_vtk_MB"],
                           "%.0f" % cmp["F_vtk_MB"] if cmp["F_vtk_MB"] else "n/a",
                           "%.0f" % cmp["F_vtk_legacy_MB"] if cmp["F_vtk_legacy_MB"] else "n/a"))
            out.append("")
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--n", type=int, default=256)
    p.add_argument("--samples", default="convection,hydrogen")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "table1.json"))
    p.add_argument("--docs", default=os.path.join(ROOT, "docs", "results.md"))
    p.add_argument("--no-docs", action="store_true", help="do not rewrite docs/results.md")
    a = p.parse_args()
    wavamr = os.path.join(a.build, "converter", "wavamr")
    result = {"machine": machine(), "command": " ".join(["bench/table1.py"] + sys.argv[1:]),
              "date": time.strftime("%Y-%m-%d", time.gmtime()), "n": a.n, "samples": {}, "at_paper_sigma_amr": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for sample in a.samples.split(","):
            vol = os.path.join(tmp, sample + ".npy")
            run([wavamr, "sample", sample, "--n", str(a.n), "-o", vol, "--json"])
            rows = []
            for eps in EPS[sample]:
                wlt = os.path.join(tmp, "f.wlt.h5")
                enc = run([wavamr, "encode", vol, "-o", wlt, "--eps", repr(eps), "--periodic", PERIODIC[sample], "--json"])
                tet = run([wavamr, "convert", wlt, "-o", os.path.join(tmp, "t.vtu"), "--json"])
                leg = run([wavamr, "convert", wlt, "-o", os.path.join(tmp, "t.vtk"), "--json"])
                vox = run([wavamr, "convert", wlt, "-o", os.path.join(tmp, "v.vtu"), "--cells", "voxel", "--json"])
                row = {"eps": eps, "sigma": tet["sigma"], "sigma_amr": tet["sigma_amr"], "amr_nodes": tet["amr_nodes"],
                       "leaf_cells": tet["leaf_cells"], "cells": tet["cells"], "F": enc["bytes"], "F_vtk": tet["bytes"],
                       "F_vtk_legacy": leg["bytes"], "F_voxel": vox["bytes"], "seconds": tet["seconds"],
                       "peak_rss_bytes": tet["peak_rss_bytes"], "encode_seconds": enc["seconds"],
                       "stages": {k[8:]: v for k, v in tet.items() if k.startswith("seconds_")}}
                rows.append(row)
                print("%-10s eps %-7g sigma %6.3f%% sigma_amr %6.3f%% F %7.1f MB F_vtk %7.1f MB legacy %7.1f MB voxel %7.1f MB %6.2f s %5.0f MB" % (
                    sample, eps, 100 * row["sigma"], 100 * row["sigma_amr"], row["F"] / 1e6, row["F_vtk"] / 1e6,
                    row["F_vtk_legacy"] / 1e6, row["F_voxel"] / 1e6, row["seconds"], row["peak_rss_bytes"] / 1e6), flush=True)
            result["samples"][sample] = rows
            paper = {"convection": (27.3, 607), "hydrogen": (28.8, 706)}[sample]
            fv = interpolate_at(rows, "sigma_amr", paper[0] / 100, "F_vtk")
            fl = interpolate_at(rows, "sigma_amr", paper[0] / 100, "F_vtk_legacy")
            result["at_paper_sigma_amr"][sample] = {"sigma_amr_percent": paper[0], "paper_F_vtk_MB": paper[1],
                                                    "F_vtk_MB": fv / 1e6 if fv else None,
                                                    "F_vtk_legacy_MB": fl / 1e6 if fl else None}
    result["machine"]["load_after"] = open("/proc/loadavg").read().split()[:3]
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump(result, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    md = markdown(result)
    print(md)
    if not a.no_docs:
        begin, end = "<!-- table1:begin -->", "<!-- table1:end -->"
        text = open(a.docs).read() if os.path.exists(a.docs) else "# Results\n\n" + begin + "\n" + end + "\n"
        if begin not in text:
            text += "\n" + begin + "\n" + end + "\n"
        head, rest = text.split(begin, 1)
        tail = rest.split(end, 1)[1]
        with open(a.docs + ".tmp", "w") as f:
            f.write(head + begin + "\n" + md + "\n" + end + tail)
        os.replace(a.docs + ".tmp", a.docs)
        print("updated " + a.docs)


if __name__ == "__main__":
    main()
