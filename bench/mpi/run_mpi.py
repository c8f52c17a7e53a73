#!/usr/bin/python3
"""Strong scaling of wavamr-mpi on synthetic WABBIT files (issue 12's benchmark).

usage: run_mpi.py WAVAMR WAVAMR_MPI WORKDIR [--levels 7 8] [--ranks 1 2] [--cells voxel] [--threads T] [--out bench/results/mpi.json]

For each level J: `wavamr sample wabbit-shell --level J --bs 16 --radius 0.1
--width 0.002` (the files of bench/sparse), then in one run, side by side:
- the serial `wavamr convert F -o s.vtkhdf --cells C` (the kernel's peak by
  /usr/bin/time -f %M, WAVAMR_KEEP_PEAK=1);
- `mpirun -np P /usr/bin/time -f %M wavamr-mpi convert F -o p.vtkhdf --cells C
  --json` for each P: every rank's kernel peak, and the tool's own per-rank
  figures (seconds per stage, bytes read and written, VmHWM).
Writes the records to --out: seconds, peaks, parallel efficiency T(1)/(P T(P))
and the peak per rank against the serial peak / P.
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time

MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]


def kernel_peaks(stderr):
    return [int(x) * 1024 for x in re.findall(r"^PEAK (\d+)$", stderr, re.M)]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("wavamr")
    p.add_argument("wavamr_mpi")
    p.add_argument("work")
    p.add_argument("--levels", type=int, nargs="+", default=[7])
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--cells", default="voxel")
    p.add_argument("--compression", default="zlib")
    p.add_argument("--threads", type=int, default=0, help="threads per process, serial and per rank (0: all cores)")
    p.add_argument("--skip-serial", action="store_true", help="no serial wavamr run (the peaks are compared with P = 1's)")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    env = dict(os.environ, WAVAMR_KEEP_PEAK="1")
    records = []
    for J in a.levels:
        src = os.path.join(a.work, "shell_J%d.h5" % J)
        if not os.path.exists(src):
            subprocess.run([a.wavamr, "sample", "wabbit-shell", "--level", str(J), "--bs", "16", "--radius", "0.1", "--width", "0.002",
                            "-o", src], check=True, capture_output=True)
        rec = {"level": J, "threads": a.threads, "file_bytes": os.path.getsize(src), "cells": a.cells, "compression": a.compression, "runs": []}
        out = os.path.join(a.work, "s.vtkhdf")
        t = time.time()
        r = None if a.skip_serial else subprocess.run(["/usr/bin/time", "-f", "PEAK %M", a.wavamr, "convert", src, "-o", out, "--cells", a.cells,
                            "--compression", a.compression, "--threads", str(a.threads), "--json"], capture_output=True, text=True, env=env)
        if r is not None and r.returncode != 0:
            sys.exit("serial convert failed: " + r.stderr[-2000:])
        j = json.loads(r.stdout) if r else None
        if r is None:
            rec["serial"] = None
        else:
            rec["serial"] = {"seconds": time.time() - t, "seconds_tool": j["seconds"], "kernel_peak_bytes": kernel_peaks(r.stderr)[0],
                             "cells_written": j["cells"], "bytes": j["bytes"], "blocks": j["solver"]["blocks"]}
            print("J=%d serial: %.1f s, peak %.0f MB, %d cells" % (J, rec["serial"]["seconds"], rec["serial"]["kernel_peak_bytes"] / 1e6, j["cells"]),
                  flush=True)
            os.remove(out)
        for P in a.ranks:
            out = os.path.join(a.work, "p%d.vtkhdf" % P)
            t = time.time()
            r = subprocess.run(MPIRUN + ["-np", str(P), "/usr/bin/time", "-f", "PEAK %M", a.wavamr_mpi, "convert", src, "-o", out,
                                         "--cells", a.cells, "--compression", a.compression, "--threads", str(a.threads), "--json"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit("mpirun -np %d failed: %s" % (P, r.stderr[-2000:]))
            wall = time.time() - t
            j = json.loads(r.stdout[r.stdout.index("{"):])
            peaks = kernel_peaks(r.stderr)
            run = {"ranks": P, "seconds": wall, "seconds_tool": j["seconds"], "imbalance": j["imbalance"], "kernel_peak_bytes": peaks,
                   "kernel_peak_max": max(peaks), "kernel_peak_sum": sum(peaks), "bytes": j["bytes"], "per_rank": j["per_rank"],
                   "halo_bytes": j["halo_bytes"]}
            rec["runs"].append(run)
            print("J=%d P=%d: %.1f s (tool %.1f s), peaks %s MB, imbalance %.3f" % (J, P, wall, j["seconds"], [round(x / 1e6) for x in peaks],
                                                                                    j["imbalance"]), flush=True)
            os.remove(out)
        t1 = next((r["seconds_tool"] for r in rec["runs"] if r["ranks"] == 1), None)
        for run in rec["runs"]:
            if t1:
                run["efficiency"] = t1 / (run["ranks"] * run["seconds_tool"])
            base = rec["serial"]["kernel_peak_bytes"] if rec["serial"] else rec["runs"][0]["kernel_peak_max"]
            run["peak_over_serial_per_rank"] = run["kernel_peak_max"] / (base / run["ranks"])  # P = 1's peak without a serial run
        records.append(rec)
    result = {"machine": "%s, %d cores, %s" % (platform.processor() or platform.machine(), os.cpu_count(), platform.platform()),
              "command": " ".join(sys.argv), "date": time.strftime("%Y-%m-%d %H:%M"), "records": records}
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)
    print(json.dumps([{"J": r["level"], "serial_s": round(r["serial"]["seconds"], 1) if r["serial"] else None,
                       "runs": [(x["ranks"], round(x["seconds_tool"], 1), round(x.get("efficiency", 0), 2), round(x["kernel_peak_max"] / 1e6))
                                for x in r["runs"]]} for r in records]))


if __name__ == "__main__":
    main()
