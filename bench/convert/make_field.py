#!/usr/bin/python3
"""Writes a convection-like test field as .npy (float32, shape (n, n, n)).

Stands in for the seed paper's Rayleigh-Benard data (Ra = 1e10) until
`wavamr sample convection` exists: a temperature-like field with thin thermal
boundary layers at the bottom and top walls (tanh), many thin rising and
falling plumes (Gaussian stems that meander, with mushroom caps), and a
turbulent background (a Gaussian random field with a Kolmogorov spectrum and a
dissipation cutoff), calm at the walls. Deterministic for a given --seed.

usage: make_field.py OUT.npy [--n 256] [--plumes 300] [--wmin 0.003] [--wmax 0.03] [--kd 80] [--amplitude 0.08] [--seed 7]
"""
import argparse

import numpy as np


def convection(n: int, plumes: int, wmin: float, wmax: float, kd: float, amplitude: float, seed: int) -> np.ndarray:
    ax = np.linspace(0.0, 1.0, n)
    z = ax[:, None, None]
    y = ax[None, :, None]
    x = ax[None, None, :]
    rng = np.random.default_rng(seed)
    delta = 0.01  # boundary-layer thickness (in units of the box)
    t = 0.5 * np.ones((n, n, n))
    t += 0.5 * (1 - np.tanh(z / delta)) - 0.5 * (1 - np.tanh((1 - z) / delta))
    for k in range(plumes):
        cx, cy = rng.uniform(0.08, 0.92, 2)
        sign = 1.0 if k % 2 == 0 else -1.0
        width = np.exp(rng.uniform(np.log(wmin), np.log(wmax)))
        height = rng.uniform(0.35, 0.9)
        zz = z if sign > 0 else 1 - z
        # stems meander with height
        px = cx + 0.04 * np.sin(2 * np.pi * (zz * rng.uniform(1, 3) + rng.uniform()))
        py = cy + 0.04 * np.cos(2 * np.pi * (zz * rng.uniform(1, 3) + rng.uniform()))
        r2 = (x - px) ** 2 + (y - py) ** 2
        stem = np.exp(-r2 / (2 * width ** 2)) * 0.5 * (1 - np.tanh((zz - height) / 0.02))
        cap = np.exp(-(r2 / (2 * (3 * width) ** 2) + (zz - height) ** 2 / (2 * (1.5 * width) ** 2)))
        t += sign * 0.3 * (stem + cap)
    # turbulent background: a Gaussian random field with a Kolmogorov
    # spectrum E(k) ~ k^(-5/3) (Fourier amplitude k^(-11/6) in 3-D) and a
    # Gaussian dissipation cutoff at kd (in box wavenumbers).
    kx = np.fft.fftfreq(n, 1.0 / n)[:, None, None]
    ky = np.fft.fftfreq(n, 1.0 / n)[None, :, None]
    kz = np.fft.rfftfreq(n, 1.0 / n)[None, None, :]
    k = np.sqrt(kx ** 2 + ky ** 2 + kz ** 2)
    k[0, 0, 0] = 1.0
    spec = k ** (-11.0 / 6.0) * np.exp(-((k / kd) ** 2))
    spec[0, 0, 0] = 0.0
    phase = rng.uniform(0, 2 * np.pi, spec.shape)
    noise = np.fft.irfftn(spec * np.exp(1j * phase), s=(n, n, n))
    del kx, ky, kz, k, spec, phase
    noise *= amplitude / np.abs(noise).max()
    t += noise * np.sin(np.pi * z)  # calm at the walls
    return t.astype(np.float32)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--n", type=int, default=256)
    p.add_argument("--plumes", type=int, default=300)
    p.add_argument("--wmin", type=float, default=0.003, help="thinnest plume (box units)")
    p.add_argument("--wmax", type=float, default=0.03, help="widest plume (box units)")
    p.add_argument("--kd", type=float, default=80.0, help="dissipation wavenumber of the background")
    p.add_argument("--amplitude", type=float, default=0.08, help="peak of the turbulent background")
    p.add_argument("--seed", type=int, default=7)
    a = p.parse_args()
    np.save(a.out, convection(a.n, a.plumes, a.wmin, a.wmax, a.kd, a.amplitude, a.seed))


if __name__ == "__main__":
    main()
