"""End-to-end check of `wavamr report` (issue 7): a small sample through every
format and renderer, the stability sections, the target-PSNR search, a run
whose children all fail on the time budget, and the page in headless Chromium
(loads, every image resolves, no console error).
Usage: report_check.py WAVAMR WORKDIR"""
import json
import os
import shutil
import subprocess
import sys

W, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
errors = []


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise SystemExit("command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr[-3000:]))
    return p


vol = os.path.join(work, "conv.npy")
run([W, "sample", "convection", "--n", "40", "-o", vol])
out = os.path.join(work, "report")
run([W, "report", vol, "-o", out, "--eps", "1e-3,1e-2,5e-2", "--size", "120x120", "--stability", "--target-psnr", "45"])
for f in ["report.json", "report.csv", "report.md", "index.html"] + ["charts/%s.%s" % (c, e) for c in
                                                                     ("pareto", "sizes", "sigma", "render_time", "convert_time")
                                                                     for e in ("png", "svg")]:
    if not os.path.exists(os.path.join(out, f)):
        errors.append("missing " + f)
rep = json.load(open(os.path.join(out, "report.json")))
rows = rep["rows"]
if [r["eps"] for r in rows] != [1e-3, 1e-2, 5e-2]:
    errors.append("rows %s" % [r["eps"] for r in rows])
sig = [r["sigma"] for r in rows]
if not all(a >= b for a, b in zip(sig, sig[1:])):
    errors.append("sigma does not fall with eps: %s" % sig)
for r in rows:
    if not r["max_error"] <= 5 * r["eps"] * 1.0:
        errors.append("eps %g: max error %g above 5 eps ||u||" % (r["eps"], r["max_error"]))
    for f in ("tetra", "voxel", "chombo", "vdb", "htg"):
        if "failed" in r["formats"].get(f, {"failed": "absent"}):
            errors.append("eps %g: %s failed: %s" % (r["eps"], f, r["formats"].get(f)))
    w = r["render"].get("wavelet", {})
    if "failed" in w or not w.get("psnr"):
        errors.append("eps %g: wavelet render %s" % (r["eps"], w))
ps = [r["render"]["wavelet"]["psnr"] for r in rows if r["render"].get("wavelet", {}).get("psnr")]
if len(ps) == 3 and not ps[0] >= ps[2]:
    errors.append("image error does not fall as eps falls: PSNR %s" % ps)
for s in rep.get("stability", []):
    if not s.get("ok"):
        errors.append("stability section '%s' not ok: %s" % (s["title"], s.get("text")))
if len(rep.get("stability", [])) != 7:
    errors.append("%d stability sections" % len(rep.get("stability", [])))
t = rep.get("target", {})
if not t.get("best") or t["best"]["psnr"] < 45:
    errors.append("target PSNR search: %s" % t)

# Every child over budget: recorded as failed, the report still completes.
out2 = os.path.join(work, "report_fail")
run([W, "report", vol, "-o", out2, "--eps", "1e-2", "--budget", "0.001", "--size", "64x64"])
rep2 = json.load(open(os.path.join(out2, "report.json")))
if not ("failed" in rep2["rows"][0] and "time budget" in rep2["rows"][0]["failed"]):
    errors.append("budget run: %s" % rep2["rows"][0])
if not os.path.exists(os.path.join(out2, "index.html")):
    errors.append("budget run wrote no index.html")

# The page in headless Chromium.
chromium = shutil.which("chromium")
if not chromium:
    errors.append("chromium is not installed (scripts/packages.txt)")
else:
    prof = os.path.join(work, "chromium-profile")
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--user-data-dir=" + prof, "--enable-logging=stderr", "--v=0",
             "--virtual-time-budget=10000"]
    p = subprocess.run([chromium] + flags + ["--dump-dom", "file://" + os.path.join(out, "index.html")],
                       capture_output=True, text=True, timeout=120)
    if "images ok</title>" not in p.stdout:
        title = p.stdout[p.stdout.find("<title>"):p.stdout.find("</title>") + 8]
        errors.append("page: " + (title or "no title"))
    console = [l for l in p.stderr.splitlines() if "CONSOLE" in l]
    if console:
        errors.append("console messages: %s" % console[:5])
    not_found = [l for l in p.stderr.splitlines() if "ERR_FILE_NOT_FOUND" in l]
    if not_found:
        errors.append("missing resources: %s" % not_found[:5])
print(json.dumps({"rows": len(rows), "psnr": ps, "target": t.get("best"), "errors": len(errors)}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
