#!/usr/bin/python3
"""Writes one test volume in every layout the plane readers take, for the
streaming encode tests: DIR/f32.npy, f64.npy, u8.npy, f64big.npy (big-endian),
fortran.npy (Fortran order: read whole), f32.raw, f64big.raw, vol.h5 with
/u (float32, contiguous) and /grp/c (float64, chunked + gzip, origin/spacing).

usage: make_volumes.py DIR NX NY NZ [SEED]   (NZ = 1: a 2-D volume, shape (NY, NX))
"""
import os
import sys

import h5py
import numpy as np

d, nx, ny, nz = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
seed = int(sys.argv[5]) if len(sys.argv) > 5 else 0
os.makedirs(d, exist_ok=True)
rng = np.random.default_rng(seed)
z, y, x = np.meshgrid(np.arange(nz) / nz, np.arange(ny) / ny, np.arange(nx) / nx, indexing="ij")
u = (np.exp(-((x - 0.8) ** 2 + (y - 0.3) ** 2 + (z - 0.2) ** 2) / 0.004) + 0.4 * np.cos(4 * x + 3 * y - 2 * z)
     + rng.uniform(-1e-3, 1e-3, x.shape))
if nz == 1:
    u = u[0]
np.save(os.path.join(d, "f32.npy"), u.astype("<f4"))
np.save(os.path.join(d, "f64.npy"), u)
np.save(os.path.join(d, "u8.npy"), np.clip(u * 100 + 100, 0, 255).astype(np.uint8))
np.save(os.path.join(d, "f64big.npy"), u.astype(">f8"))
np.save(os.path.join(d, "fortran.npy"), np.asfortranarray(u.astype("<f4")))
u.astype("<f4").tofile(os.path.join(d, "f32.raw"))
u.astype(">f8").tofile(os.path.join(d, "f64big.raw"))
with h5py.File(os.path.join(d, "vol.h5"), "w") as f:
    f.create_dataset("u", data=u.astype("<f4"))
    c = f.create_dataset("grp/c", data=u, chunks=tuple(min(s, 6) for s in u.shape), compression="gzip")
    c.attrs["origin"] = [1.0, -2.0, 0.5][: u.ndim]
    c.attrs["spacing"] = [0.5, 0.25, 2.0][: u.ndim]
