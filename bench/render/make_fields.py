#!/usr/bin/python3
"""Smooth test fields for the render benchmark (written here, not sample data):
  hydrogen   electron density |psi_320|^2 + |psi_211|^2-like mix on [-20, 20]^3 (Bohr radii)
  convection a Rayleigh-Benard-like temperature: thin boundary layers at the
             bottom and top (y), rising and sinking plumes, periodic in x and z.
Usage: make_fields.py NAME N OUT.npy  (float32, shape (N, N, N))."""
import sys

import numpy as np


def hydrogen(n):
    """Superposed densities of hydrogen orbitals 1s, 2p_x (shifted) and 3d_z2:
    the 1s cusp at the nucleus and the lobes' edges need fine wavelets."""
    x = np.linspace(-16.0, 16.0, n)
    z, y, xx = np.meshgrid(x, x, x, indexing="ij")
    r = np.sqrt(xx * xx + y * y + z * z) + 1e-12
    cos_t = y / r  # 3d lobes along y: upright in the default view
    d100 = np.exp(-2 * r)
    d320 = r ** 4 * np.exp(-2 * r / 3) * (3 * cos_t ** 2 - 1) ** 2 / 200.0
    rx = np.sqrt((xx - 5) ** 2 + y * y + z * z) + 1e-12
    d210 = 0.4 * rx ** 2 * np.exp(-rx) * ((xx - 5) / rx) ** 2
    d = d100 + d320 + d210
    return (d / d.max()).astype(np.float32)


def convection(n):
    """Temperature of a Rayleigh-Benard-like cell, gravity along y (upright in
    the default view): thin hot and cold boundary layers at the bottom and top,
    rising hot and sinking cold plumes; periodic in x and z."""
    s = np.arange(n) / n  # periodic in x, z
    yc = np.linspace(0.0, 1.0, n)
    z, y, x = np.meshgrid(s, yc, s, indexing="ij")
    delta = 0.03
    base = 0.5 + 0.5 * (np.exp(-y / delta) - np.exp(-(1 - y) / delta))
    plumes = np.zeros_like(x)
    rng = np.random.default_rng(5)
    for k in range(9):
        cx, cz = rng.random(2)
        w = 0.02 + 0.04 * rng.random()
        sign = 1 if k % 2 == 0 else -1
        dx = np.sin(np.pi * (x - cx)) / np.pi
        dz = np.sin(np.pi * (z - cz)) / np.pi
        rad = np.exp(-(dx * dx + dz * dz) / (w * w))
        vert = np.clip(y if sign > 0 else 1 - y, 0, 1) ** 0.5
        plumes += sign * 0.35 * rad * vert * (1 - 0.3 * np.cos(6 * np.pi * y))
    t = base + plumes + 0.02 * np.sin(4 * np.pi * x) * np.sin(2 * np.pi * z) * np.sin(np.pi * y)
    return np.clip(t, 0.0, 1.0).astype(np.float32)


def main():
    name, n, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    f = {"hydrogen": hydrogen, "convection": convection}[name](n)
    np.save(out, f)


if __name__ == "__main__":
    main()
