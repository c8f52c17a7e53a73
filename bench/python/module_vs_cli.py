"""The Python module against the command line on the same work, in one run
(ratios; the machine is shared): encode a volume, convert to .vtu and .hdf5,
render one frame. The module runs in this process; the CLI as a subprocess
(its time includes process start and the file reads the module skips for encode).

    PYTHONPATH=build/python /usr/bin/python3 bench/python/module_vs_cli.py build/converter/wavamr [N] [OUT.json]

Records bench/results/python.json (machine, command, seconds; min of 3 runs each)."""
import json
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import bench_machine  # noqa: E402
import wavamr  # noqa: E402

binary = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 160
out = sys.argv[3] if len(sys.argv) > 3 else os.path.join(os.path.dirname(__file__), "..", "results", "python.json")


def best(fn, runs=3):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


with tempfile.TemporaryDirectory() as d:
    p = lambda name: os.path.join(d, name)  # noqa: E731
    bench_machine.timed([binary, "sample", "gaussian", "-o", p("g.npy"), "--n", str(n), "--dtype", "float64", "--json"])
    u = np.load(p("g.npy"))
    rows = []

    def cli(*args):
        r = bench_machine.timed([binary] + list(args) + ["--json"])
        if r["exit"] != 0:
            raise SystemExit("failed: %s" % (args,))

    # Encode (module from the array; CLI from the .npy, streamed).
    def mod_encode():
        if os.path.exists(p("m.wlt.h5")):
            os.remove(p("m.wlt.h5"))
        wavamr.encode(u, eps=1e-3).save(p("m.wlt.h5"))

    def cli_encode():
        if os.path.exists(p("c.wlt.h5")):
            os.remove(p("c.wlt.h5"))
        cli("encode", p("g.npy"), "-o", p("c.wlt.h5"), "--eps", "1e-3")

    rows.append(("encode eps 1e-3 + save", best(mod_encode), best(cli_encode)))
    field = wavamr.load(p("c.wlt.h5"))
    for ext, kw, args in [(".vtu", {"cells": "voxel"}, ["--cells", "voxel"]), (".hdf5", {}, [])]:
        def mod():
            if os.path.exists(p("m" + ext)):
                os.remove(p("m" + ext))
            field.convert(p("m" + ext), **kw)

        def cli_run():
            if os.path.exists(p("c" + ext)):
                os.remove(p("c" + ext))
            cli("convert", p("c.wlt.h5"), "-o", p("c" + ext), *args)

        rows.append(("convert " + ext + " " + " ".join(args), best(mod), best(cli_run)))

    def mod_render():
        wavamr.render(field, size=(256, 256))

    def cli_render():
        cli("render", p("c.wlt.h5"), "-o", p("c.png"), "--size", "256x256")

    rows.append(("render wavelet 256x256", best(mod_render), best(cli_render)))

result = {"machine": bench_machine.machine(), "command": " ".join(["/usr/bin/python3"] + sys.argv), "n": n,
          "field": {"kept": field.kept, "sigma": field.sigma, "levels": field.levels},
          "cases": [{"case": c, "module_seconds": m, "cli_seconds": s, "module_over_cli": m / s} for c, m, s in rows]}
with open(out, "w") as f:
    json.dump(result, f, indent=1)
for r in result["cases"]:
    print("%-32s module %.3f s  cli %.3f s  ratio %.2f" % (r["case"], r["module_seconds"], r["cli_seconds"], r["module_over_cli"]))
