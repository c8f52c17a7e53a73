#!/usr/bin/python3
"""Out-of-core encode (issue 11, item 3): time and peak RSS of `wavamr encode`
on a float32 .npy volume, streamed by planes (the default) and read whole
(--in-memory), side by side in one run, for each size N in --sizes (N^3);
and the streamed encode with --check (its error computed plane by plane).

The volume: a smooth analytic field (a sine-cosine background and a Gaussian
bump) plus a little uniform noise (1e-4 of the range, below eps = 1e-3 so the
kept details follow the features), written plane by plane with numpy to a
temporary folder (--tmp, default /tmp) and deleted after. The in-memory path
is skipped where its preflight predicts more than --memory-cap (default 20 GB:
a 1024^3 volume needs ~29 GB that way). Where both ran, the two *.wlt.h5 are
compared byte for byte ("same_bytes").

Peak RSS is the kernel's (/usr/bin/time -f %M) beside the tool's own
peak_rss_bytes and its preflight predicted_peak_bytes. Results go to
bench/results/encode.json with the machine and the command.

usage: bench/encode/run_encode.py [--build DIR] [--sizes 256,512,1024] [--eps 1e-3] [--order 4] [--tmp /tmp]
"""
import argparse
import filecmp
import json
import os
import shutil
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from bench_machine import machine, timed  # noqa: E402


def write_volume(path: str, n: int, seed: int = 0) -> None:
    """N^3 float32 .npy, shape (n, n, n), written one z-plane at a time."""
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, n)
    X, Y = x[None, :], x[:, None]
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": "<f4", "fortran_order": False, "shape": (n, n, n)})
        for k in range(n):
            z = x[k]
            plane = (np.sin(2 * np.pi * X) * np.cos(3 * Y + z) +
                     np.exp(-((X - 0.7) ** 2 + (Y - 0.3) ** 2 + (z - 0.6) ** 2) / 0.01) +
                     rng.uniform(-1e-4, 1e-4, (n, n)))
            f.write(plane.astype("<f4").tobytes())


def encode_case(wavamr: str, src: str, out: str, args: argparse.Namespace, extra: list) -> dict:
    cmd = [wavamr, "encode", src, "-o", out, "--order", str(args.order), "--eps", str(args.eps), "--json"] + extra
    r = timed(cmd)
    case = {"command": " ".join(["wavamr"] + cmd[1:]), "exit": r["exit"], "wall_seconds": r["wall_seconds"],
            "kernel_peak_rss_bytes": r["kernel_peak_rss_bytes"]}
    j = r.get("json") or {}
    for k in ("encode_path", "seconds", "seconds_read", "seconds_encode", "seconds_write", "seconds_check", "peak_rss_bytes",
              "predicted_peak_bytes", "points_kept", "sigma", "bytes", "padded_dims", "max_error", "rms_error", "error_over_eps_norm"):
        if k in j:
            case[k] = j[k]
    if "stderr" in r:
        case["stderr"] = r["stderr"]
    return case


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--sizes", default="256,512,1024")
    ap.add_argument("--eps", type=float, default=1e-3)
    ap.add_argument("--order", type=int, default=4)
    ap.add_argument("--tmp", default="/tmp")
    ap.add_argument("--memory-cap", type=float, default=20e9, help="skip --in-memory where predicted above this (bytes)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "encode.json"))
    args = ap.parse_args()
    wavamr = os.path.join(args.build, "converter", "wavamr")
    result = {"command": " ".join(["bench/encode/run_encode.py"] + sys.argv[1:]), "machine": machine(),
              "eps": args.eps, "order": args.order, "cases": []}
    tmp = tempfile.mkdtemp(prefix="wavamr_encode_", dir=args.tmp)
    try:
        for n in [int(s) for s in args.sizes.split(",")]:
            src = os.path.join(tmp, f"u{n}.npy")
            t0 = time.time()
            write_volume(src, n)
            row = {"n": n, "input_bytes": os.path.getsize(src), "seconds_write_input": round(time.time() - t0, 1)}
            print(f"N={n}: input {row['input_bytes'] / 1e9:.2f} GB", file=sys.stderr)
            row["stream"] = encode_case(wavamr, src, os.path.join(tmp, "s.wlt.h5"), args, [])
            # --check streamed too: the error plane by plane, no dense copy.
            row["stream_check"] = encode_case(wavamr, src, os.path.join(tmp, "c.wlt.h5"), args, ["--check"])
            # The in-memory path where it fits: its preflight (--max-memory at the
            # cap) refuses it before the volume is read otherwise.
            mem = encode_case(wavamr, src, os.path.join(tmp, "m.wlt.h5"), args, ["--in-memory", "--max-memory", str(int(args.memory_cap))])
            if mem["exit"] == 0:
                row["memory"] = mem
                row["same_bytes"] = filecmp.cmp(os.path.join(tmp, "s.wlt.h5"), os.path.join(tmp, "m.wlt.h5"), shallow=False)
            else:
                row["memory"] = {"skipped": "predicted above --memory-cap", "stderr": mem.get("stderr")}
            for name in ("s.wlt.h5", "m.wlt.h5", "c.wlt.h5"):
                if os.path.exists(os.path.join(tmp, name)):
                    os.remove(os.path.join(tmp, name))
            os.remove(src)
            s, c = row["stream"], row["stream_check"]
            print(f"  stream {s['wall_seconds']:.1f} s {s['kernel_peak_rss_bytes'] / 1e9:.2f} GB"
                  f"; with --check {c['wall_seconds']:.1f} s {c['kernel_peak_rss_bytes'] / 1e9:.2f} GB"
                  + (f"; memory {row['memory']['wall_seconds']:.1f} s {row['memory']['kernel_peak_rss_bytes'] / 1e9:.2f} GB"
                     f"; same bytes {row['same_bytes']}" if "same_bytes" in row else "; memory skipped"), file=sys.stderr)
            result["cases"].append(row)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(result, f, indent=1)
    print(args.out, file=sys.stderr)


if __name__ == "__main__":
    main()
