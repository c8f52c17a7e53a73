#!/usr/bin/python3
"""Benchmark of `wavamr convert` on the 256^3 samples (issue 3's goal: convection
at eps 1e-2, encode + complete + values + tetra .vtu under 5 s on 2 cores, peak
memory under 2x the output mesh in memory).

Runs the CLI (not a library harness) --repeat times per case and records
bench/results/convert.json: per case the best and median wall time, the stage
seconds and per-stage peak RSS of the best run, the mesh size in memory
(predicted_mesh_bytes: the mesh's arrays plus the offsets and types VTK adds)
and the ratio of the peak to it, with the machine (CPU, cores, load average
before and after: the machine is shared, so timings vary) and the command.

usage: bench/convert/run_convert.py [--build DIR] [--n 256] [--eps 1e-2] [--repeat 3] [--threads 2]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from bench_machine import machine  # noqa: E402


def run(cmd: list) -> dict:
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return json.loads(r.stdout)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--n", type=int, default=256)
    p.add_argument("--eps", type=float, default=1e-2)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "convert.json"))
    a = p.parse_args()
    wavamr = os.path.join(a.build, "converter", "wavamr")
    info = {"machine": machine(), "command": " ".join(["bench/convert/run_convert.py"] + sys.argv[1:]),
            "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "n": a.n, "eps": a.eps, "threads": a.threads,
            "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        samples = {"convection": "xy", "hydrogen": "none"}
        for name, periodic in samples.items():
            vol = os.path.join(tmp, name + ".npy")
            run([wavamr, "sample", name, "--n", str(a.n), "-o", vol, "--json"])
            wlt = os.path.join(tmp, name + ".wlt.h5")
            run([wavamr, "encode", vol, "-o", wlt, "--eps", str(a.eps), "--periodic", periodic, "--json"])
            cases = [
                ("volume -> tetra .vtu (zlib)", [vol, "--periodic", periodic, "--eps", str(a.eps)], "out.vtu", []),
                ("volume -> tetra .vtu (lz4)", [vol, "--periodic", periodic, "--eps", str(a.eps)], "out.vtu", ["--compression", "lz4"]),
                ("wlt.h5 -> tetra .vtu (zlib)", [wlt], "out.vtu", []),
                ("wlt.h5 -> voxel .vtu (zlib)", [wlt], "out.vtu", ["--cells", "voxel"]),
                ("wlt.h5 -> tetra .vtk", [wlt], "out.vtk", []),
            ]
            for label, inp, out, extra in cases:
                cmd = [wavamr, "convert"] + inp + ["-o", os.path.join(tmp, out), "--threads", str(a.threads), "--json"] + extra
                runs = [run(cmd) for _ in range(a.repeat)]
                best = min(runs, key=lambda j: j["seconds"])
                mesh = best["predicted_mesh_bytes"]
                case = {
                    "sample": name, "case": label,
                    "command": "wavamr convert " + " ".join(x if not x.startswith(tmp) else os.path.basename(x) for x in cmd[2:]),
                    "seconds_best": best["seconds"], "seconds_median": statistics.median(j["seconds"] for j in runs),
                    "stages": {k[len("seconds_"):]: v for k, v in best.items() if k.startswith("seconds_")},
                    "peak_rss_bytes": best["peak_rss_bytes"],
                    "stage_peak_rss_bytes": {k[len("peak_rss_bytes_"):]: v for k, v in best.items() if k.startswith("peak_rss_bytes_")},
                    "mesh_bytes_in_memory": mesh, "peak_over_mesh": best["peak_rss_bytes"] / mesh,
                    "sigma": best["sigma"], "sigma_amr": best["sigma_amr"], "amr_nodes": best["amr_nodes"],
                    "leaf_cells": best["leaf_cells"], "cells": best["cells"], "cell_type": best["cell_type"],
                    "bytes": best["bytes"],
                }
                info["cases"].append(case)
                print("%-10s %-28s best %.2f s (median %.2f)  peak %.0f MB  mesh %.0f MB  x%.2f  %s" % (
                    name, label, case["seconds_best"], case["seconds_median"], case["peak_rss_bytes"] / 1e6, mesh / 1e6,
                    case["peak_over_mesh"], " ".join("%s %.2f" % (k, v) for k, v in case["stages"].items())))
    info["machine"]["load_after"] = open("/proc/loadavg").read().split()[:3]
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump(info, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    print("wrote " + a.out)


if __name__ == "__main__":
    main()
