#!/usr/bin/python3
"""Writes a smooth convection-like test field as .npy (float32, shape (n, n, n)).

Rayleigh-Benard-like structure: thin thermal boundary layers (tanh) at the
bottom and top walls, a few rising and falling plumes (Gaussian stems with
mushroom caps), and a weak large-scale roll. Stands in for the paper's
convection data until `wavamr sample convection` exists. Deterministic.

usage: make_field.py OUT.npy [--n 256]
"""
import argparse

import numpy as np


def convection(n: int) -> np.ndarray:
    ax = np.linspace(0.0, 1.0, n, dtype=np.float64)
    z = ax[:, None, None]
    y = ax[None, :, None]
    x = ax[None, None, :]
    delta = 0.02  # boundary-layer thickness
    t = 0.5 - 0.5 * np.tanh((z - 0.0) / delta) * 0 - 0.5 * np.tanh((z - 0.5) / 0.35)
    # hot bottom layer and cold top layer
    t = t + 0.45 * (1 - np.tanh(z / delta)) - 0.45 * (1 - np.tanh((1 - z) / delta))
    rng = np.random.default_rng(7)
    for k in range(10):
        cx, cy = rng.uniform(0.15, 0.85, 2)
        sign = 1.0 if k % 2 == 0 else -1.0
        width = rng.uniform(0.015, 0.03)
        height = rng.uniform(0.45, 0.8)
        r2 = (x - cx) ** 2 + (y - cy) ** 2
        zz = z if sign > 0 else 1 - z
        stem = np.exp(-r2 / (2 * width ** 2)) * 0.5 * (1 - np.tanh((zz - height) / 0.03))
        cap = np.exp(-(r2 / (2 * (3 * width) ** 2) + (zz - height) ** 2 / (2 * (1.5 * width) ** 2)))
        t = t + sign * 0.35 * (stem + cap)
    t = t + 0.05 * np.sin(np.pi * x) * np.sin(2 * np.pi * y) * np.sin(np.pi * z)
    return t.astype(np.float32)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--n", type=int, default=256)
    a = p.parse_args()
    np.save(a.out, convection(a.n))


if __name__ == "__main__":
    main()
