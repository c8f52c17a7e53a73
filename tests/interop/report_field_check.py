"""`wavamr report` on inputs without a uniform ground truth (issue 11): a small
*.wlt.h5 and a small synthetic WABBIT file. The reference is the field decoded
at its finest kept level; the table's errors are checked against numpy on the
decoded arrays; a --region/--max-level report's reference has the shape the
level's grid gives over the region; a reference over the memory limit is refused
(exit 2, the file, the bytes and the remedies named).
Usage: report_field_check.py WAVAMR WORKDIR"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np

W, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
errors = []


def run(cmd, expect=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect:
        raise SystemExit("command exit %d (expected %d): %s\n%s" % (p.returncode, expect, " ".join(cmd), p.stderr[-3000:]))
    return p


def decoded(field, *extra):
    path = os.path.join(work, "check.npy")
    run([W, "decode", field, "-o", path, "--dtype", "float64"] + list(extra))
    return np.load(path).astype(np.float64)


def check_report(name, inp, ref_field, extra, eps_list, expect_text):
    out = os.path.join(work, name)
    run([W, "report", inp, "-o", out, "--eps", ",".join(eps_list), "--size", "64x64",
         "--formats", "voxel,chombo,vdb,htg"] + extra)
    rep = json.load(open(os.path.join(out, "report.json")))
    page = open(os.path.join(out, "index.html")).read()
    if expect_text not in page:
        errors.append("%s: the page does not say '%s'" % (name, expect_text))
    if rep.get("reference_text") != expect_text:
        errors.append("%s: reference_text %r" % (name, rep.get("reference_text")))
    where = []
    if "--max-level" in extra:
        where += ["--level", extra[extra.index("--max-level") + 1]]
    if "--region" in extra:
        where += ["--region", extra[extra.index("--region") + 1]]
    # The reference: the field decoded the same way, independently of the report.
    want = decoded(ref_field, *where)
    got_ref = np.load(os.path.join(out, "files", "reference.npy"))
    if got_ref.shape != want.shape or not np.array_equal(got_ref, want):
        errors.append("%s: reference.npy %s differs from decode %s" % (name, got_ref.shape, want.shape))
    for r in rep["rows"]:
        if "failed" in r:
            errors.append("%s eps %g failed: %s" % (name, r["eps"], r["failed"]))
            continue
        tag = ("%g" % r["eps"]).replace(".", "p")
        d = decoded(os.path.join(out, "files", "field_%s.wlt.h5" % tag), *where)
        mx = float(np.abs(d - want).max())
        rms = float(np.sqrt(np.mean((d - want) ** 2)))
        if abs(r["max_error"] - mx) > 1e-12 * max(1.0, mx) or abs(r["rms_error"] - rms) > 1e-9 * max(rms, 1e-300):
            errors.append("%s eps %g: table errors %g %g, numpy %g %g" % (name, r["eps"], r["max_error"], r["rms_error"], mx, rms))
        for f, v in r["formats"].items():
            if "failed" in v:
                errors.append("%s eps %g: %s failed: %s" % (name, r["eps"], f, v["failed"]))
        for k, v in r["render"].items():
            if "failed" in v:
                errors.append("%s eps %g: render %s failed: %s" % (name, r["eps"], k, v["failed"]))
    rows = [r for r in rep["rows"] if "max_error" in r]
    if len(rows) == len(eps_list) and not rows[0]["max_error"] <= rows[-1]["max_error"]:
        errors.append("%s: error does not grow with eps: %s" % (name, [r["max_error"] for r in rows]))
    for f in ("report.md", "report.csv", "charts/sizes.png", "img/uniform.png"):
        if not os.path.exists(os.path.join(out, f)):
            errors.append("%s: missing %s" % (name, f))
    return rep, want


wlt = os.path.join(work, "h.wlt.h5")
run([W, "sample", "hydrogen", "--n", "33", "-o", wlt])
J = json.loads(run([W, "info", wlt, "--json"]).stdout)["levels"]
check_report("wlt", wlt, wlt, [], ["1e-3", "3e-2"], "reference: decoded field at level %d over the whole domain" % J)

wab = os.path.join(work, "shell.h5")
run([W, "sample", "wabbit-shell", "--level", "3", "--bs", "8", "-o", wab])
ref_wlt = os.path.join(work, "shell_ref.wlt.h5")
run([W, "encode", wab, "-o", ref_wlt, "--eps", "0"])
JW = json.loads(run([W, "info", ref_wlt, "--json"]).stdout)["levels"]
check_report("wabbit", wab, ref_wlt, [], ["1e-2"], "reference: decoded field at level %d over the whole domain" % JW)

# --region and --max-level: the reference is the level-L grid over the region.
region, L = "0,0.5,0.25,0.75,0,1", JW - 1
rep, want = check_report("wabbit_region", wab, ref_wlt, ["--region", region, "--max-level", str(L)], ["1e-2"],
                         "reference: decoded field at level %d over region %s" % (L, region))
info = json.loads(run([W, "info", ref_wlt, "--json"]).stdout)
dims, spacing = info["dims"], info["spacing"]
stride = 2 ** (JW - L)  # every axis refines at every level here (a cube of blocks)
lo, hi = [0, 0.25, 0], [0.5, 0.75, 1]
expect = tuple(int(np.ceil(hi[a] / spacing[a] / stride - 1e-9)) - int(np.floor(lo[a] / spacing[a] / stride + 1e-9)) + 1 for a in (2, 1, 0))
if want.shape != expect:
    errors.append("region reference shape %s, expected %s (dims %s)" % (want.shape, expect, dims))
for r in rep["rows"]:
    for k, v in r.get("formats", {}).items():
        if v.get("extra", {}).get("region") != region:
            errors.append("region run: convert %s got region %s" % (k, v.get("extra", {}).get("region")))

# A reference over the memory limit: refused before anything is measured.
p = run([W, "report", wlt, "-o", os.path.join(work, "refused"), "--memory-limit", "100000"], expect=2)
for part in (wlt, "bytes", "--region", "--max-level"):
    if part not in p.stderr:
        errors.append("refusal does not name %s: %s" % (part, p.stderr.strip()))
if os.path.exists(os.path.join(work, "refused", "files", "field_0p001.wlt.h5")):
    errors.append("refused report still ran the sweep")

print(json.dumps({"errors": len(errors)}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
