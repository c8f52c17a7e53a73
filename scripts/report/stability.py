"""Stability sections of the report: where each method stops working.
Each section builds its own small inputs (numpy), runs wavamr on them and
returns {"title", "text", "table", "ok"}; ok is what tests assert on."""
import json
import sys
import os

import numpy as np


def _encode(R, W, path, out, eps, order=4, periodic="none", extra=()):
    wlt = os.path.join(out, "stab.wlt.h5")
    ok, e, why, _ = R.run([W, "encode", path, "-o", wlt, "--eps", repr(eps), "--order", str(order), "--periodic", periodic,
                           "--check", "--json"] + list(extra))
    return (e if ok else {"failed": why}), wlt


def _feature(shape, periodic=False):
    z, y, x = np.meshgrid(*[np.arange(n) / max(n - (0 if periodic else 1), 1) for n in shape], indexing="ij")
    if periodic:
        return np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y) + 0.5 * np.exp(np.cos(2 * np.pi * (x - z)) * 3) / np.e ** 3
    r2 = (x - 0.9) ** 2 + (y - 0.85) ** 2 + (z - 0.1) ** 2
    return np.exp(-r2 / 0.004) + 0.3 * np.cos(3 * x + 2 * y) * (1 + z)


def boundary(R, W, out):
    rows = [["order", "size", "boundary", "sigma %", "max err / (eps ||u||)"]]
    worst = 0.0
    for order in (2, 4, 6):
        for n in (17, 32, 33, 37, 64):
            for periodic in (False, True):
                p = os.path.join(out, "stab_in.npy")
                np.save(p, _feature((n, n, n), periodic).astype(np.float64))
                e, _ = _encode(R, W, p, out, 1e-2, order, "all" if periodic else "none")
                if "failed" in e:
                    rows.append([order, n, "periodic" if periodic else "bounded", "failed", e["failed"]])
                    worst = float("inf")
                    continue
                c = e["error_over_eps_norm"]
                worst = max(worst, c)
                rows.append([order, n, "periodic" if periodic else "bounded", "%.3g" % (100 * e["sigma"]), "%.3f" % c])
    return {"title": "Boundary handling", "table": rows, "worst": worst, "ok": worst <= 5,
            "text": "max |u - u_eps| / (eps ||u||) at eps = 1e-2 on a field with a sharp feature near a corner, for odd, "
                    "even (embedded) and prime sizes, bounded (end points kept) and periodic; the bound the tests assert is 5. "
                    "Worst: %.3f." % worst}


def eps_sweep(R, W, out):
    p = os.path.join(out, "stab_in.npy")
    np.save(p, _feature((48, 48, 48)).astype(np.float64))
    rows = [["eps", "sigma %", "max err", "max err / (eps ||u||)"]]
    worst, sigmas = 0.0, []
    for eps in (1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5):
        e, _ = _encode(R, W, p, out, eps)
        if "failed" in e:
            rows.append(["%g" % eps, "failed", e["failed"], ""])
            worst = float("inf")
            continue
        worst = max(worst, e["error_over_eps_norm"])
        sigmas.append(e["sigma"])
        rows.append(["%g" % eps, "%.3g" % (100 * e["sigma"]), "%.3g" % e["max_error"], "%.3f" % e["error_over_eps_norm"]])
    monotone = all(a >= b for a, b in zip(sigmas, sigmas[1:]))
    return {"title": "eps from 1e-7 to 0.5", "table": rows, "ok": worst <= 5 and monotone,
            "text": "sigma falls monotonically as eps grows (%s); the error stays within 5 eps ||u|| everywhere (worst %.3f)."
                    % ("yes" if monotone else "NO", worst)}


def discontinuity(R, W, out):
    n = 65
    x = np.arange(n) / (n - 1)
    z, y, xx = np.meshgrid(x, x, x, indexing="ij")
    u = (xx + 0.3 * y > 0.55).astype(np.float64)
    p = os.path.join(out, "stab_in.npy")
    np.save(p, u)
    rows = [["order", "sigma %", "max err", "overshoot above 1", "undershoot below 0"]]
    res = {}
    for order in (2, 4, 6):
        e, wlt = _encode(R, W, p, out, 1e-3, order)
        dec = os.path.join(out, "stab_dec.npy")
        ok, _, why, _ = R.run([W, "decode", wlt, "-o", dec, "--dtype", "float64", "--json"])
        if "failed" in e or not ok:
            rows.append([order, "failed", e.get("failed", why), "", ""])
            continue
        d = np.load(dec)
        res[order] = (float(d.max() - 1), float(-d.min()))
        rows.append([order, "%.3g" % (100 * e["sigma"]), "%.3g" % e["max_error"], "%.3g" % res[order][0], "%.3g" % res[order][1]])
    # The thresholded field reproduces the jump up to eps; no ringing is left
    # beyond the threshold because the details at the jump are kept.
    ok = all(max(v) <= 5 * 1e-3 for v in res.values()) and len(res) == 3
    return {"title": "A discontinuity", "table": rows, "ok": ok,
            "text": "A plane jump from 0 to 1 encoded at eps 1e-3: interpolating wavelets of higher order ring more in the "
                    "prediction (Lagrange overshoot), but the kept details at the jump remove it down to the threshold: the "
                    "decoded field stays within [-5 eps, 1 + 5 eps]; the cost is sigma, larger for higher order."}


