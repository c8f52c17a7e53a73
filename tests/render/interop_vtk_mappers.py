#!/usr/bin/python3
"""VTK's three unstructured-grid mappers (scripts/report/vtk_render.py) render
the tetra .vtu of a field with wavamr's camera and transfer function: each
image must match wavamr's ground truth (PSNR above 30 dB), and a camera turned
by 10 degrees must match clearly worse, so the check sees the mapping.
Usage: xvfb-run -a interop_vtk_mappers.py WAVAMR_BINARY"""
import json
import os
import subprocess
import sys
import tempfile

WAVAMR = sys.argv[1]
SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "report", "vtk_render.py")
TF = ["--tf", "viridis:linear", "--range", "0,1e-4", "--density", "30"]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), r.stderr))
    return r.stdout


def main():
    d = tempfile.mkdtemp(prefix="wavamr_vtk_mappers_")
    vol, wlt, vtu = (os.path.join(d, n) for n in ("h.npy", "h.wlt.h5", "h.vtu"))
    run([WAVAMR, "sample", "hydrogen", "--n", "33", "-o", vol])
    run([WAVAMR, "encode", vol, "-o", wlt, "--eps", "1e-3"])
    run([WAVAMR, "convert", wlt, "-o", vtu, "--cells", "tetra"])
    failures = []
    for mapper in ["projected", "raycast", "zsweep"]:
        res = {}
        for name, az in [("same", "30"), ("turned", "40")]:
            png = os.path.join(d, "%s_%s.png" % (mapper, name))
            out = run([sys.executable, SCRIPT, vtu, png, "--mapper", mapper, "--size", "160x120", "--reference", vol,
                       "--wavamr", WAVAMR, "--elevation", "20", "--azimuth", az] + TF)
            j = json.loads(out.strip().splitlines()[-1])
            if name == "turned":  # compare the turned VTK image with the reference of the original view
                c = json.loads(run([WAVAMR, "compare", os.path.join(d, "%s_same_reference.png" % mapper), png, "--json"]))
                j["psnr_db"] = c["psnr_db"]
            res[name] = j["psnr_db"]
            assert j["cells"] > 0 and j["seconds"] > 0
        print("%-10s PSNR %.2f dB (same camera), %.2f dB (turned 10 degrees)" % (mapper, res["same"], res["turned"]))
        if not (res["same"] > 30 and res["same"] > res["turned"] + 3):
            failures.append(mapper)
    if failures:
        sys.exit("mappers off: " + ", ".join(failures))


if __name__ == "__main__":
    main()
