#!/usr/bin/python3
"""Rate against error, ours and ZFP's (issue 16): bits per value of the
*.wlt.h5 (version 3, coded and progressive; versions 2 and 1 beside it) and of ZFP 1.0's
fixed-accuracy mode at the same maximum error, and at the same PSNR, on the
shared volumes and the samples, at eps 1e-4..1e-1; encode and decode
throughput (MB/s of float32 input) of both.

For each input and eps:
  ours   `wavamr encode IN --eps E --check --json` (max and RMS error of what the
         file holds: the quantised details), then the same without --check for
         the time, and `wavamr decode` for the decode time;
  v2, v1 the same with --format-version 2 (coded, not progressive) and 1 (the
         layout before issue 16);
  prefix one version-3 file at the smallest eps, read at each larger eps
         (`decode --eps E`: the prefix only): the bytes that read needs (from
         `info --json`'s bytes_per_eps), its max error and C, against the
         file `encode --eps E` writes;
  zfp    `zfp -f -3 X Y Z -a TOL` on the input as float32, TOL = our max error
         ("zfp_equal_max"; its own max error measured with numpy), and TOL
         searched (bisection on log TOL) for the largest whose PSNR is still
         >= ours ("zfp_equal_psnr").
PSNR = 20 log10(range / RMS error), range = max - min of the input.
Results go to bench/results/compress.json with the machine and the command.

usage: bench/compress/run_compress.py [--build DIR] [--eps 1e-4,1e-3,1e-2,1e-1] [--quant 0.5] [--tmp /tmp] [--quick]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from bench_machine import machine, timed  # noqa: E402

# The shared volumes: WAVAMR_SHARED_DATA (as the tests use it), else ../shared/data beside the checkout.
SHARED = os.path.join(os.environ.get("WAVAMR_SHARED_DATA") or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data"),
                      "volumes")


def inputs(tmp, wavamr, quick):
    """(name, path for wavamr, extra args, float32 array (z, y, x))."""
    out = []
    samples = [("hydrogen", 64), ("convection", 64), ("gaussian", 64)] if quick else \
        [("hydrogen", 64), ("hydrogen", 128), ("convection", 64), ("convection", 128), ("gaussian", 128)]
    for name, n in samples:
        p = os.path.join(tmp, "%s%d.npy" % (name, n))
        subprocess.run([wavamr, "sample", name, "-o", p, "--n", str(n)], check=True, capture_output=True)
        out.append(("%s %d^3 (sample)" % (name, n), p, [], np.load(p).astype(np.float32)))
    for fname, dims, dtype in [("ironProt_68x68x68_uint8.raw", (68, 68, 68), "uint8"),
                               ("headsq_quarter_64x64x93_int16le.raw", (64, 64, 93), "int16")]:
        p = os.path.join(SHARED, fname)
        if not os.path.exists(p):
            continue
        a = np.fromfile(p, dtype=np.dtype(dtype).newbyteorder("<")).reshape(dims[2], dims[1], dims[0]).astype(np.float32)
        out.append((fname.split("_")[0] + " %dx%dx%d (%s, vtk-data)" % (dims + (dtype,)), p,
                    ["--dims", "%d,%d,%d" % dims, "--dtype", dtype], a))
    return out


def psnr(rng, rms):
    return float("inf") if rms == 0 else 20 * math.log10(rng / rms)


def zfp_run(raw, dims, tol, tmp, ref):
    z = os.path.join(tmp, "z.zfp")
    back = os.path.join(tmp, "z.raw")
    t0 = time.perf_counter()
    subprocess.run(["zfp", "-f", "-3", str(dims[0]), str(dims[1]), str(dims[2]), "-a", repr(tol), "-i", raw, "-z", z],
                   check=True, capture_output=True)
    t1 = time.perf_counter()
    subprocess.run(["zfp", "-f", "-3", str(dims[0]), str(dims[1]), str(dims[2]), "-a", repr(tol), "-z", z, "-o", back],
                   check=True, capture_output=True)
    t2 = time.perf_counter()
    b = np.fromfile(back, dtype=np.float32).reshape(ref.shape).astype(np.float64)
    err = np.abs(b - ref)
    n = ref.size
    return {"tolerance": tol, "bytes": os.path.getsize(z), "bits_per_value": os.path.getsize(z) * 8.0 / n,
            "max_error": float(err.max()), "rms_error": float(np.sqrt((err ** 2).mean())),
            "seconds_compress": t1 - t0, "seconds_decompress": t2 - t1}


def ours(wavamr, path, extra, eps, out, tmp, version, quant, n):
    base = [wavamr, "encode", path, "-o", out, "--eps", repr(eps), "--format-version", str(version), "--quant", repr(quant), "--json"] + extra
    chk = timed(base + ["--check"])
    if chk["exit"] != 0:
        return {"failed": chk.get("stderr")}
    j = chk["json"]
    t = timed(base)
    back = os.path.join(tmp, "back.npy")
    d = timed([wavamr, "decode", out, "-o", back])
    return {"bytes": j["bytes"], "bits_per_value": j["bytes"] * 8.0 / n, "max_error": j["max_error"], "rms_error": j["rms_error"],
            "error_over_eps_norm": j["error_over_eps_norm"], "points_kept": j["points_kept"], "quant_step": j.get("quant_step"),
            "seconds_encode": t["json"]["seconds_encode"] + t["json"]["seconds_write"], "wall_seconds_encode": t["wall_seconds"],
            "wall_seconds_decode": d["wall_seconds"]}


def prefix_run(wavamr, path, extra, eps_list, tmp, quant, ref, name):
    """One version-3 file at the smallest eps, read at each eps of the list."""
    out = os.path.join(tmp, "p.wlt.h5")
    e0 = min(eps_list)
    subprocess.run([wavamr, "encode", path, "-o", out, "--eps", repr(e0), "--quant", repr(quant)] + extra, check=True, capture_output=True)
    info = json.loads(subprocess.run([wavamr, "info", out, "--json"], check=True, capture_output=True, text=True).stdout)
    table = info["bytes_per_eps"]
    norm = float(np.abs(ref).max())
    res = {"field": name, "file_eps": e0, "file_bytes": info["bytes"], "bytes_per_eps": table, "reads": []}
    for eps in sorted(eps_list):
        back = os.path.join(tmp, "pb.npy")
        d = timed([wavamr, "decode", out, "-o", back, "--eps", repr(eps), "--dtype", "float64", "--json"])
        b = np.load(back)
        err = float(np.abs(b - ref).max())
        row = next(r for r in table if r["eps"] <= eps) if eps > e0 else table[-1]
        direct = os.path.join(tmp, "pd.wlt.h5")
        subprocess.run([wavamr, "encode", path, "-o", direct, "--eps", repr(eps), "--quant", repr(quant)] + extra, check=True, capture_output=True)
        r = {"eps": eps, "prefix_eps": d["json"]["eps"], "bytes_needed": row["bytes"], "code_bytes_read": d["json"]["code_bytes_read"],
             "max_error": err, "C": err / (eps * norm), "bound": row["max_error_bound"], "direct_bytes": os.path.getsize(direct)}
        res["reads"].append(r)
        print("%-40s prefix at eps %-6g (prefix eps %g): %8d bytes (direct encode %8d), C=%.2f, bound %.3g" % (
            name, eps, r["prefix_eps"], r["bytes_needed"], r["direct_bytes"], r["C"], r["bound"]), flush=True)
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--eps", default="1e-4,1e-3,1e-2,1e-1")
    ap.add_argument("--quant", type=float, default=0.5)
    ap.add_argument("--tmp", default="/tmp")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "compress.json"))
    a = ap.parse_args()
    wavamr = os.path.join(a.build, "converter", "wavamr")
    tmp = tempfile.mkdtemp(dir=a.tmp, prefix="wavamr_compress_")
    rows, prefixes = [], []
    try:
        for name, path, extra, arr in inputs(tmp, wavamr, a.quick):
            ref = arr.astype(np.float64)
            dims = (arr.shape[2], arr.shape[1], arr.shape[0])
            raw = os.path.join(tmp, "in.raw")
            arr.tofile(raw)
            rng = float(ref.max() - ref.min())
            mb = arr.size * 4 / 1e6
            for eps in [float(e) for e in a.eps.split(",")]:
                row = {"field": name, "dims": dims, "eps": eps, "range": rng}
                o2 = ours(wavamr, path, extra, eps, os.path.join(tmp, "o.wlt.h5"), tmp, 3, a.quant, arr.size)
                ov2 = ours(wavamr, path, extra, eps, os.path.join(tmp, "o2.wlt.h5"), tmp, 2, a.quant, arr.size)
                o1 = ours(wavamr, path, extra, eps, os.path.join(tmp, "o1.wlt.h5"), tmp, 1, 0.0, arr.size)
                row["ours"], row["v2"], row["v1"] = o2, ov2, o1
                if "failed" not in ov2:
                    ov2["encode_mb_s"] = mb / ov2["seconds_encode"]
                if "failed" in o2:
                    rows.append(row)
                    continue
                o2["psnr"] = psnr(rng, o2["rms_error"])
                o2["encode_mb_s"] = mb / o2["seconds_encode"]
                o2["decode_mb_s_wall"] = mb / o2["wall_seconds_decode"]
                if "failed" not in o1:
                    o1["encode_mb_s"] = mb / o1["seconds_encode"]
                zm = zfp_run(raw, dims, max(o2["max_error"], 1e-30), tmp, ref)
                zm["psnr"] = psnr(rng, zm["rms_error"])
                zm["compress_mb_s_wall"] = mb / zm["seconds_compress"]
                zm["decompress_mb_s_wall"] = mb / zm["seconds_decompress"]
                row["zfp_equal_max"] = zm
                # Equal PSNR: the largest tolerance whose PSNR is still >= ours.
                lo, hi = math.log(max(o2["max_error"], 1e-30)) - 8, math.log(max(o2["max_error"], 1e-30)) + 6
                best = None
                for _ in range(14):
                    mid = 0.5 * (lo + hi)
                    z = zfp_run(raw, dims, math.exp(mid), tmp, ref)
                    z["psnr"] = psnr(rng, z["rms_error"])
                    if z["psnr"] >= o2["psnr"]:
                        best, lo = z, mid
                    else:
                        hi = mid
                row["zfp_equal_psnr"] = best
                row["zfp_over_ours_equal_max"] = zm["bytes"] / o2["bytes"]
                if best:
                    row["zfp_over_ours_equal_psnr"] = best["bytes"] / o2["bytes"]
                print("%-40s eps %-6g ours %6.3f b/v (C=%.2f, PSNR %.1f)  v1 %6.3f  zfp@max %6.3f (x%.2f)  zfp@psnr %s" % (
                    name, eps, o2["bits_per_value"], o2["error_over_eps_norm"], o2["psnr"], o1.get("bits_per_value", float("nan")),
                    zm["bits_per_value"], row["zfp_over_ours_equal_max"],
                    "%.3f (x%.2f)" % (best["bits_per_value"], row["zfp_over_ours_equal_psnr"]) if best else "-"), flush=True)
                rows.append(row)
            prefixes.append(prefix_run(wavamr, path, extra, [float(e) for e in a.eps.split(",")], tmp, a.quant, ref, name))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    res = {"command": " ".join(sys.argv), "machine": machine(), "quant": a.quant, "rows": rows, "prefixes": prefixes}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
