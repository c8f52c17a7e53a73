#!/usr/bin/python3
"""Opens a mesh written by `wavamr convert` with VTK's own readers and checks it.

usage: vtk_check.py MESH.vtu|MESH.vtk|MESH.vtkhdf EXPECT.json [MESH2 EXPECT2 ...]

EXPECT.json holds: reference (a .npy decoded by `wavamr decode --dtype float64`,
shape (nz, ny, nx) without unit axes), field, cell_type (VTK name), cells,
points, origin, spacing, dims, periodic, levels, compression (vtu: zlib, lz4 or
none). Checks, with VTK 9 and numpy only (independent of wavamr's code):
- the file's header (vtu): appended raw data, UInt64 headers, the compressor;
- cell and point counts, every cell of the expected type;
- the field's value at every point equals the decoded field at that grid point;
- point and cell `level` arrays (uint8) in range;
- geometry: every tetrahedron / triangle positively oriented, and the cells
  tile the input's box (their volumes add up to its volume).
Exit status 0 when everything holds; the first failure is printed.
"""
import json
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

TYPES = {"VTK_LINE": 3, "VTK_TRIANGLE": 5, "VTK_PIXEL": 8, "VTK_TETRA": 10, "VTK_VOXEL": 11}
COMPRESSORS = {"zlib": "vtkZLibDataCompressor", "lz4": "vtkLZ4DataCompressor"}


def fail(msg: str) -> None:
    print("vtk_check: FAIL: " + msg)
    sys.exit(1)


def check_header(path: str, compression: str) -> None:
    with open(path, "rb") as f:
        head = f.read(4096).decode("latin-1")
    if 'header_type="UInt64"' not in head:
        fail("no 64-bit block headers in " + path)
    if 'format="appended"' not in head:
        fail("arrays are not appended")
    with open(path, "rb") as f:
        data = f.read()
    at = data.find(b"<AppendedData")
    if at < 0 or b'encoding="raw"' not in data[at : at + 64]:
        fail("appended data is not raw binary")
    want = COMPRESSORS.get(compression)
    if want is None:
        if "compressor=" in head:
            fail("compressed although compression is none")
    elif 'compressor="%s"' % want not in head:
        fail("compressor is not %s" % want)


def check(path: str, expect_path: str) -> None:
    e = json.load(open(expect_path))
    if path.endswith(".vtu"):
        check_header(path, e.get("compression", "zlib"))
        reader = vtk.vtkXMLUnstructuredGridReader()
    elif path.endswith(".vtkhdf"):
        reader = vtk.vtkHDFReader()
    else:
        reader = vtk.vtkUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid is None or grid.GetNumberOfPoints() == 0:
        fail("VTK read no points from " + path)

    ncells, npts = grid.GetNumberOfCells(), grid.GetNumberOfPoints()
    if ncells != e["cells"]:
        fail("%d cells, expected %d" % (ncells, e["cells"]))
    if npts != e["points"]:
        fail("%d points, expected %d" % (npts, e["points"]))
    types = vtk_to_numpy(grid.GetCellTypesArray())
    if not np.all(types == TYPES[e["cell_type"]]):
        fail("cell types %s, expected all %s" % (np.unique(types), e["cell_type"]))

    pts = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    origin, spacing, dims = np.array(e["origin"]), np.array(e["spacing"]), np.array(e["dims"])
    idx = np.rint((pts - origin) / spacing).astype(np.int64)
    if np.abs(idx * spacing + origin - pts).max() > 1e-4 * spacing.max() * max(dims):
        fail("points are not on the fine grid")
    for a in range(3):
        hi = dims[a] if e["periodic"][a] else dims[a] - 1
        if idx[:, a].min() < 0 or idx[:, a].max() > max(hi, 0):
            fail("points outside the input's box along axis %d" % a)
        if e["periodic"][a]:
            idx[:, a] %= dims[a]

    ref = np.load(e["reference"]).astype(np.float64).reshape(dims[2], dims[1], dims[0])
    arr = grid.GetPointData().GetArray(e["field"])
    if arr is None:
        fail("no point array named " + e["field"])
    u = vtk_to_numpy(arr).astype(np.float64)
    want = ref[idx[:, 2], idx[:, 1], idx[:, 0]]
    err = np.abs(u - want).max()
    if err > 1e-12 * max(1.0, np.abs(ref).max()):
        fail("field differs from the decoded volume by %g" % err)

    plev = grid.GetPointData().GetArray("level")
    clev = grid.GetCellData().GetArray("level")
    if plev is None or clev is None:
        fail("missing point or cell array 'level'")
    if plev.GetDataType() != vtk.VTK_UNSIGNED_CHAR or clev.GetDataType() != vtk.VTK_UNSIGNED_CHAR:
        fail("level arrays are not uint8")
    pl, cl = vtk_to_numpy(plev), vtk_to_numpy(clev)
    if pl.max() > e["levels"] or cl.max() > e["levels"]:
        fail("a level past the finest")

    # Geometry from the connectivity, with numpy.
    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).astype(np.int64)
    k = {3: 2, 5: 3, 8: 4, 10: 4, 11: 8}[TYPES[e["cell_type"]]]
    c = pts[conn.reshape(ncells, k)]
    used = [a for a in range(3) if dims[a] > 1]
    box = np.prod([(dims[a] if e["periodic"][a] else dims[a] - 1) * spacing[a] for a in used])
    t = TYPES[e["cell_type"]]
    if t == 10:
        m = np.stack([c[:, 1] - c[:, 0], c[:, 2] - c[:, 0], c[:, 3] - c[:, 0]], axis=1)
        vol = np.linalg.det(m) / 6.0
        if vol.min() <= 0:
            fail("%d tetrahedra are not positively oriented" % int((vol <= 0).sum()))
        # VTK's own volume agrees on a sample.
        for i in range(0, ncells, max(1, ncells // 50)):
            p = [c[i, q] for q in range(4)]
            if abs(vtk.vtkTetra.ComputeVolume(*p) - vol[i]) > 1e-6 * abs(vol[i]):
                fail("VTK's tetra volume differs at cell %d" % i)
        total = vol.sum()
    elif t == 11:
        ext = c[:, 7] - c[:, 0]
        for q in range(8):
            off = np.stack([ext[:, a] * ((q >> a) & 1) for a in range(3)], axis=1)
            if np.abs(c[:, q] - c[:, 0] - off).max() > 1e-4:
                fail("voxel corner %d is not in VTK_VOXEL order" % q)
        total = np.prod(ext, axis=1).sum()
    elif t == 5:
        a0, a1 = used
        d1, d2 = c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]
        cross = d1[:, a0] * d2[:, a1] - d1[:, a1] * d2[:, a0]
        if cross.min() <= 0:
            fail("triangles not counter-clockwise")
        total = cross.sum() / 2
    elif t == 8:
        ext = c[:, 3] - c[:, 0]
        total = np.prod(ext[:, used], axis=1).sum()
    else:
        total = np.abs(c[:, 1] - c[:, 0]).max(axis=1).sum()
    if abs(total - box) > 1e-5 * box:
        fail("cells cover %g, the box is %g" % (total, box))
    print("vtk_check: OK %s: %d %s, %d points, max error %g" % (path, ncells, e["cell_type"], npts, err))


def main() -> None:
    args = sys.argv[1:]
    if len(args) < 2 or len(args) % 2:
        print(__doc__)
        sys.exit(2)
    for i in range(0, len(args), 2):
        check(args[i], args[i + 1])


if __name__ == "__main__":
    main()
