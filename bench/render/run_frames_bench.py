#!/usr/bin/python3
"""Per-frame render benchmark of issue 13 (not a test): seconds per frame and
PSNR against the ground truth, a baseline wavamr (main's binary) against this
one, and VTK's unstructured-grid mappers on the same mesh, camera and
transfer function.

Per case (field, n, eps; fields from make_fields.py, views and transfer
functions as run_render_bench.py: 500x500, azimuth 30, elevation 20):
  - encode with the baseline, truth = `render --method uniform` on the volume;
  - per method (amr, wavelet): the baseline's single render (seconds_render:
    the frame without reading and set-up) and this binary's turntable
    `--frames N --orbit DEG` (frame 0 is the baseline's view: the PNGs are
    compared byte for byte and both against the truth);
  - VTK: `convert --cells tetra`, scripts/report/vtk_render.py under xvfb-run
    (seconds of the first Render and of a second one after a 5 degree turn).
Writes --out with the machine, the load average and every command.

Usage: run_frames_bench.py --baseline /work/main/build/converter/wavamr
         [--wavamr build/converter/wavamr] [--cases convection:256:1e-2,hydrogen:128:1e-2]
         [--frames 5] [--orbit 20] [--threads 2] [--vtk-mappers projected,raycast,zsweep] [--work DIR]"""
import argparse
import datetime
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from run_render_bench import TF, VIEW, load, machine  # noqa: E402


def run(cmd, timeout=None):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(cmd), r.stderr[-600:]))
    return json.loads(r.stdout.strip().splitlines()[-1]) if r.stdout.strip() else {}


def compare(wavamr, a, b):
    c = run([wavamr, "compare", a, b, "--json"])
    return {"psnr_db": c["psnr_db"], "ssim": c["ssim"], "identical": c["identical"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wavamr", default=os.path.join(ROOT, "build", "converter", "wavamr"))
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--cases", default="convection:256:1e-2,hydrogen:128:1e-2")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--orbit", type=float, default=20)
    ap.add_argument("--threads", default="2")
    ap.add_argument("--vtk-mappers", default="projected,raycast,zsweep")
    ap.add_argument("--vtk-timeout", type=float, default=900)
    ap.add_argument("--work", default="/tmp/wavamr_frames_bench")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "render_frames.json"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    common = ["--threads", a.threads, "--json"]
    res = {"benchmark": "render_frames", "threads": int(a.threads), "frames": a.frames, "orbit": a.orbit,
           "date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
           "load_average_1min_before": load(), "baseline": a.baseline, "wavamr": a.wavamr, "cases": []}
    for case in a.cases.split(","):
        field, n, eps = case.split(":")
        p = lambda name: os.path.join(a.work, "%s%s_%s" % (field, n, name))
        vol, wlt = p("volume.npy"), p("eps%s.wlt.h5" % eps)
        if not os.path.exists(vol):
            subprocess.run([sys.executable, os.path.join(HERE, "make_fields.py"), field, n, vol], check=True)
        run([a.baseline, "encode", vol, "-o", wlt, "--eps", eps, "--json"] + (["--periodic", "xz"] if field == "convection" else []))
        truth = p("truth.png")
        run([a.baseline, "render", vol, "-o", truth, "--method", "uniform"] + VIEW + TF[field] + common)
        out = {"field": field, "n": int(n), "eps": float(eps), "methods": [], "vtk": []}
        for method in ["amr", "wavelet"]:
            base_png, new_png = p("%s_base.png" % method), p("%s_new.png" % method)
            bcmd = [a.baseline, "render", wlt, "-o", base_png, "--method", method] + VIEW + TF[field] + common
            b = run(bcmd)
            ncmd = [a.wavamr, "render", wlt, "-o", new_png, "--method", method, "--frames", str(a.frames), "--orbit",
                    str(a.orbit)] + VIEW + TF[field] + common
            r = run(ncmd)
            frame0 = r["frame_files"][0]
            row = {"method": method, "baseline_command": " ".join(bcmd), "command": " ".join(ncmd),
                   "baseline_seconds_render": b["seconds_render"], "baseline_cpu_seconds_render": b["cpu_seconds_render"],
                   "baseline_samples": b["samples"], "baseline_setup": b["seconds_setup"],
                   "seconds_setup": r["seconds_setup"], "seconds_per_frame": r["seconds_per_frame"],
                   "cpu_seconds_per_frame": r["cpu_seconds_per_frame"], "seconds_frame_rest_mean": r["seconds_frame_rest_mean"],
                   "cpu_seconds_frame_rest_mean": r["cpu_seconds_frame_rest_mean"], "samples": r["samples"],
                   "skipped_samples": r["skipped_samples"],
                   "baseline_vs_truth": compare(a.baseline, truth, base_png), "new_vs_truth": compare(a.baseline, truth, frame0),
                   "new_vs_baseline": compare(a.baseline, base_png, frame0)}
            out["methods"].append(row)
            print("%s %s %s: baseline %.3f s (cpu %.3f), new first %.3f rest %.3f s (cpu %.3f), PSNR %.2f -> %.2f dB, identical %s" % (
                field, n, method, b["seconds_render"], b["cpu_seconds_render"], r["seconds_first_frame"], r["seconds_frame_rest_mean"],
                r["cpu_seconds_frame_rest_mean"], row["baseline_vs_truth"]["psnr_db"], row["new_vs_truth"]["psnr_db"],
                row["new_vs_baseline"]["identical"]), flush=True)
        if a.vtk_mappers:
            vtu = p("eps%s_tetra.vtu" % eps)
            conv = run([a.baseline, "convert", wlt, "-o", vtu, "--cells", "tetra", "--json"])
            tf_args = list(TF[field])
            for mapper in a.vtk_mappers.split(","):
                png = p("vtk_%s.png" % mapper)
                cmd = ["xvfb-run", "-a", "/usr/bin/python3", os.path.join(ROOT, "scripts", "report", "vtk_render.py"), vtu, png,
                       "--mapper", mapper, "--size", "500x500", "--azimuth", "30", "--elevation", "20", "--reference", vol,
                       "--wavamr", a.baseline] + tf_args
                row = {"mapper": mapper, "cells": conv.get("cells"), "command": " ".join(cmd)}
                try:
                    r = subprocess.run(cmd, capture_output=True, text=True, timeout=a.vtk_timeout)
                    if r.returncode != 0:
                        row["failed"] = r.stderr.strip()[-400:]
                    else:
                        j = json.loads(r.stdout.strip().splitlines()[-1])
                        row.update({k: j.get(k) for k in ["seconds", "cpu_seconds", "seconds_second", "psnr_db", "ssim"]})
                except subprocess.TimeoutExpired:
                    row["failed"] = "timed out after %g s" % a.vtk_timeout
                out["vtk"].append(row)
                print("%s %s vtk %s %s" % (field, n, mapper, json.dumps({k: v for k, v in row.items() if k != "command"})), flush=True)
        res["cases"].append(out)
    res["load_average_1min_after"] = load()
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
