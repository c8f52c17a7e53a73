#!/usr/bin/python3
"""wavamr report: what every choice costs and loses, on the user's own data.

Run by `wavamr report INPUT -o DIR ...` (converter/cmd_report.cpp), which passes
its own binary with --wavamr. Every measurement runs in a child process with a
time and memory limit; a run that fails is recorded as failed with its reason
(the paper's hyphens) and the report goes on.

INPUT is a uniform volume (the ground truth: the eps sweep encodes it), or a
field without one, a *.wlt.h5 or a WABBIT file: the eps sweep then re-thresholds
it (`encode INPUT --eps E`) and the reference is the field at its finest kept
resolution, `decode` of the input (of `encode F.h5 --eps 0` for WABBIT) at
--max-level L over --region R, refused (exit 2) when that would not fit the
memory limit. --region and --max-level go to every convert and render.

Outputs in DIR: report.json, report.csv, report.md, charts (PNG and SVG), the
rendered images with difference images, and index.html showing all of it.
"""
import argparse
import csv
import html
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def parse_args(argv):
    p = argparse.ArgumentParser(prog="wavamr report")
    p.add_argument("input")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--wavamr", required=True)
    p.add_argument("--eps", default="1e-3,1e-2,5e-2")
    p.add_argument("--formats", default="tetra,voxel,conforming,chombo,vdb,htg")
    p.add_argument("--renderers", default="wavelet,amr")
    p.add_argument("--budget", type=float, default=300.0, help="seconds per child run")
    p.add_argument("--memory-limit", type=float, default=0, help="bytes per child run (0: 3/4 of available)")
    p.add_argument("--order", type=int, default=4)
    p.add_argument("--periodic", default="none")
    p.add_argument("--size", default="400x400")
    p.add_argument("--tf", default="", help="transfer function for every rendering (preset or .json)")
    p.add_argument("--azimuth", type=float, default=0.0)
    p.add_argument("--elevation", type=float, default=0.0)
    p.add_argument("--target-psnr", type=float, default=0.0)
    p.add_argument("--stability", action="store_true", help="add the stability sections (synthetic inputs)")
    p.add_argument("--region", default="", help="X0,X1,Y0,Y1,Z0,Z1 for every child and the reference")
    p.add_argument("--max-level", type=int, default=-1, help="keep no detail finer than this level (children and reference)")
    p.add_argument("--dims", default="")
    p.add_argument("--dtype", default="")
    p.add_argument("--progress", action="store_true")
    return p.parse_args(argv)


def available_memory():
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 8 << 30


