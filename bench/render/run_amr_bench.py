#!/usr/bin/python3
"""AMR render benchmark (not a test): `render --method amr` on the 256^3 fields
of make_fields.py at eps 1e-2, 500x500, against the ground truth (uniform
method on the original volume); and VTK's three unstructured-grid mappers on
the tetra .vtu of the same field (scripts/report/vtk_render.py, under
xvfb-run) at the sizes given by --vtk-n (they do not fit or take minutes at
256^3), each with its own ground truth at that size and the AMR method beside
it. Same views and transfer functions as run_render_bench.py.
Writes bench/results/render_amr.json with the machine and every command.

Usage: run_amr_bench.py [--wavamr BIN] [--n 256] [--vtk-n 64,128] [--threads 2]
                        [--work DIR] [--repeat 3] [--fields hydrogen,convection]
                        [--vtk-mappers projected,raycast,zsweep] [--vtk-timeout 900]"""
import argparse
import datetime
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from run_render_bench import TF, VIEW, load, machine, run, timed  # noqa: E402

AMR_SETTINGS = [
    ("amr (defaults: step 0.5)", []),
    ("amr, step 1", ["--step", "1"]),
    ("amr, plain trilinear (seams)", ["--plain-trilinear"]),
    ("amr, fixed fine step", ["--fixed-step"]),
]


def field_files(a, field, n):
    p = lambda name: os.path.join(a.work, "%s%d_%s" % (field, n, name))
    vol, wlt = p("volume.npy"), p("eps%s.wlt.h5" % a.eps)
    if not os.path.exists(vol):
        subprocess.run([sys.executable, os.path.join(HERE, "make_fields.py"), field, str(n), vol], check=True)
    enc_cmd = [a.wavamr, "encode", vol, "-o", wlt, "--eps", a.eps, "--json"] + (["--periodic", "xz"] if field == "convection" else [])
    enc = run(enc_cmd)
    return p, vol, wlt, enc_cmd, enc


def compare(a, truth, img):
    c = run([a.wavamr, "compare", truth, img, "--json"])
    return {"psnr_db": c["psnr_db"], "ssim": c["ssim"], "max_abs_diff": c["max_abs_diff"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wavamr", default=os.path.join(ROOT, "build", "converter", "wavamr"))
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--vtk-n", default="64,128")
    ap.add_argument("--eps", default="1e-2")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--work", default="/tmp/wavamr_render_bench")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fields", default="hydrogen,convection")
    ap.add_argument("--vtk-mappers", default="projected,raycast,zsweep")
    ap.add_argument("--vtk-timeout", type=float, default=900)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "render_amr.json"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    common = ["--threads", a.threads, "--json"]
    results = {"benchmark": "render_amr", "eps": float(a.eps), "threads": int(a.threads),
               "date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
               "load_average_1min_before": load(), "fields": {}}
    for field in a.fields.split(","):
        out = {"amr": [], "vtk": []}
        p, vol, wlt, enc_cmd, enc = field_files(a, field, a.n)
        out["encode"] = {"command": " ".join(enc_cmd), "sigma": enc["sigma"]}
        truth = p("truth.png")
        truth_cmd = [a.wavamr, "render", vol, "-o", truth, "--method", "uniform"] + VIEW + TF[field] + common
        gt = timed(truth_cmd, a.repeat)
        out["truth"] = {"command": " ".join(truth_cmd), "seconds_render": gt["seconds_render"],
                        "cpu_seconds_render": gt["cpu_seconds_render"], "samples": gt["samples"]}
        for i, (name, extra) in enumerate(AMR_SETTINGS):
            img = p("amr%d.png" % i)
            cmd = [a.wavamr, "render", wlt, "-o", img, "--method", "amr"] + extra + VIEW + TF[field] + common
            r = timed(cmd, a.repeat)
            row = {"name": name, "n": a.n, "command": " ".join(cmd), "image": img, **compare(a, truth, img)}
            for k in ["seconds", "seconds_setup", "seconds_render", "cpu_seconds_render", "samples", "leaves", "hanging_leaves",
                      "hanging_terms", "leaf_lookups", "structure_bytes", "peak_rss_bytes"]:
                row[k] = r[k]
            out["amr"].append(row)
            print("%s %d %-32s render %6.3f s (cpu %6.3f) setup %5.2f s samples %9d PSNR %6.2f dB" % (
                field, a.n, name, r["seconds_render"], r["cpu_seconds_render"], r["seconds_setup"], r["samples"],
                row["psnr_db"] or float("inf")), flush=True)
        for n in [int(x) for x in a.vtk_n.split(",") if x]:
            p, vol, wlt, enc_cmd, enc = field_files(a, field, n)
            vtu = p("eps%s_tetra.vtu" % a.eps)
            conv_cmd = [a.wavamr, "convert", wlt, "-o", vtu, "--cells", "tetra", "--json"]
            conv = run(conv_cmd)
            truth = p("truth.png")
            run([a.wavamr, "render", vol, "-o", truth, "--method", "uniform"] + VIEW + TF[field] + common)
            img = p("amr.png")
            amr_cmd = [a.wavamr, "render", wlt, "-o", img, "--method", "amr"] + VIEW + TF[field] + common
            r = timed(amr_cmd, a.repeat)
            out["vtk"].append({"mapper": "wavamr amr", "n": n, "command": " ".join(amr_cmd), "seconds": r["seconds_render"],
                               "cpu_seconds": r["cpu_seconds_render"], **compare(a, truth, img)})
            tf_args = []
            for k in range(0, len(TF[field]), 2):
                tf_args += [TF[field][k], TF[field][k + 1]]
            for mapper in a.vtk_mappers.split(","):
                png = p("vtk_%s.png" % mapper)
                cmd = ["xvfb-run", "-a", "/usr/bin/python3", os.path.join(ROOT, "scripts", "report", "vtk_render.py"), vtu, png,
                       "--mapper", mapper, "--size", "500x500", "--azimuth", "30", "--elevation", "20", "--reference", vol,
                       "--wavamr", a.wavamr] + tf_args
                row = {"mapper": mapper, "n": n, "cells": conv["cells"], "command": " ".join(cmd)}
                try:
                    res = subprocess.run(cmd, capture_output=True, text=True, timeout=a.vtk_timeout)
                    if res.returncode != 0:
                        row["failed"] = res.stderr.strip()[-400:]
                    else:
                        j = json.loads(res.stdout.strip().splitlines()[-1])
                        row.update({k: j[k] for k in ["seconds", "cpu_seconds", "seconds_second", "psnr_db", "ssim", "max_abs_diff"]})
                except subprocess.TimeoutExpired:
                    row["failed"] = "timed out after %g s" % a.vtk_timeout
                out["vtk"].append(row)
                print("%s %d vtk %-10s %s" % (field, n, mapper, json.dumps({k: v for k, v in row.items() if k != "command"})), flush=True)
        results["fields"][field] = out
    results["load_average_1min_after"] = load()
    with open(a.out, "w") as f:
        json.dump(results, f, indent=1)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
