#!/usr/bin/python3
"""Memory that follows the data (issue 11): time and peak RSS of `wavamr convert`
against the number of WABBIT blocks and against the effective resolution at a
fixed number of kept coefficients, with WABBIT's own converter beside it.

Part 1, blocks: synthetic WABBIT files (`wavamr sample wabbit-shell --level J
--bs 16 --radius 0.1 --width 0.002`: blocks refined to level J around a thin
spherical shell, 2:1 graded), J in
--levels; each converted to every --formats output. Beside it, on the same file
in the same run: WABBIT's `hdf2vtkhdf.py --vtkhdf` (adaptive-cfd/python-tools,
h5py + numpy under /usr/bin/python3) when --peer points at a checkout of it.

Part 2, resolution: `wavamr sample gaussian --n N --sparse` for N in --sizes (a
smooth field: no detail is kept past a fixed level, so the kept count stays the
same while the effective grid grows), each converted to every format.

Peak RSS is the kernel's (/usr/bin/time -f %M) beside the tool's own
peak_rss_bytes and its preflight predicted_peak_bytes. Results go to
bench/results/sparse.json with the machine and the command; --chart writes
docs/sparse_memory.png.

usage: bench/sparse/run_sparse.py [--build DIR] [--levels 4,5,6,7] [--sizes 512,2048,8192,16384]
       [--formats vtu,hdf5,vdb,htg] [--peer DIR] [--chart]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from bench_machine import machine, timed  # noqa: E402


def convert_case(wavamr: str, src: str, fmt: str, tmp: str, extra: list) -> dict:
    # FORMAT or FORMAT:VIA (e.g. hdf5:field runs --via field beside the default)
    ext, _, via = fmt.partition(":")
    out = os.path.join(tmp, "out." + ext)
    cmd = [wavamr, "convert", src, "-o", out, "--json"] + (["--cells", "voxel"] if ext == "vtu" else []) + (["--via", via] if via else []) + extra
    r = timed(cmd)
    case = {"format": fmt, "command": " ".join(cmd[1:]), "exit": r["exit"], "wall_seconds": r["wall_seconds"],
            "kernel_peak_rss_bytes": r["kernel_peak_rss_bytes"]}
    j = r.get("json") or {}
    for k in ("seconds", "seconds_read", "seconds_encode", "seconds_tree", "seconds_nodes", "seconds_values", "seconds_mesh",
              "seconds_write", "peak_rss_bytes", "predicted_peak_bytes", "predicted_peak_stage", "bytes", "amr_nodes", "leaf_cells",
              "cells", "mesh_bytes", "predicted_load_bytes", "via", "via_blocks_refused"):
        if k in j:
            case[k] = j[k]
    if "stderr" in r:
        case["stderr"] = r["stderr"]
    if os.path.exists(out):
        os.remove(out)
    return case


def peer_case(peer: str, src: str, tmp: str) -> dict:
    # hdf2vtkhdf.py reads every .h5 of a folder; give it a folder holding this one file.
    d = tempfile.mkdtemp(dir=tmp)
    link = os.path.join(d, "u_000000000000.h5")
    os.symlink(os.path.abspath(src), link)
    cmd = ["/usr/bin/python3", os.path.join(peer, "bin", "hdf2vtkhdf.py"), "--vtkhdf", "-i", link, "-o", os.path.join(d, "peer")]
    r = timed(cmd, cwd=d)
    outs = [f for f in os.listdir(d) if f.endswith(".vtkhdf")]
    case = {"format": "vtkhdf (hdf2vtkhdf.py)", "command": " ".join(cmd[1:]), "exit": r["exit"], "wall_seconds": r["wall_seconds"],
            "kernel_peak_rss_bytes": r["kernel_peak_rss_bytes"],
            "bytes": sum(os.path.getsize(os.path.join(d, f)) for f in outs)}
    if "stderr" in r:
        case["stderr"] = r["stderr"]
    subprocess.run(["rm", "-rf", d])
    return case


def chart(res: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    markers = {"vtu": "o", "hdf5": "s", "vdb": "^", "htg": "D", "vtkhdf (hdf2vtkhdf.py)": "x"}
    for part, col, xkey, xlabel in (("blocks", 0, "blocks", "WABBIT blocks (16^3 cells)"),
                                    ("resolution", 1, "effective_n", "effective resolution N (N^3 points)")):
        cases = res.get(part, [])
        fmts = sorted({c["format"] for r in cases for c in r["runs"]})
        for fmt in fmts:
            xs, ts, ms = [], [], []
            for r in cases:
                for c in r["runs"]:
                    if c["format"] == fmt and c["exit"] == 0:
                        xs.append(r[xkey])
                        ts.append(c["wall_seconds"])
                        ms.append(c["kernel_peak_rss_bytes"] / 2**20)
            if xs:
                via = {c.get("via") for r in cases for c in r["runs"] if c["format"] == fmt}
                label = fmt.replace(":field", " (through the field)") + (" (from the blocks)" if "blocks" in via else "")
                ax[0][col].plot(xs, ts, marker=markers.get(fmt, "."), label=label)
                ax[1][col].plot(xs, ms, marker=markers.get(fmt, "."), label=label)
        xs = [r[xkey] for r in cases]
        if part == "blocks":
            ax[1][col].plot(xs, [r["input_bytes"] * 2 / 2**20 for r in cases], "k--", label="2 x input file")
        else:
            # What one dense float64 array of the fine grid would take (the old exporters decoded into one).
            ax[1][col].plot(xs, [8.0 * (n + 1) ** 3 / 2**20 for n in xs], "k--", label="one dense float64 fine grid")
        for row in (0, 1):
            ax[row][col].set_xscale("log", base=2)
            ax[row][col].set_yscale("log")
            ax[row][col].set_xlabel(xlabel)
            ax[row][col].grid(True, which="both", alpha=0.3)
            ax[row][col].legend(fontsize=8)
        if part == "resolution":
            ax[0][col].set_yscale("linear")
            ax[0][col].set_ylim(0, max([c["wall_seconds"] for r in cases for c in r["runs"]] + [0.1]) * 1.6)
        ax[0][col].set_ylabel("wall seconds")
        ax[1][col].set_ylabel("peak RSS (MiB, kernel)")
    ax[0][0].set_title("against blocks (J = %s)" % ",".join(str(r["level"]) for r in res.get("blocks", [])))
    ax[0][1].set_title("against effective resolution, fixed kept coefficients")
    fig.suptitle("wavamr convert: time and memory follow the data (%s, %d cores)" % (res["machine"]["cpu"], res["machine"]["cores"]), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def table(res: dict) -> str:
    """Markdown tables of the recorded results (docs/results.md)."""
    out = ["| J | blocks | file MB | output | seconds | peak RSS MB (kernel) | peak / file | predicted / peak |",
           "|---|---|---|---|---|---|---|---|"]
    for r in res.get("blocks", []):
        peer = [c for c in r["runs"] if c["format"].startswith("vtkhdf")]
        for c in r["runs"]:
            if c["exit"] != 0:
                out.append("| %d | %d | %.1f | %s | failed (exit %d) | | | |" % (r["level"], r["blocks"], r["input_bytes"] / 1e6, c["format"], c["exit"]))
                continue
            ratio = ("%.2f" % (c["predicted_peak_bytes"] / c["kernel_peak_rss_bytes"])) if c.get("predicted_peak_bytes") else "-"
            speed = ""
            if peer and not c["format"].startswith("vtkhdf") and peer[0]["exit"] == 0:
                speed = " (%.2fx the peer's time)" % (c["wall_seconds"] / peer[0]["wall_seconds"])
            out.append("| %d | %d | %.1f | %s | %.2f%s | %.0f | %.2f | %s |" % (
                r["level"], r["blocks"], r["input_bytes"] / 1e6, c["format"] + (" (from the blocks)" if c.get("via") == "blocks" else ""),
                c["wall_seconds"], speed,
                c["kernel_peak_rss_bytes"] / 1e6, c["kernel_peak_rss_bytes"] / r["input_bytes"], ratio))
    out += ["", "| N (N^3 points) | kept details | output | seconds | peak RSS MB (kernel) | predicted / peak |", "|---|---|---|---|---|---|"]
    for r in res.get("resolution", []):
        for c in r["runs"]:
            ratio = ("%.2f" % (c["predicted_peak_bytes"] / c["kernel_peak_rss_bytes"])) if c.get("predicted_peak_bytes") else "-"
            out.append("| %d | %s | %s | %.2f | %.1f | %s |" % (r["effective_n"], r.get("details_kept", "?"), c["format"], c["wall_seconds"],
                                                                 c["kernel_peak_rss_bytes"] / 1e6, ratio))
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--levels", default="4,5,6,7")
    p.add_argument("--sizes", default="512,1024,2048,4096,8192,16384")
    p.add_argument("--formats", default="vtu,hdf5,vdb,htg", help="outputs; FORMAT:VIA adds --via VIA (e.g. hdf5:field)")
    p.add_argument("--gaussian-eps", type=float, default=3e-3)
    p.add_argument("--radius", type=float, default=0.1, help="wabbit-shell sphere radius (default 0.1: ~10^4 blocks at J = 7)")
    p.add_argument("--width", type=float, default=0.002, help="wabbit-shell shell width (default 0.002)")
    p.add_argument("--peer", default="", help="checkout of adaptive-cfd/python-tools (runs bin/hdf2vtkhdf.py beside us)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "sparse.json"))
    p.add_argument("--chart", action="store_true")
    p.add_argument("--from-json", action="store_true", help="only redraw the chart from --out")
    p.add_argument("--parts", default="blocks,resolution", help="which parts to run; the others are kept from --out")
    a = p.parse_args()
    if a.from_json:
        chart(json.load(open(a.out)), os.path.join(ROOT, "docs", "sparse_memory.png"))
        print(table(json.load(open(a.out))))
        return
    wavamr = os.path.join(a.build, "converter", "wavamr")
    fmts = [f for f in a.formats.split(",") if f]
    res = {"machine": machine(), "command": " ".join(["bench/sparse/run_sparse.py"] + sys.argv[1:]),
           "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "threads": a.threads, "blocks": [], "resolution": []}
    extra = ["--threads", str(a.threads)]
    parts = a.parts.split(",")
    if os.path.exists(a.out):
        old = json.load(open(a.out))
        for part in ("blocks", "resolution"):
            if part not in parts:
                res[part] = old.get(part, [])
                res.setdefault("kept_from", {})[part] = old.get("date")
    with tempfile.TemporaryDirectory(dir=os.environ.get("WAVAMR_BENCH_TMP")) as tmp:
        for J in [int(x) for x in a.levels.split(",") if x] if "blocks" in parts else []:
            src = os.path.join(tmp, "shell_%d.h5" % J)
            g = timed([wavamr, "sample", "wabbit-shell", "--level", str(J), "--bs", "16", "--radius", str(a.radius), "--width", str(a.width),
                       "-o", src, "--json"])
            if g["exit"] != 0:
                res["blocks"].append({"level": J, "error": g.get("stderr")})
                continue
            info = g["json"] or {}
            row = {"level": J, "blocks": info.get("blocks"), "input_bytes": os.path.getsize(src), "effective_n": 16 << J,
                   "generate_seconds": g["wall_seconds"], "runs": []}
            for fmt in fmts:
                row["runs"].append(convert_case(wavamr, src, fmt, tmp, extra))
                print(J, fmt, row["runs"][-1].get("wall_seconds"), row["runs"][-1].get("kernel_peak_rss_bytes"), file=sys.stderr)
            if a.peer:
                row["runs"].append(peer_case(a.peer, src, tmp))
                print(J, "peer", row["runs"][-1].get("wall_seconds"), row["runs"][-1].get("kernel_peak_rss_bytes"), file=sys.stderr)
            os.remove(src)
            res["blocks"].append(row)
        for n in [int(x) for x in a.sizes.split(",") if x] if "resolution" in parts else []:
            src = os.path.join(tmp, "g_%d.wlt.h5" % n)
            g = timed([wavamr, "sample", "gaussian", "--n", str(n), "--sparse", "--eps", str(a.gaussian_eps), "-o", src, "--json"])
            if g["exit"] != 0:
                res["resolution"].append({"effective_n": n, "error": g.get("stderr")})
                continue
            info = g["json"] or {}
            row = {"effective_n": n, "details_kept": info.get("details_kept"), "input_bytes": os.path.getsize(src),
                   "sample_seconds": g["wall_seconds"], "sample_peak_rss_bytes": g["kernel_peak_rss_bytes"], "runs": []}
            for fmt in fmts:
                row["runs"].append(convert_case(wavamr, src, fmt, tmp, extra))
                print(n, fmt, row["runs"][-1].get("wall_seconds"), row["runs"][-1].get("kernel_peak_rss_bytes"), file=sys.stderr)
            os.remove(src)
            res["resolution"].append(row)
    res["machine"]["load_after"] = open("/proc/loadavg").read().split()[:3]
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    if a.chart:
        chart(res, os.path.join(ROOT, "docs", "sparse_memory.png"))


if __name__ == "__main__":
    main()