def integers(R, W, out):
    n = 64
    x = (np.arange(n) - n / 2 + 0.5) / (n / 8)
    z, y, xx = np.meshgrid(x, x, x, indexing="ij")
    r = np.sqrt(xx ** 2 + y ** 2 + z ** 2)
    dens = np.exp(-r) * (1 + 0.3 * np.cos(3 * xx))
    rows = [["dtype", "eps", "eps*||u||", "sigma %", "max err"]]
    sig = {}
    for dtype, scale in (("uint8", 255), ("int16", 30000)):
        q = np.round(dens / dens.max() * scale).astype(dtype)
        p = os.path.join(out, "stab_int.npy")
        np.save(p, q)
        for eps in (1e-3, 1e-2):
            e, _ = _encode(R, W, p, out, eps)
            if "failed" in e:
                rows.append([dtype, eps, "", "failed", e["failed"]])
                continue
            sig[(dtype, eps)] = e["sigma"]
            rows.append([dtype, "%g" % eps, "%.3g" % (eps * e["norm_value"]), "%.3g" % (100 * e["sigma"]), "%.3g" % e["max_error"]])
    jump = sig.get(("uint8", 1e-3), 0) / max(sig.get(("uint8", 1e-2), 1e-30), 1e-30)
    return {"title": "Integer inputs (uint8, int16)", "table": rows, "ok": len(sig) == 4,
            "text": "On uint8 data eps*||u|| falls below the quantisation step 1 between eps 1e-2 and 1e-3: sigma grows by %.1fx "
                    "because the details kept are quantisation noise; encode warns when eps*||u|| < 1. int16 data has the "
                    "headroom to go further." % jump}


def constant_zero(R, W, out):
    rows = [["field", "sigma %", "details kept", "max err"]]
    ok = True
    for name, val in (("all zero", 0.0), ("constant 3.5", 3.5)):
        p = os.path.join(out, "stab_in.npy")
        np.save(p, np.full((33, 33, 33), val))
        e, _ = _encode(R, W, p, out, 1e-2)
        if "failed" in e:
            rows.append([name, "failed", e["failed"], ""])
            ok = False
            continue
        details = sum(e.get("details_per_level", []))
        ok &= details == 0 and e["max_error"] == 0
        rows.append([name, "%.3g" % (100 * e["sigma"]), details, e["max_error"]])
    return {"title": "Constant and all-zero fields (norm 0)", "table": rows, "ok": ok,
            "text": "||u|| = 0 makes the threshold 0: no detail is nonzero, only the coarse grid is kept, and decode is exact."}


def tiny(R, W, out):
    rows = [["points per axis", "order", "levels", "sigma %", "max err"]]
    ok = True
    for n in range(2, 9):
        for order in (2, 4, 6):
            p = os.path.join(out, "stab_in.npy")
            np.save(p, _feature((n, n, n)))
            e, _ = _encode(R, W, p, out, 1e-2, order)
            if "failed" in e:
                rows.append([n, order, "failed", e["failed"], ""])
                ok = False
                continue
            ok &= e["error_over_eps_norm"] <= 5
            rows.append([n, order, e["levels"], "%.3g" % (100 * e["sigma"]), "%.3g" % e["max_error"]])
    return {"title": "Tiny grids (2 to 8 points an axis)", "table": rows, "ok": ok,
            "text": "Axes too short for a coarse grid of `order` points get no level and are stored exactly; the others "
                    "coarsen as far as their stencils allow."}


def vtk_memory(R, W, out):
    """A VTK mapper past its memory limit is recorded as failed, not fatal."""
    here = os.path.dirname(os.path.abspath(__file__))
    p = os.path.join(out, "stab_in.npy")
    np.save(p, _feature((40, 40, 40)))
    wlt = os.path.join(out, "stab_vtk.wlt.h5")
    mesh = os.path.join(out, "stab_vtk.vtu")
    rows = [["memory limit", "result"]]
    ok1, _, why1, _ = R.run([W, "encode", p, "-o", wlt, "--eps", "1e-3", "--json"])
    ok2, _, why2, _ = R.run([W, "convert", wlt, "-o", mesh, "--cells", "tetra", "--json"])
    if not (ok1 and ok2):
        return {"title": "VTK mappers past their memory limit", "table": [["setup failed", why1 or why2]], "ok": False, "text": ""}
    saved = R.memory
    results = []
    for limit in (200e6, 0):
        R.memory = limit
        okr, res, why, dt = R.run(["xvfb-run", "-a", "-n", str(100 + os.getpid() % 800), sys.executable, os.path.join(here, "vtk_render.py"), mesh,
                                   os.path.join(out, "stab_vtk.png"), "--mapper", "raycast", "--size", "200x200", "--reference", p])
        results.append(okr)
        rows.append(["%.0f MB" % (limit / 1e6) if limit else "none", "ok in %.2f s" % dt if okr else "failed: " + why])
    R.memory = saved
    return {"title": "VTK mappers past their memory limit", "table": rows, "ok": (not results[0]) and results[1],
            "text": "The same tetra mesh rendered by VTK's unstructured ray-cast mapper in a child process, once with a "
                    "200 MB address-space limit (below what VTK needs) and once without: past the limit the run fails, is "
                    "recorded as failed with its reason (the paper's hyphens), and the report goes on."}


SECTIONS = [boundary, eps_sweep, discontinuity, integers, constant_zero, tiny, vtk_memory]


def run(R, W, out):
    secs = []
    for f in SECTIONS:
        try:
            secs.append(f(R, W, out))
        except Exception as e:  # a broken section is reported, not fatal
            secs.append({"title": f.__name__, "text": "section failed: %r" % e, "ok": False})
    for name in ("stab_in.npy", "stab_int.npy", "stab_dec.npy", "stab.wlt.h5", "stab_vtk.wlt.h5"):
        try:
            os.remove(os.path.join(out, name))
        except OSError:
            pass
    return secs
