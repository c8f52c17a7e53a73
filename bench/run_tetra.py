#!/usr/bin/python3
"""Benchmark of the tetrahedral cell kinds of `wavamr convert`.

For the hydrogen and convection (periodic in x and y) samples at several eps: cells, added points,
quality (min dihedral, radius ratio from `wavamr check`), cracks, seconds and
peak memory of the mesh stage and of the whole conversion, for --cells tetra
(the six-tetra split), conforming and delaunay. Every conversion runs in its
own process (peak memory is the process's); seconds are the least of --repeat
runs, stage by stage.
Records bench/results/tetra.json with the machine and the command; ratios to
the six-tetra split are taken within one run.

With --bench BUILD/bench/bench_tetra (WAVAMR_BUILD_BENCHMARKS=ON) the mesh
stage is also timed in one process per field, single-threaded, least of
--repeat builds (mesh_seconds_1t): the cleanest ratio on a shared machine.

usage: bench/run_tetra.py --wavamr BUILD/converter/wavamr [--bench BUILD/bench/bench_tetra]
                          [--n 128] [--eps 1e-2,1e-3,1e-4] [--repeat 3] [--out FILE]
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile

KINDS = ["tetra", "conforming", "delaunay"]


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise SystemExit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr))
    return json.loads(p.stdout) if "--json" in cmd else None


def machine():
    cpu = "?"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    return {"cpu": cpu, "cores": os.cpu_count(), "load_before": load, "python": platform.python_version()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wavamr", required=True)
    ap.add_argument("--bench")
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--eps", default="1e-2,1e-3,1e-4")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--samples", default="hydrogen,convection")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", "tetra.json"))
    a = ap.parse_args()
    eps_list = [float(e) for e in a.eps.split(",")]
    W = a.wavamr
    result = {
        "machine": machine(),
        "command": " ".join(["bench/run_tetra.py"] + sys.argv[1:]),
        "date": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
        "n": a.n,
        "threads": a.threads,
        "repeat": a.repeat,
        "runs": [],
    }
    with tempfile.TemporaryDirectory() as tmp:
        for sample in a.samples.split(","):
            npy = os.path.join(tmp, sample + ".npy")
            run([W, "sample", sample, "--n", str(a.n), "-o", npy])
            field = os.path.join(tmp, sample + ".wlt.h5")
            # convection is periodic in x and y (as in the other results sections)
            periodic = ["--periodic", "xy"] if sample == "convection" else []
            run([W, "encode", npy, "-o", field, "--eps", str(min(eps_list))] + periodic)
            for eps in eps_list:
                inproc = None
                if a.bench:
                    p = subprocess.run([a.bench, field, "--eps", str(eps), "--repeat", str(a.repeat), "--threads", "1"],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=True)
                    inproc = json.loads(p.stdout)
                for kind in KINDS:
                    out = os.path.join(tmp, "%s_%g_%s.vtu" % (sample, eps, kind))
                    best = None
                    for _ in range(a.repeat):
                        j = run([W, "convert", field, "-o", out, "--cells", kind, "--eps", str(eps), "--threads", str(a.threads), "--json"])
                        if best is None:
                            best = j
                            continue
                        # seconds: the least of each stage over the repeats (the machine
                        # is shared); peak memory: the largest seen (it varies little)
                        for k in ("seconds_mesh", "seconds", "seconds_write"):
                            best[k] = min(best[k], j[k])
                        for k in ("peak_rss_bytes", "peak_rss_bytes_mesh"):
                            best[k] = max(best[k], j[k])
                    c = run([W, "check", out, "--json"])
                    row = {
                        "sample": sample,
                        "eps": eps,
                        "kind": kind,
                        "leaves": best["leaf_cells"],
                        "amr_nodes": best["amr_nodes"],
                        "cells": best["cells"],
                        "points": best["mesh_points"],
                        # added points: conforming's centres (mesh points also count the
                        # periodic seam's duplicate plane, as for every kind)
                        "extra_points": best.get("conforming", {}).get("extra_points", 0),
                        "seconds_mesh": best["seconds_mesh"],
                        "seconds_total": best["seconds"],
                        "seconds_write": best["seconds_write"],
                        "peak_rss_bytes": best["peak_rss_bytes"],
                        "peak_rss_bytes_mesh": best["peak_rss_bytes_mesh"],
                        "bytes": best["bytes"],
                        "unmatched_interior_faces": c["unmatched_interior_faces"],
                        "inverted": c["inverted"],
                        "conforming": c["conforming"],
                        "min_dihedral_deg": c["min_dihedral_deg"],
                        "max_dihedral_deg": c["max_dihedral_deg"],
                        "max_aspect": c["max_aspect"],
                        "mean_aspect": c["mean_aspect"],
                        "volume_relative_error": c["volume_relative_error"],
                    }
                    if "conforming" in best:
                        row["split"] = best["conforming"]
                    if inproc and kind in inproc:
                        row["mesh_seconds_1t"] = inproc[kind]["seconds"]
                    result["runs"].append(row)
                    print("%-10s eps %-6g %-10s cells %9d extra %6d mesh %.3f s total %.3f s peak %6.0f MB  cracks %7d  min dih %5.1f  mean aspect %.3f" % (
                        sample, eps, kind, row["cells"], row["extra_points"], row["seconds_mesh"], row["seconds_total"],
                        row["peak_rss_bytes"] / 1e6, row["unmatched_interior_faces"], row["min_dihedral_deg"], row["mean_aspect"]), flush=True)
                    for k in ("cells_below_10deg", "cells_below_20deg", "cells_below_30deg"):
                        if k in c:
                            row[k] = c[k]
                    os.remove(out)
    # ratios to the six-tetra split within this run
    for r in result["runs"]:
        six = next(x for x in result["runs"] if x["sample"] == r["sample"] and x["eps"] == r["eps"] and x["kind"] == "tetra")
        r["cells_over_six"] = r["cells"] / six["cells"]
        r["mesh_seconds_over_six"] = r["seconds_mesh"] / six["seconds_mesh"]
        r["total_seconds_over_six"] = r["seconds_total"] / six["seconds_total"]
        if "mesh_seconds_1t" in r and "mesh_seconds_1t" in six:
            r["mesh_1t_over_six"] = r["mesh_seconds_1t"] / six["mesh_seconds_1t"]
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump(result, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    print("wrote " + a.out)


if __name__ == "__main__":
    main()