def within_own_limit(limit):
    """@p limit (bytes) capped by this process's own address-space limit."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    own = [x for x in (soft, hard) if x != resource.RLIM_INFINITY]
    return int(min([limit] + own))


class Runner:
    """Runs commands in child processes with a time and memory limit."""

    def __init__(self, budget, memory, log):
        self.budget, self.memory, self.log = budget, memory, log

    def run(self, cmd, timeout=None, json_out=True, env=None, memory=None):
        """Returns (ok, result_dict_or_None, reason, seconds). memory: this
        run's limit in bytes instead of the runner's (0: none)."""
        limit = self.memory if memory is None else memory

        def limits():
            if limit > 0:
                # A child may not raise the limit this process runs under (ulimit -v).
                resource.setrlimit(resource.RLIMIT_AS, (within_own_limit(limit),) * 2)
            os.setsid()

        t0 = time.monotonic()
        self.log.write("$ " + " ".join(cmd) + "\n")
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout or self.budget,
                               preexec_fn=limits, env=env)
        except subprocess.TimeoutExpired:
            return False, None, "over the time budget (%.0f s)" % (timeout or self.budget), time.monotonic() - t0
        except (OSError, subprocess.SubprocessError, MemoryError) as e:
            return False, None, "could not start (%s)" % (e,), time.monotonic() - t0
        dt = time.monotonic() - t0
        self.log.write(p.stderr[-4000:])
        if p.returncode != 0:
            if p.returncode < 0:
                reason = "crashed (signal %d)" % -p.returncode
            elif "out of memory" in p.stderr or "bad_alloc" in p.stderr or "MemoryError" in p.stderr:
                reason = "out of memory (limit %.1f GB)" % (limit / 1e9)
            else:
                last = [l for l in p.stderr.strip().splitlines() if l.strip()]
                reason = (last[-1] if last else "exit %d" % p.returncode)
                if reason.startswith("wavamr: "):
                    reason = reason[len("wavamr: "):]
                reason = reason[:200]
            return False, None, reason, dt
        if not json_out:
            return True, {"stdout": p.stdout}, "", dt
        try:
            lines = [l for l in p.stdout.strip().splitlines() if l.startswith("{")]
            return True, json.loads(lines[-1]), "", dt
        except (ValueError, IndexError):
            return False, None, "no JSON on stdout", dt


def xvfb():
    """xvfb-run searching from a per-process display number, so that runs in
    parallel (ctest -j) do not race for the same server number."""
    return ["xvfb-run", "-a", "-n", str(100 + os.getpid() % 800)]


FORMAT_FILES = {
    "tetra": ("tetra.vtu", ["--cells", "tetra"]),
    "voxel": ("voxel.vtu", ["--cells", "voxel"]),
    "conforming": ("conforming.vtu", ["--cells", "conforming"]),
    "delaunay": ("delaunay.vtu", ["--cells", "delaunay"]),
    "chombo": ("chombo.hdf5", []),
    "vdb": ("levels.vdb", []),
    "htg": ("tree.htg", []),
}


def fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if isinstance(v, int):
        return str(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return "%.*e" % (digits - 1, v)
    return "%.*g" % (digits, v)


def main(argv):
    a = parse_args(argv)
    out = os.path.abspath(a.output)
    for sub in ("", "files", "img", "charts"):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
    log = open(os.path.join(out, "report.log"), "w")
    memory = within_own_limit(a.memory_limit or 0.75 * available_memory())
    R = Runner(a.budget, memory, log)
    W = a.wavamr
    eps_list = [float(e) for e in a.eps.split(",") if e]
    formats = [f for f in a.formats.split(",") if f]
    renderers = [r for r in a.renderers.split(",") if r]
    raw = []
    if a.dims:
        raw = ["--dims", a.dims, "--dtype", a.dtype]
    report = {"input": a.input, "eps": eps_list, "formats": formats, "renderers": renderers,
              "machine": machine(), "command": "wavamr report " + " ".join(argv[:]), "rows": [], "notes": []}

    def say(msg):
        if a.progress or sys.stderr.isatty():
            sys.stderr.write("report: " + msg + "\n")

    # Ground truth: the input volume rendered by the uniform path.
    # Reading the input is not a measured run: it gets its own generous limit.
    # (No memory limit either: the reference of a field is checked against it below.)
    info_ok, info, why, _ = R.run([W, "info", a.input, "--json"] + raw, timeout=max(120.0, a.budget), memory=0)
    if not info_ok:
        sys.stderr.write("wavamr report: %s: %s\n" % (a.input, why))
        return 2
    report["input_info"] = info
    size = a.size
    view = ["--azimuth", repr(a.azimuth), "--elevation", repr(a.elevation)] + (["--tf", a.tf] if a.tf else [])
    restrict = (["--region=" + a.region] if a.region else []) + (["--max-level", str(a.max_level)] if a.max_level >= 0 else [])
    report["region"], report["max_level"] = a.region or None, (a.max_level if a.max_level >= 0 else None)
    if info.get("kind") in ("wavelet", "wabbit"):
        return field_report(a, R, W, info, report, out, memory, eps_list, formats, renderers, size, view, restrict, say)
    report["reference_text"] = "reference: the input volume" + (
        " (errors over the whole volume; renderings over region %s)" % a.region if a.region else "")
    ref_png = os.path.join(out, "img", "uniform.png")
    ok, ref, why, _ = R.run([W, "render", a.input, "-o", ref_png, "--method", "uniform", "--size", size, "--json"] + view + raw +
                            (["--region=" + a.region] if a.region else []))
    report["reference"] = ref if ok else {"failed": why}
    if not ok:
        report["notes"].append("the uniform reference rendering failed: " + why)
    if info.get("dtype", "").find("int") >= 0:
        report["notes"].append("integer input (%s): details below the quantisation step are noise; "
                               "eps * ||u|| below 1 keeps mostly noise (see the warning of encode)" % info["dtype"])

    for eps in eps_list:
        say("eps %g" % eps)
        row = {"eps": eps}
        tag = ("%g" % eps).replace(".", "p")
        wlt = os.path.join(out, "files", "field_%s.wlt.h5" % tag)
        ok, e, why, _ = R.run([W, "encode", a.input, "-o", wlt, "--eps", str(eps), "--order", str(a.order),
                               "--periodic", a.periodic, "--check", "--json"] + raw)
        if not ok:
            row["failed"] = "encode: " + why
            report["rows"].append(row)
            continue
        row.update({"sigma": e["sigma"], "F": e["bytes"], "encode_seconds": e["seconds"], "encode_peak_rss": e["peak_rss_bytes"],
                    "max_error": e.get("max_error"), "rms_error": e.get("rms_error"), "bits_per_value": e.get("bits_per_value"),
                    "psnr": field_psnr(e.get("range"), e.get("rms_error")),
                    "error_over_eps_norm": e.get("error_over_eps_norm"), "points_kept": e["points_kept"]})
        measure(R, W, row, wlt, tag, out, formats, renderers, size, view, restrict, ref_png, a.input)
        # Peer: ZFP in fixed-accuracy mode at the same max error, and at the
        # same PSNR (of the field, not of an image).
        if e.get("max_error"):
            row["zfp"] = zfp_peer(R, W, a.input, raw, out, tag, e["max_error"], info)
            if row.get("psnr") is not None and "failed" not in row["zfp"]:
                row["zfp_psnr"] = zfp_equal_psnr(R, W, a.input, raw, out, tag, e["max_error"], info, row["psnr"], e["range"])
        report["rows"].append(row)

    if a.target_psnr > 0:
        report["target"] = target_psnr(R, W, a, raw, out, ref_png, size, view)
    if a.stability:
        import stability
        report["stability"] = stability.run(R, W, out)

    write_outputs(report, out)
    print(json.dumps({"report": os.path.join(out, "index.html"), "rows": len(report["rows"])}))
    return 0


def measure(R, W, row, wlt, tag, out, formats, renderers, size, view, restrict, ref_png, reference):
    """Converts the field of one eps to every format and renders it with every
    renderer (against ref_png), all under `restrict` (--region, --max-level)."""
    row["formats"] = {}
    for f in formats:
        name, extra = FORMAT_FILES.get(f, (f, []))
        path = os.path.join(out, "files", "%s_%s" % (tag, name))
        ok, c, why, dt = R.run([W, "convert", wlt, "-o", path, "--json"] + extra + restrict)
        if ok:
            row["formats"][f] = {"bytes": c.get("bytes"), "seconds": c.get("seconds"), "peak_rss": c.get("peak_rss_bytes"),
                                 "cells": c.get("cells"), "sigma_amr": c.get("sigma_amr"), "extra": c}
            row.setdefault("sigma_amr", c.get("sigma_amr"))
        else:
            row["formats"][f] = {"failed": why}
    row["render"] = {}
    for r in renderers:
        img = os.path.join(out, "img", "%s_%s.png" % (r, tag))
        src, cmd = wlt, None
        if r in ("wavelet", "amr"):
            cmd = [W, "render", wlt, "-o", img, "--method", r, "--size", size, "--json"] + view + restrict
        elif r in ("vtk-pt", "vtk-rc", "vtk-zs"):
            mesh = os.path.join(out, "files", "%s_tetra.vtu" % tag)
            if not os.path.exists(mesh):
                row["render"][r] = {"failed": "no tetra mesh"}
                continue
            mapper = {"vtk-pt": "projected", "vtk-rc": "raycast", "vtk-zs": "zsweep"}[r]
            cmd = xvfb() + [sys.executable, os.path.join(HERE, "vtk_render.py"), mesh, img,
                   "--mapper", mapper, "--size", size, "--reference", reference] + view
        if cmd is None:
            row["render"][r] = {"failed": "unknown renderer"}
            continue
        ok, res, why, dt = R.run(cmd)
        if not ok:
            row["render"][r] = {"failed": why}
            continue
        entry = {"seconds": res.get("seconds", dt), "extra": res}
        if os.path.exists(ref_png):
            diff = os.path.join(out, "img", "%s_%s_diff.png" % (r, tag))
            okc, cmp, whyc, _ = R.run([W, "compare", ref_png, img, "--diff", diff, "--json"])
            if okc:
                entry.update({"psnr": cmp.get("psnr_db", cmp.get("psnr")), "ssim": cmp.get("ssim"), "rmse": cmp.get("rmse")})
            else:
                entry["compare_failed"] = whyc
        row["render"][r] = entry


def reference_text(level, region):
    return "reference: decoded field at level %d over %s" % (level, "region " + region if region else "the whole domain")


def field_report(a, R, W, info, report, out, memory, eps_list, formats, renderers, size, view, restrict, say):
    """The report of a field without a uniform ground truth (*.wlt.h5, WABBIT):
    the reference is the field at its finest kept resolution (or at
    --max-level) over --region, decoded once; every eps re-thresholds the input
    and is measured against it."""
    files = os.path.join(out, "files")
    # Header reads and the reference are not measured runs: no child limit
    # (the reference is checked against the limit below, before it is decoded).
    generous = max(120.0, a.budget)
    if info["kind"] == "wabbit":
        # The blocks' values as a field, every node kept (encode --eps 0): its
        # decode is the blocks' values on the finest uniform grid.
        ref_field = os.path.join(files, "reference.wlt.h5")
        ok, e0, why, _ = R.run([W, "encode", a.input, "-o", ref_field, "--eps", "0", "--json"], timeout=generous, memory=0)
        if not ok:
            sys.stderr.write("wavamr report: %s: %s\n" % (a.input, why))
            return 2
    else:
        ref_field = a.input
    where = (["--level", str(a.max_level)] if a.max_level >= 0 else []) + (["--region=" + a.region] if a.region else [])
    ok, plan, why, _ = R.run([W, "decode", ref_field, "--plan", "--json"] + where, timeout=generous, memory=0)
    if not ok:
        sys.stderr.write("wavamr report: %s: %s\n" % (a.input, why))
        return 2
    text = reference_text(plan["level"], a.region)
    need = max(plan["values_bytes"], plan["predicted_peak_bytes"])
    if need > memory:
        sys.stderr.write("wavamr report: %s: the reference (%s, %s points) is %d bytes as float64 and its decode needs about %d bytes, "
                         "more than the report's memory limit of %d bytes (--memory-limit); restrict it with --region X0,X1,Y0,Y1,Z0,Z1 "
                         "or --max-level L\n" % (a.input, text[len("reference: "):], "x".join(map(str, plan["shape"])),
                                                   plan["values_bytes"], plan["predicted_peak_bytes"], int(memory)))
        return 2
    ref_npy = os.path.join(files, "reference.npy")
    ok, dref, why, _ = R.run([W, "decode", ref_field, "-o", ref_npy, "--dtype", "float64", "--json"] + where, timeout=generous, memory=0)
    if not ok:
        sys.stderr.write("wavamr report: %s: decoding the reference: %s\n" % (a.input, why))
        return 2
    report["reference_text"] = text
    report["reference_field"] = {"path": ref_npy, "shape": plan["shape"], "level": plan["level"], "origin": plan["origin"],
                                 "spacing": plan["spacing"], "first_index": plan["first_index"], "values_bytes": plan["values_bytes"],
                                 "seconds": dref.get("seconds"), "peak_rss_bytes": dref.get("peak_rss_bytes")}
    ref_png = os.path.join(out, "img", "uniform.png")
    ok, ref, why, _ = R.run([W, "render", ref_field, "-o", ref_png, "--method", "uniform", "--size", size, "--json"] + view + restrict)
    report["reference"] = ref if ok else {"failed": why}
    if not ok:
        report["notes"].append("the uniform reference rendering failed: " + why)
    report["notes"].append("no uniform ground truth: errors and image metrics are against the field at its finest kept "
                           "resolution (ZFP peer and target-PSNR search not run)")
    decoded = os.path.join(files, "decoded.npy")
    for eps in eps_list:
        say("eps %g" % eps)
        row = {"eps": eps}
        tag = ("%g" % eps).replace(".", "p")
        wlt = os.path.join(files, "field_%s.wlt.h5" % tag)
        ok, e, why, _ = R.run([W, "encode", a.input, "-o", wlt, "--eps", repr(eps), "--json"])
        if not ok:
            row["failed"] = "encode: " + why
            report["rows"].append(row)
            continue
        row.update({"sigma": e["sigma"], "F": e["bytes"], "encode_seconds": e["seconds"], "encode_peak_rss": e["peak_rss_bytes"],
                    "points_kept": e["points_kept"]})
        # The error against the reference, on the reference's points.
        ok, d, why, _ = R.run([W, "decode", wlt, "-o", decoded, "--dtype", "float64", "--json"] + where)
        if ok:
            okm, m, whym, _ = R.run([sys.executable, os.path.join(HERE, "field_error.py"), decoded, ref_npy])
            if okm:
                row.update({"max_error": m["max_error"], "rms_error": m["rms_error"], "error_points": m["count"]})
                norm = e.get("norm_value") or 0
                row["error_over_eps_norm"] = m["max_error"] / (eps * norm) if norm > 0 else None
            else:
                row["error_failed"] = whym
            os.remove(decoded)
        else:
            row["error_failed"] = "decode: " + why
        measure(R, W, row, wlt, tag, out, formats, renderers, size, view, restrict, ref_png, ref_field)
        report["rows"].append(row)
    if a.stability:
        import stability
        report["stability"] = stability.run(R, W, out)
    write_outputs(report, out)
    print(json.dumps({"report": os.path.join(out, "index.html"), "rows": len(report["rows"])}))
    return 0


def machine():
    try:
        cpu = [l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")]
    except OSError:
        cpu = []
    return {"cpu": cpu[0] if cpu else "?", "cores": os.cpu_count(), "memory_bytes": available_memory()}


def field_psnr(rng, rms):
    """PSNR of a field, 20 log10((max - min) / RMS error); None where unknown, inf where exact."""
    if not rng or rms is None:
        return None
    span = float(rng[1]) - float(rng[0])
    if rms == 0:
        return float("inf")
    return 20 * math.log10(span / rms) if span > 0 else None


def zfp_equal_psnr(R, W, input_path, raw, out, tag, tolerance, info, target, rng):
    """ZFP at the largest tolerance whose PSNR is still >= target (bisection on log tolerance)."""
    lo, hi = math.log(tolerance) - 8, math.log(tolerance) + 6
    best = None
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        z = zfp_peer(R, W, input_path, raw, out, tag + "_psnr", math.exp(mid), info)
        if "failed" in z:
            return z
        z["psnr"] = field_psnr(rng, z.get("rms_error"))
        if z["psnr"] is not None and z["psnr"] >= target:
            best, lo = z, mid
        else:
            hi = mid
    return best or {"failed": "no tolerance reached PSNR %.1f dB" % target}


def zfp_peer(R, W, input_path, raw, out, tag, tolerance, info):
    """ZFP fixed-accuracy on the input as float32, tolerance = our max error."""
    if not shutil.which("zfp"):
        return {"failed": "zfp not installed"}
    npy = os.path.join(out, "files", "input_f32.raw")
    if not os.path.exists(npy):
        ok, d, why, _ = R.run([sys.executable, os.path.join(HERE, "to_raw.py"), input_path, npy] + raw, json_out=True)
        if not ok:
            return {"failed": "to_raw: " + why}
    dims = info["dims"]
    z = os.path.join(out, "files", "zfp_%s.zfp" % tag)
    back = os.path.join(out, "files", "zfp_%s.raw" % tag)
    cmd = ["zfp", "-f", "-3", str(dims[0]), str(dims[1]), str(dims[2]), "-a", repr(tolerance), "-i", npy, "-z", z, "-o", back, "-s"]
    t0 = time.monotonic()
    ok, res, why, dt = R.run(cmd, json_out=False)
    if not ok:
        return {"failed": why}
    zbytes = os.path.getsize(z)
    okm, m, whym, _ = R.run([sys.executable, os.path.join(HERE, "to_raw.py"), "--maxdiff", npy, back], json_out=True)
    values = os.path.getsize(npy) // 4
    res = {"bytes": zbytes, "seconds": dt, "ratio": os.path.getsize(npy) / max(zbytes, 1), "tolerance": tolerance,
           "bits_per_value": zbytes * 8.0 / max(values, 1)}
    if okm:
        res["max_error"] = m["max_error"]
        res["rms_error"] = m.get("rms_error")
    os.remove(back)
    return res


def target_psnr(R, W, a, raw, out, ref_png, size, view):
    """Largest eps whose wavelet rendering keeps PSNR >= target (bisection in log eps)."""
    lo, hi = 1e-6, 0.5
    best = None
    tried = []
    for it in range(10):
        eps = math.sqrt(lo * hi) if it else hi
        wlt = os.path.join(out, "files", "target.wlt.h5")
        img = os.path.join(out, "img", "target.png")
        ok, e, why, _ = R.run([W, "encode", a.input, "-o", wlt, "--eps", repr(eps), "--order", str(a.order),
                               "--periodic", a.periodic, "--json"] + raw)
        if not ok:
            return {"failed": why}
        ok, r, why, _ = R.run([W, "render", wlt, "-o", img, "--method", "wavelet", "--size", size, "--json"] + view)
        if not ok:
            return {"failed": why}
        ok, c, why, _ = R.run([W, "compare", ref_png, img, "--json"])
        if not ok:
            return {"failed": why}
        psnr = c.get("psnr_db", c.get("psnr"))
        psnr = float("inf") if psnr is None else psnr
        tried.append({"eps": eps, "psnr": psnr, "sigma": e["sigma"], "bytes": e["bytes"], "render_seconds": r.get("seconds")})
        if psnr >= a.target_psnr:
            best = tried[-1]
            lo = eps
            if it == 0:
                break
        else:
            hi = eps
        if hi / lo < 1.3:
            break
    return {"target_psnr": a.target_psnr, "best": best, "tried": tried}


def write_outputs(report, out):
    import charts
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f, indent=1, default=str)
    cols = table_columns(report)
    with open(os.path.join(out, "report.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([c[0] for c in cols])
        for row in report["rows"]:
            w.writerow([c[1](row) for c in cols])
    charts.make_all(report, out)
    charts.difference_images(report, out)
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write(markdown(report, cols))
    with open(os.path.join(out, "index.html"), "w") as f:
        f.write(page(report, cols, out))


def failures(report):
    """(eps, what, reason) of every failed run, for the notes under the table."""
    out = []
    for row in report["rows"]:
        if "failed" in row:
            out.append((row["eps"], "all", row["failed"]))
            continue
        for group in ("formats", "render"):
            for name, v in row.get(group, {}).items():
                if isinstance(v, dict) and "failed" in v:
                    out.append((row["eps"], name, v["failed"]))
        if row.get("error_failed"):
            out.append((row["eps"], "error against the reference", row["error_failed"]))
        if isinstance(row.get("zfp"), dict) and "failed" in row["zfp"]:
            out.append((row["eps"], "zfp", row["zfp"]["failed"]))
    return out


def table_groups(report):
    """The table in groups of columns that fit a page: (title, [(name, row -> text)])."""
    def walk(row, keys, scale=None):
        v = row
        for k in keys:
            if not isinstance(v, dict):
                return "-"
            if "failed" in v:
                return "failed"
            v = v.get(k)
            if v is None:
                return "-"
        if scale:
            return "%.3g" % (v / scale)
        return fmt(v)

    def g(*keys):
        return lambda row: walk(row, keys)

    def mb(*keys):
        return lambda row: walk(row, keys, 1e6)

    def pct(key):
        return lambda row: "-" if row.get(key) is None else "%.3g" % (100 * row[key])

    def ratio(a, b):
        def f(row):
            x, y = row.get(a, {}), row.get(b)
            if not isinstance(x, dict) or not x.get("bytes") or not y:
                return "-"
            return "%.2f" % (x["bytes"] / y)
        return f

    eps = ("eps", lambda r: "%g" % r["eps"])
    groups = [("Size and error of the wavelet file",
               [eps, ("sigma %", pct("sigma")), ("sigma_amr %", pct("sigma_amr")), ("F MB", mb("F")), ("bits/value", g("bits_per_value")),
                ("max err", g("max_error")), ("rms err", g("rms_error")), ("PSNR dB", g("psnr"))])]
    fcols = [eps]
    for f in report["formats"]:
        fcols.append(("F_%s MB" % f, mb("formats", f, "bytes")))
        fcols.append(("T_%s s" % f, g("formats", f, "seconds")))
    groups.append(("Exports: size and conversion time", fcols))
    rcols = [eps]
    for r in report["renderers"]:
        rcols.append(("T_%s s" % r, g("render", r, "seconds")))
        rcols.append(("PSNR_%s dB" % r, g("render", r, "psnr")))
        rcols.append(("SSIM_%s" % r, g("render", r, "ssim")))
    groups.append(("Rendering", rcols))
    groups.append(("ZFP (fixed accuracy) beside the wavelet file",
                   [eps, ("ours bits/value", g("bits_per_value")), ("zfp bits/value, same max err", g("zfp", "bits_per_value")),
                    ("zfp max err", g("zfp", "max_error")), ("zfp/ours, same max err", ratio("zfp", "F")),
                    ("zfp bits/value, same PSNR", g("zfp_psnr", "bits_per_value")), ("zfp PSNR dB", g("zfp_psnr", "psnr")),
                    ("zfp/ours, same PSNR", ratio("zfp_psnr", "F"))]))
    return groups


def table_columns(report):
    """Every column once (eps first), for the CSV."""
    cols = []
    for _, group in table_groups(report):
        cols += [c for c in group if not cols or c[0] != "eps"]
    return cols


def markdown(report, cols):
    lines = ["# wavamr report", "", "Input: `%s`; command: `%s`; machine: %s, %s cores." %
             (report["input"], report["command"], report["machine"]["cpu"], report["machine"]["cores"]), ""]
    if report.get("reference_text"):
        lines.append("- " + report["reference_text"])
    for n in report["notes"]:
        lines.append("- " + n)
    for title, group in table_groups(report):
        lines += ["", "### " + title, "", "| " + " | ".join(c[0] for c in group) + " |", "|" + "---|" * len(group)]
        for row in report["rows"]:
            if "failed" in row:
                lines.append("| %g | failed: %s |" % (row["eps"], row["failed"]))
                continue
            lines.append("| " + " | ".join(str(c[1](row)) for c in group) + " |")
    fails = failures(report)
    if fails:
        lines += ["", "Failed runs (recorded, the report went on):", ""]
        for eps, what, why in fails:
            lines.append("- eps %g, %s: %s" % (eps, what, why))
    if report.get("target"):
        t = report["target"]
        lines += ["", "## Target PSNR", "", "```", json.dumps(t, indent=1, default=str), "```"]
    if report.get("stability"):
        lines += ["", "## Stability", ""]
        for sec in report["stability"]:
            lines += ["### " + sec["title"], "", sec["text"], ""]
            if sec.get("table"):
                hdr = sec["table"][0]
                lines.append("| " + " | ".join(map(str, hdr)) + " |")
                lines.append("|" + "---|" * len(hdr))
                for r in sec["table"][1:]:
                    lines.append("| " + " | ".join(map(str, r)) + " |")
                lines.append("")
    return "\n".join(lines) + "\n"


def page(report, cols, out):
    def img(path, caption):
        rel = os.path.relpath(path, out)
        return '<figure><img src="%s" alt="%s"><figcaption>%s</figcaption></figure>' % (html.escape(rel), html.escape(caption), html.escape(caption))

    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>wavamr report</title>",
             "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;font-size:12px}"
             "td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}figure{display:inline-block;margin:6px;vertical-align:top}"
             "img{max-width:330px;border:1px solid #ddd}figcaption{font-size:12px;text-align:center}"
             ".failed{color:#b00}.scroll{overflow-x:auto}</style>",
             # Marks the page: the title says whether every image resolved (the
             # headless-browser test reads it).
             "<script>window.addEventListener('load',function(){var bad=[];"
             "document.querySelectorAll('img').forEach(function(i){if(!i.complete||i.naturalWidth===0)bad.push(i.getAttribute('src'));});"
             "document.title=bad.length?'wavamr report: broken '+bad.join(' '):'wavamr report: '+document.images.length+' images ok';});</script>",
             "</head><body>",
             "<h1>wavamr report</h1>",
             "<p>Input <code>%s</code> on %s (%s cores).</p>" % (html.escape(report["input"]), html.escape(str(report["machine"]["cpu"])), report["machine"]["cores"])]
    if report.get("reference_text"):
        parts.append("<p class='reference'>%s</p>" % html.escape(report["reference_text"]))
    for n in report["notes"]:
        parts.append("<p>%s</p>" % html.escape(n))
    parts.append("<h2>Tables</h2>")
    for title, group in table_groups(report):
        parts.append("<h3>%s</h3><div class='scroll'><table><tr>" % html.escape(title) +
                     "".join("<th>%s</th>" % html.escape(c[0]) for c in group) + "</tr>")
        for row in report["rows"]:
            if "failed" in row:
                parts.append("<tr><td>%g</td><td class='failed' colspan='%d'>failed: %s</td></tr>" % (row["eps"], len(group) - 1, html.escape(row["failed"])))
                continue
            cells = []
            for c in group:
                v = str(c[1](row))
                cls = " class='failed'" if v.startswith("failed") else ""
                cells.append("<td%s>%s</td>" % (cls, html.escape(v)))
            parts.append("<tr>" + "".join(cells) + "</tr>")
        parts.append("</table></div>")
    fails = failures(report)
    if fails:
        parts.append("<p>Failed runs (recorded, the report went on):</p><ul>")
        for eps, what, why in fails:
            parts.append("<li class='failed'>eps %g, %s: %s</li>" % (eps, html.escape(what), html.escape(why)))
        parts.append("</ul>")
    parts.append("<h2>Charts</h2>")
    for name, caption in [("pareto", "render time against image error (Pareto front)"), ("sizes", "file size against eps per format"),
                          ("sigma", "sigma and sigma_amr against eps"), ("render_time", "render time against sigma (paper's Figure 5)"),
                          ("convert_time", "conversion time and memory per format"),
                          ("rate", "bits per value against max error and PSNR, ours and ZFP's")]:
        p = os.path.join(out, "charts", name + ".png")
        if os.path.exists(p):
            parts.append(img(p, caption))
    parts.append("<h2>Images</h2>")
    ref = os.path.join(out, "img", "uniform.png")
    if os.path.exists(ref):
        parts.append("<div>" + img(ref, "ground truth (uniform)" if not report.get("reference_field") else
                                   "reference (uniform): " + report["reference_text"][len("reference: "):]) + "</div>")
    for row in report["rows"]:
        tag = ("%g" % row["eps"]).replace(".", "p")
        figs = []
        for r in report["renderers"]:
            p = os.path.join(out, "img", "%s_%s.png" % (r, tag))
            d = os.path.join(out, "img", "%s_%s_diff.png" % (r, tag))
            e = row.get("render", {}).get(r, {})
            if os.path.exists(p):
                figs.append(img(p, "%s, eps %g, PSNR %s dB" % (r, row["eps"], fmt(e.get("psnr")))))
            if os.path.exists(d):
                figs.append(img(d, "difference, %s, eps %g (one scale for every eps)" % (r, row["eps"])))
        if figs:
            parts.append("<div>" + "".join(figs) + "</div>")
    if report.get("stability"):
        parts.append("<h2>Stability</h2>")
        for sec in report["stability"]:
            parts.append("<h3>%s</h3><p>%s</p>" % (html.escape(sec["title"]), html.escape(sec["text"])))
            if sec.get("table"):
                parts.append("<table>" + "".join("<tr>" + "".join("<td>%s</td>" % html.escape(str(x)) for x in r) + "</tr>" for r in sec["table"]) + "</table>")
            if sec.get("image") and os.path.exists(os.path.join(out, sec["image"])):
                parts.append(img(os.path.join(out, sec["image"]), sec["title"]))
    parts.append("<p>Files: <a href='report.json'>report.json</a>, <a href='report.csv'>report.csv</a>, <a href='report.md'>report.md</a>.</p></body></html>")
    return "\n".join(parts)


def guarded_main(argv):
    """main() with the failures a user can cause turned into one line and exit
    status 2 instead of a traceback: a memory limit too small for the report
    itself (ulimit -v; the measured runs have their own limit), an output that
    cannot be written (an existing file, a read-only folder)."""
    try:
        return main(argv)
    except MemoryError:
        sys.stderr.write("wavamr report: out of memory: the report script does not fit this process's memory limit "
                         "(ulimit -v); raise it (--memory-limit limits the measured runs)\n")
    except ImportError as e:
        sys.stderr.write("wavamr report: cannot load the Python module %s (%s; under a memory limit, raise it)\n"
                         % (e.name or "", e))
    except OSError as e:
        sys.stderr.write("wavamr report: %s: %s\n" % (e.filename or "", e.strerror or e))
    except KeyboardInterrupt:
        sys.stderr.write("wavamr report: interrupted\n")
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(guarded_main(sys.argv[1:]))
