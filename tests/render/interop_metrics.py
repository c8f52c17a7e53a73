#!/usr/bin/python3
"""wavamr compare against an independent numpy/scipy computation of the same
metrics (RMSE, PSNR, SSIM on Rec. 601 luminance with the 11x11 sigma-1.5
Gaussian window of Wang et al. 2004, max difference, share above threshold),
on PNGs written by PIL in several colour types (RGB, RGBA, gray, palette,
16-bit gray) and on images rendered by wavamr itself.
Usage: interop_metrics.py WAVAMR_BINARY"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image
from scipy.signal import convolve2d

WAVAMR = sys.argv[1]


def as_rgb(path):
    """RGB as the documented rule: gray expanded, alpha composited over black
    with integer rounding (v * a + 127) // 255, 16-bit reduced to the high byte."""
    im = Image.open(path)
    if im.mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
    if im.mode in ("I;16", "I;16B", "I"):
        a = (np.array(im, dtype=np.uint32) >> 8).astype(np.int64)
        return np.stack([a, a, a], axis=-1)
    a = np.array(im).astype(np.int64)
    if a.ndim == 2:
        a = np.stack([a, a, a], axis=-1)
    elif a.shape[2] == 2:
        g, al = a[..., 0], a[..., 1]
        v = (g * al + 127) // 255
        a = np.stack([v, v, v], axis=-1)
    elif a.shape[2] == 4:
        a = (a[..., :3] * a[..., 3:4] + 127) // 255
    return a


def ssim(x, y):
    k = 11
    g = np.exp(-((np.arange(k) - k // 2) ** 2) / (2 * 1.5 ** 2))
    w = np.outer(g, g)
    w /= w.sum()
    f = lambda img: convolve2d(img, w[::-1, ::-1], mode="valid")
    mx, my = f(x), f(y)
    vx, vy, cxy = f(x * x) - mx * mx, f(y * y) - my * my, f(x * y) - mx * my
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    s = ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))
    return s.mean()


def reference(pa, pb, threshold):
    a, b = as_rgb(pa).astype(np.float64), as_rgb(pb).astype(np.float64)
    d = np.abs(a - b)
    rmse = np.sqrt(np.mean(d * d))
    lum = lambda im: 0.299 * im[..., 0] + 0.587 * im[..., 1] + 0.114 * im[..., 2]
    return {
        "rmse": rmse,
        "psnr_db": None if rmse == 0 else 20 * np.log10(255 / rmse),
        "ssim": ssim(lum(a), lum(b)),
        "max_abs_diff": d.max(),
        "differing_share": np.mean(d.max(axis=2) > threshold),
    }


def compare(pa, pb, threshold=4):
    out = subprocess.run([WAVAMR, "compare", pa, pb, "--json", "--threshold", str(threshold)],
                         check=True, capture_output=True, text=True).stdout
    got, ref = json.loads(out), reference(pa, pb, threshold)
    for key, want in ref.items():
        have = got[key]
        if want is None:
            assert have is None, (key, have)
            continue
        assert abs(have - want) <= 1e-9 * max(1.0, abs(want)), (pa, pb, key, have, want)
    return got


def main():
    rng = np.random.default_rng(3)
    h, w = 61, 83
    yy, xx = np.mgrid[0:h, 0:w]
    base = np.stack([128 + 100 * np.sin(xx / 7.0), 128 + 90 * np.cos(yy / 5.0), (xx + 2 * yy) % 256], axis=-1)
    a8 = np.clip(base, 0, 255).astype(np.uint8)
    b8 = np.clip(base + rng.normal(0, 6, base.shape), 0, 255).astype(np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        p = lambda name: os.path.join(tmp, name)
        Image.fromarray(a8, "RGB").save(p("a.png"))
        Image.fromarray(b8, "RGB").save(p("b.png"))
        alpha = (255 * (xx / (w - 1))).astype(np.uint8)[..., None]
        Image.fromarray(np.concatenate([b8, alpha], axis=2), "RGBA").save(p("b_rgba.png"))
        Image.fromarray(b8[..., 1], "L").save(p("b_gray.png"))
        Image.fromarray(np.stack([b8[..., 1], alpha[..., 0]], axis=-1), "LA").save(p("b_la.png"))
        Image.fromarray(b8, "RGB").convert("P", palette=Image.ADAPTIVE, colors=64).save(p("b_pal.png"))
        Image.fromarray((b8[..., 0].astype(np.uint16) * 257 + 55).astype(np.uint16), "I;16").save(p("b_16.png"))
        for other in ["b.png", "b_rgba.png", "b_gray.png", "b_la.png", "b_pal.png", "b_16.png"]:
            for t in (0, 4, 20):
                compare(p("a.png"), p(other), t)
        same = compare(p("a.png"), p("a.png"))
        assert same["rmse"] == 0 and same["psnr_db"] is None and abs(same["ssim"] - 1) < 1e-12

        # Images rendered by wavamr: a volume written as .npy, two methods.
        n = 33
        g = np.linspace(0, 1, n)
        z, y, x = np.meshgrid(g, g, g, indexing="ij")
        vol = np.exp(-((x - 0.4) ** 2 + (y - 0.55) ** 2 + (z - 0.5) ** 2) / 0.03) + 0.3 * np.exp(-((x - 0.7) ** 2 + (y - 0.3) ** 2 + (z - 0.6) ** 2) / 0.005)
        np.save(p("v.npy"), vol)
        run = lambda *args: subprocess.run([WAVAMR, *args], check=True, capture_output=True)
        run("encode", p("v.npy"), "-o", p("v.wlt.h5"), "--eps", "3e-2")
        run("render", p("v.npy"), "-o", p("ru.png"), "--size", "96x80", "--azimuth", "30")
        run("render", p("v.wlt.h5"), "-o", p("rw.png"), "--size", "96x80", "--azimuth", "30", "--coarse", "9",
            "--scaling-cutoff", "1", "--wavelet-cutoff", "2")
        got = compare(p("ru.png"), p("rw.png"))
        assert got["rmse"] > 0, got
    print("compare metrics agree with numpy/scipy")


if __name__ == "__main__":
    main()
