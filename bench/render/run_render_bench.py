#!/usr/bin/python3
"""Render benchmark (not a test): 500x500 images of 256^3 fields at eps 1e-2.

For each field (hydrogen, convection; see make_fields.py): encode at eps,
render the ground truth (--method uniform on the original volume), then the
wavelet method in several settings and the uniform method on the decoded
field; compare each image with the ground truth (PSNR, SSIM) and record wall
and CPU seconds (best of --repeat runs), samples and wavelets summed.
Writes bench/results/render_<field>.json with the machine and the commands.

Usage: run_render_bench.py [--wavamr BUILD/converter/wavamr] [--n 256] [--threads 2]
                           [--work DIR] [--repeat 3] [--fields hydrogen,convection]"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

VIEW = ["--azimuth", "30", "--elevation", "20", "--size", "500x500"]
TF = {"hydrogen": ["--tf", "viridis:linear", "--range", "0,0.25", "--density", "30"],
      "convection": ["--tf", os.path.join(HERE, "convection_tf.json")]}

# name, extra arguments of `wavamr render FIELD.wlt.h5`
WAVELET_SETTINGS = [
    ("wavelet exact", []),
    ("wavelet exact, step 1", ["--step", "1"]),
    ("wavelet scaling cutoff 2, exact wavelets, step 1", ["--scaling-cutoff", "2", "--step", "1"]),
    ("wavelet exact, step 1, coarse 32", ["--step", "1", "--coarse", "32"]),
    ("wavelet exact, step 1, coarse 128", ["--step", "1", "--coarse", "128"]),
    ("wavelet cutoffs 1/2 (paper)", ["--scaling-cutoff", "1", "--wavelet-cutoff", "2"]),
    ("wavelet cutoffs 2/2", ["--scaling-cutoff", "2", "--wavelet-cutoff", "2"]),
    ("wavelet exact, fixed fine step", ["--fixed-step"]),
]
# The screen-space rule is measured on the goal setting (exact, step 1).
SCREEN_SPACE_BASE = ["--step", "1"]


def machine():
    info = {"platform": platform.platform(), "cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return info


def load():
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def timed(cmd, repeat):
    """Best wall time of `repeat` runs; the figures of that run."""
    best = None
    for _ in range(repeat):
        j = run(cmd)
        if best is None or j["seconds_render"] < best["seconds_render"]:
            best = j
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wavamr", default=os.path.join(ROOT, "build", "converter", "wavamr"))
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--eps", default="1e-2")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--work", default="/tmp/wavamr_render_bench")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fields", default="hydrogen,convection")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    os.makedirs(a.out, exist_ok=True)
    W = a.wavamr
    common = ["--threads", a.threads, "--json"]
    for field in a.fields.split(","):
        p = lambda name: os.path.join(a.work, "%s%d_%s" % (field, a.n, name))
        vol, wlt = p("volume.npy"), p("eps%s.wlt.h5" % a.eps)
        if not os.path.exists(vol):
            subprocess.run([sys.executable, os.path.join(HERE, "make_fields.py"), field, str(a.n), vol], check=True)
        enc_cmd = [W, "encode", vol, "-o", wlt, "--eps", a.eps, "--json"] + (["--periodic", "xz"] if field == "convection" else [])
        enc = run(enc_cmd)
        truth = p("truth.png")
        truth_cmd = [W, "render", vol, "-o", truth, "--method", "uniform"] + VIEW + TF[field] + common
        rows = []
        load0 = load()
        gt = timed(truth_cmd, a.repeat)
        rows.append({"name": "uniform, original volume (ground truth)", "command": " ".join(truth_cmd), "render": gt})
        settings = [("uniform, decoded field", [wlt, "--method", "uniform"])] + [(n, [wlt] + x) for n, x in WAVELET_SETTINGS]
        for i, (name, args) in enumerate(settings):
            img = p("img%d.png" % i)
            cmd = [W, "render"] + args + ["-o", img] + VIEW + TF[field] + common
            r = timed(cmd, a.repeat)
            c = run([W, "compare", truth, img, "--json", "--diff", p("diff%d.png" % i)])
            rows.append({"name": name, "command": " ".join(cmd), "render": r, "image": img,
                         "psnr_db": c["psnr_db"], "ssim": c["ssim"], "max_abs_diff": c["max_abs_diff"],
                         "differing_share": c["differing_share"]})
            print("%-45s %6.3f s (cpu %6.3f) setup %5.2f s  samples %9d  wavelets %10s  PSNR %6.2f dB  SSIM %.4f" % (
                name, r["seconds_render"], r["cpu_seconds_render"], r["seconds_setup"], r["samples"],
                r.get("wavelets_summed", "-"), c["psnr_db"] or float("inf"), c["ssim"]), flush=True)
        # Screen space at a small image, where the rule skips levels.
        small = []
        for size in ["500x500", "128x128", "64x64"]:
            view = ["--azimuth", "30", "--elevation", "20", "--size", size]
            t = p("truth_%s.png" % size)
            run([W, "render", vol, "-o", t, "--method", "uniform"] + view + TF[field] + common)
            for px in [0, 1, 2, 4, 8]:
                img = p("ss_%s_%d.png" % (size, px))
                extra = ["--screen-space", "--screen-space-pixels", str(px)] if px else []
                cmd = [W, "render", wlt, "-o", img] + SCREEN_SPACE_BASE + extra + view + TF[field] + common
                r = timed(cmd, a.repeat)
                c = run([W, "compare", t, img, "--json"])
                small.append({"size": size, "screen_space_pixels": px, "command": " ".join(cmd), "seconds_render": r["seconds_render"],
                              "cpu_seconds_render": r["cpu_seconds_render"], "samples": r["samples"],
                              "wavelets_summed": r["wavelets_summed"], "wavelets_skipped": r["wavelets_skipped"],
                              "psnr_db": c["psnr_db"], "ssim": c["ssim"]})
                print("  screen space %-7s P=%-2d %6.3f s  samples %8d  summed %9d  skipped %9d  PSNR %6.2f" % (
                    size, px, r["seconds_render"], r["samples"], r["wavelets_summed"], r["wavelets_skipped"],
                    c["psnr_db"] or float("inf")), flush=True)
        result = {
            "benchmark": "render", "field": field, "n": a.n, "eps": float(a.eps), "threads": int(a.threads),
            "date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
            "load_average_1min": {"before": load0, "after": load()},
            "note": "seconds_render: best wall time of %d runs; cpu_seconds_render: CPU time of all threads in that run "
                    "(on a shared machine wall time is inflated by other work; cpu/threads is the idle-machine estimate)" % a.repeat,
            "encode": {"command": " ".join(enc_cmd), "sigma": enc["sigma"], "details_per_level": enc["details_per_level"],
                       "seconds": enc["seconds"]},
            "renders": rows, "screen_space": small,
        }
        out = os.path.join(a.out, "render_%s%d.json" % (field, a.n))
        with open(out, "w") as f:
            json.dump(result, f, indent=1)
        print("wrote", out)


if __name__ == "__main__":
    main()
