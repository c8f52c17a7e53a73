"""Checks a wavamr conversion of a WABBIT file with the real readers: h5py reads
the blocks, VTK reads the .vtu; every mesh point that is a block node must carry
that node's value exactly (finest block wins), and every block node must be a
mesh point. Usage: wabbit_check.py FILE.h5 MESH.vtu"""
import sys

import h5py
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

h5path, vtu = sys.argv[1], sys.argv[2]
with h5py.File(h5path, "r") as f:
    B = f["blocks"][...]
    dim = B.ndim - 1
    origin = f["coords_origin"][...][:, ::-1]
    spacing = f["coords_spacing"][...][:, ::-1]
    domain = f["blocks"].attrs["domain-size"][:dim]
    field = None
# Ghost points: the stored block is Bs + 2g + 1 points; find the g for which
# every block's origin (shifted by g points) is a multiple of its width Bs*dx.
m = B.shape[-1] - 1
ghosts = None
for g in range(0, m // 2 + 1):
    bs = m - 2 * g
    t = origin / spacing + g
    if bs > 0 and np.all(np.abs(t / bs - np.round(t / bs)) < 1e-6):
        ghosts = g
        break
assert ghosts is not None, "cannot place the blocks"
bs = m - 2 * ghosts
sl = (slice(None),) + (slice(ghosts, ghosts + bs + 1),) * dim
B = B[sl]
origin = origin + ghosts * spacing
levels = np.round(np.log2(domain[0] / (spacing[:, 0] * bs))).astype(int)
Lmax = levels.max()
h = spacing[levels == Lmax][0]
nodes = {}
for b in np.argsort(levels, kind="stable"):
    s = int(round(spacing[b, 0] / h[0]))
    lo = np.round(origin[b] / h).astype(int)
    data = B[b]
    it = np.ndindex(*data.shape)
    for idx in it:  # idx is (z, y, x) or (y, x)
        c = tuple(lo[a] + s * idx[dim - 1 - a] for a in range(dim))
        nodes[c] = data[idx]
r = vtkXMLUnstructuredGridReader()
r.SetFileName(vtu)
r.Update()
g = r.GetOutput()
pts = vtk_to_numpy(g.GetPoints().GetData()).astype(np.float64)
name = g.GetPointData().GetArrayName(0)
vals = vtk_to_numpy(g.GetPointData().GetArray(0)).astype(np.float64)
fine_cells = np.round(domain / h).astype(int)
worst, matched = 0.0, set()
for p, v in zip(pts, vals):
    c = tuple(int(round(p[a] / h[a])) for a in range(dim))
    cw = tuple(c[a] % fine_cells[a] for a in range(dim))  # periodic duplicate plane
    key = c if c in nodes else cw if cw in nodes else None
    if key is None:
        continue
    matched.add(key)
    worst = max(worst, abs(nodes[key] - v))
missing = [k for k in nodes if k not in matched and tuple(k[a] % fine_cells[a] for a in range(dim)) not in matched]
print({"points": len(pts), "block_nodes": len(nodes), "matched": len(matched), "worst": worst, "array": name})
ok = worst <= 1e-12 * max(1.0, float(np.abs(B).max())) and not missing
if not ok:
    print("worst %g, %d block nodes missing from the mesh" % (worst, len(missing)), file=sys.stderr)
sys.exit(0 if ok else 1)
