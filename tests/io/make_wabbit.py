"""Writes small files in WABBIT's HDF5 layout (an independent writer, h5py) for the
reader tests. Values are f(x, y, z) sampled at each node, so every block's data is
known exactly. Usage: make_wabbit.py OUT.h5 DIM VERSION GHOSTS MODE [TIME]
VERSION: new (block_treecode_num + level, 20240410) or old (block_treecode, 20231602)
MODE: full, pruned, overlap, outside, badshape, badorigin, mismatch, periodic (full, all axes
periodic), ungraded (a level-3 corner block beside level-1 blocks: a 4:1 jump)"""
import sys
import h5py
import numpy as np

out, dim, version, ghosts, mode = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), sys.argv[5]
time_attr = float(sys.argv[6]) if len(sys.argv) > 6 else 0.5
Bs, max_level = 8, 4


def f(x, y, z):
    return np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y) + z * z + 0.25 * x


def digit(bx, by, bz):  # bit 0 is y, bit 1 is x, bit 2 is z
    return by | (bx << 1) | (bz << 2)


# Level-1 blocks everywhere, except that the block at index (1, 0, 0) is split
# into level-2 children. Indices are (x, y, z) on the block's level.
blocks = []
for idx in np.ndindex(*([2] * dim)):
    idx = tuple(idx) + (0,) * (3 - dim)
    if idx == (1, 0, 0):
        for c in np.ndindex(*([2] * dim)):
            c = tuple(c) + (0,) * (3 - dim)
            blocks.append((2, (2 + c[0], c[1], c[2])))
    else:
        blocks.append((1, idx))
if mode == "ungraded":
    # Split the level-2 block at (2, 0, 0) once more: level-3 blocks touch level-1 ones.
    blocks = [b for b in blocks if b != (2, (2, 0, 0))]
    for c in np.ndindex(*([2] * dim)):
        c = tuple(c) + (0,) * (3 - dim)
        blocks.append((3, (4 + c[0], c[1], c[2])))
if mode == "pruned":
    blocks = [b for b in blocks if b != (1, (0, 1, 0))]
if mode == "overlap":
    blocks.append((1, (1, 0, 0)))  # the parent of the level-2 blocks

N = len(blocks)
g = ghosts
n = Bs + 2 * g + 1
data = np.zeros((N,) + (n,) * dim)
origin = np.zeros((N, dim))
spacing = np.zeros((N, dim))
treecode_num = np.zeros(N, dtype=np.int64)
treecode_old = -np.ones((N, max_level), dtype=np.int32)
levels = np.zeros(N, dtype=np.int32)
for b, (L, idx) in enumerate(blocks):
    dx = 1.0 / (2 ** L * Bs)
    x0 = [idx[a] / 2 ** L - g * dx for a in range(3)]
    t = np.arange(n) * dx
    if dim == 3:
        Z, Y, X = np.meshgrid(x0[2] + t, x0[1] + t, x0[0] + t, indexing="ij")
        data[b] = f(X, Y, Z)
    else:
        Y, X = np.meshgrid(x0[1] + t, x0[0] + t, indexing="ij")
        data[b] = f(X, Y, 0.0)
    origin[b] = [x0[a] for a in range(dim)][::-1]  # columns reversed: (z, y, x)
    spacing[b] = [dx] * dim
    levels[b] = L
    for l in range(1, L + 1):
        bits = [(idx[a] >> (L - l)) & 1 for a in range(3)]
        d = digit(bits[0], bits[1], bits[2] if dim == 3 else 0)
        treecode_num[b] += d << ((max_level - l) * dim)
        treecode_old[b, l - 1] = d
if mode == "outside":
    treecode_num[0] |= 1 << (max_level * dim)
    treecode_old[0, 0] = 2 ** dim
if mode == "mismatch":
    data[1][..., g] += 0.5  # the x = 0 face of block 1, shared with block 0
if mode == "badorigin":
    origin[1, 0] += 0.01
if mode == "badshape":
    data = data[..., :-g - 2] if g else data[..., :-2]

with h5py.File(out, "w") as h:
    ds = h.create_dataset("blocks", data=data)
    ds.attrs["block-size"] = np.array([Bs + 2 * g, Bs + 2 * g, Bs + 2 * g if dim == 3 else 1], dtype=np.int32)
    ds.attrs["domain-size"] = np.ones(dim)
    ds.attrs["time"] = np.array([time_attr])
    ds.attrs["iteration"] = np.array([7], dtype=np.int32)
    ds.attrs["total_number_blocks"] = np.array([N], dtype=np.int32)
    ds.attrs["periodic_BC"] = (np.ones if mode == "periodic" else np.zeros)(3, dtype=np.int32)
    ds.attrs["symmetry_BC"] = np.zeros(3, dtype=np.int32)
    h.create_dataset("coords_origin", data=origin)
    h.create_dataset("coords_spacing", data=spacing)
    h.create_dataset("refinement_status", data=np.zeros(N, dtype=np.int32))
    h.create_dataset("procs", data=np.zeros(N, dtype=np.int32))
    h.create_dataset("lgt_ids", data=np.arange(N, dtype=np.int32))
    if version == "new":
        ds.attrs["version"] = np.array([20240410], dtype=np.int32)
        ds.attrs["max_level"] = np.array([max_level], dtype=np.int32)
        ds.attrs["dim"] = np.array([dim], dtype=np.int32)
        h.create_dataset("block_treecode_num", data=treecode_num)
        h.create_dataset("level", data=levels)
    else:
        ds.attrs["version"] = np.array([20231602], dtype=np.int32)
        h.create_dataset("block_treecode", data=treecode_old)
