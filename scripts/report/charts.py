"""Charts of a wavamr report (matplotlib, PNG and SVG)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save(fig, out, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, "charts", "%s.%s" % (name, ext)), dpi=110, bbox_inches="tight")
    plt.close(fig)


def ok(d):
    return isinstance(d, dict) and "failed" not in d


def make_all(report, out):
    rows = [r for r in report["rows"] if "failed" not in r]
    if not rows:
        return
    rate(report, out)
    eps = [r["eps"] for r in rows]

    # Pareto: render time against image error, every method and eps.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    any_point = False
    for m in report["renderers"]:
        pts = [(r["render"][m]["seconds"], r["render"][m]["psnr"], r["eps"]) for r in rows
               if ok(r.get("render", {}).get(m)) and r["render"][m].get("psnr") is not None and r["render"][m]["psnr"] != float("inf")]
        if not pts:
            continue
        any_point = True
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
        for t, q, e in pts:
            ax.annotate("%g" % e, (t, q), fontsize=7, xytext=(3, 3), textcoords="offset points")
    # The front: points not beaten in both time and PSNR.
    allp = [(r["render"][m]["seconds"], r["render"][m]["psnr"]) for r in rows for m in report["renderers"]
            if ok(r.get("render", {}).get(m)) and r["render"][m].get("psnr") not in (None, float("inf"))]
    front = [p for p in allp if not any(q[0] <= p[0] and q[1] >= p[1] and q != p for q in allp)]
    front.sort()
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=0.8, label="Pareto front")
    if allp and max(p[0] for p in allp) > 20 * min(p[0] for p in allp):
        ax.set_xscale("log")
    ax.set_xlabel("render time (s)")
    ax.set_ylabel("PSNR against the uniform ground truth (dB)" if not report.get("reference_field") else
                  "PSNR against the decoded reference field (dB)")
    ax.set_title("Speed against accuracy (labels: eps)")
    if any_point:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out, "pareto")

    # File size against eps per format.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(eps, [r["F"] / 1e6 for r in rows], "o-", label="wavelet .wlt.h5")
    for f in report["formats"]:
        pts = [(r["eps"], r["formats"][f]["bytes"] / 1e6) for r in rows if ok(r["formats"].get(f)) and r["formats"][f].get("bytes")]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f)
    z = [(r["eps"], r["zfp"]["bytes"] / 1e6) for r in rows if ok(r.get("zfp")) and r["zfp"].get("bytes")]
    if z:
        ax.plot([p[0] for p in z], [p[1] for p in z], "s--", label="ZFP (same max error)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("eps")
    ax.set_ylabel("file size (MB)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("File size against eps")
    save(fig, out, "sizes")

    # sigma and sigma_amr against eps.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(eps, [100 * r["sigma"] for r in rows], "o-", label="sigma (wavelet points)")
    sa = [(r["eps"], 100 * r["sigma_amr"]) for r in rows if r.get("sigma_amr") is not None]
    if sa:
        ax.plot([p[0] for p in sa], [p[1] for p in sa], "s-", label="sigma_amr (AMR nodes)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("eps")
    ax.set_ylabel("% of the uniform grid")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("Compression against eps")
    save(fig, out, "sigma")

    # Render time against sigma (the paper's Figure 5).
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for m in report["renderers"]:
        pts = [(100 * r["sigma"], r["render"][m]["seconds"]) for r in rows if ok(r.get("render", {}).get(m))]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
    ax.set_xlabel("sigma (%)")
    ax.set_ylabel("render time (s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("Render time against compression")
    save(fig, out, "render_time")

    # Conversion time and memory per format.
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for f in report["formats"]:
        pts = [(r["eps"], r["formats"][f]["seconds"], (r["formats"][f].get("peak_rss") or 0) / 1e6) for r in rows if ok(r["formats"].get(f))]
        if pts:
            axs[0].plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f)
            axs[1].plot([p[0] for p in pts], [p[2] for p in pts], "o-", label=f)
    for ax, lab in zip(axs, ("conversion seconds", "peak memory (MB)")):
        ax.set_xscale("log")
        ax.set_xlabel("eps")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out, "convert_time")


def rate(report, out):
    """Bits per value against max error and against PSNR: the wavelet file and
    ZFP at the same max error and at the same PSNR."""
    rows = [r for r in report["rows"] if "failed" not in r and r.get("bits_per_value")]
    if not rows:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    ours = [(r["max_error"], r.get("psnr"), r["bits_per_value"], r["eps"]) for r in rows if r.get("max_error")]
    zm = [(r["zfp"]["max_error"], r["zfp"]["bits_per_value"]) for r in rows if ok(r.get("zfp")) and r["zfp"].get("max_error")]
    zp = [(r["zfp_psnr"]["psnr"], r["zfp_psnr"]["bits_per_value"]) for r in rows if ok(r.get("zfp_psnr")) and r["zfp_psnr"].get("psnr")]
    if ours:
        a1.plot([o[0] for o in ours], [o[2] for o in ours], "o-", label="wavamr .wlt.h5")
        for o in ours:
            a1.annotate("%g" % o[3], (o[0], o[2]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        pts = [o for o in ours if o[1] not in (None, float("inf"))]
        a2.plot([o[1] for o in pts], [o[2] for o in pts], "o-", label="wavamr .wlt.h5")
    if zm:
        a1.plot([z[0] for z in zm], [z[1] for z in zm], "s--", label="ZFP -a (same max error)")
    if zp:
        a2.plot([z[0] for z in zp], [z[1] for z in zp], "s--", label="ZFP -a (same PSNR)")
    a1.set_xscale("log")
    a1.set_yscale("log")
    a2.set_yscale("log")
    a1.set_xlabel("max error")
    a2.set_xlabel("PSNR of the field (dB)")
    for a in (a1, a2):
        a.set_ylabel("bits per value")
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
    a1.set_title("Rate against max error (labels: eps)")
    a2.set_title("Rate against PSNR")
    save(fig, out, "rate")


def difference_images(report, out):
    """|rendering - reference| per pixel (largest of R, G, B) for every renderer
    and eps, all on one colour scale (the largest difference of any of them)
    with a colour bar, replacing compare's images (each scaled to its own max)."""
    import matplotlib.image as mpimg
    import numpy as np
    ref_path = os.path.join(out, "img", "uniform.png")
    if not os.path.exists(ref_path):
        return
    ref = mpimg.imread(ref_path)[..., :3].astype(np.float64)
    diffs = []
    for row in report["rows"]:
        tag = ("%g" % row["eps"]).replace(".", "p")
        for r in report["renderers"]:
            p = os.path.join(out, "img", "%s_%s.png" % (r, tag))
            if not os.path.exists(p):
                continue
            im = mpimg.imread(p)[..., :3].astype(np.float64)
            if im.shape != ref.shape:
                continue
            diffs.append((os.path.join(out, "img", "%s_%s_diff.png" % (r, tag)), np.abs(im - ref).max(axis=2), r, row["eps"]))
    if not diffs:
        return
    vmax = max(float(d[1].max()) for d in diffs) or 1.0
    report["difference_scale"] = vmax
    for path, d, r, eps in diffs:
        h, w = d.shape
        fig, ax = plt.subplots(figsize=(w / 100 + 1.2, h / 100 + 0.4))
        m = ax.imshow(d, cmap="magma", vmin=0, vmax=vmax, interpolation="nearest")
        ax.set_axis_off()
        ax.set_title("%s, eps %g" % (r, eps), fontsize=8)
        fig.colorbar(m, ax=ax, fraction=0.046, pad=0.03).ax.tick_params(labelsize=7)
        fig.savefig(path, dpi=100, bbox_inches="tight")
        plt.close(fig)
