#!/usr/bin/python3
"""Checks a .vtkhdf written by `wavamr convert` against the .vtu of the same conversion.

usage: vtkhdf_compare.py [--parts P] MESH.vtkhdf|MESH.pvtu MESH.vtu COMPRESSION [MESH2 MESH2.vtu COMPRESSION2 ...]

Reads the .vtkhdf with VTK 9.1's vtkHDFReader (a .pvtu of P pieces with
vtkXMLPUnstructuredGridReader, its layout unchecked) and the .vtu with
vtkXMLUnstructuredGridReader (VTK's own readers, no wavamr code) and checks:
- the HDF5 layout with h5py: /VTKHDF Version [1, 0] and Type "UnstructuredGrid",
  the partition count (P, default 1), every dataset's filter (zlib: shuffle
  + deflate, lz4: the LZ4 filter 32004, none: contiguous);
- the same points, cells (types and node ids, as VTK sees them) and the same
  point arrays (the field, level) and cell array (level), exactly, when there is
  one partition; with several, the same cells as sets of node positions, and
  the same (position, value, level) triples.
Exit 0 when everything holds; the first failure is printed.
"""
import sys

import h5py
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(msg):
    print("vtkhdf_compare: FAIL: " + msg)
    sys.exit(1)


def read(reader, path):
    reader.SetFileName(path)
    reader.Update()
    g = reader.GetOutput()
    if g is None or g.GetNumberOfCells() == 0:
        fail("VTK read no cells from " + path)
    return g


def arrays(attrs):
    return {attrs.GetArrayName(i): vtk_to_numpy(attrs.GetArray(i)) for i in range(attrs.GetNumberOfArrays())}


def check_layout(path, compression, parts):
    with h5py.File(path, "r") as f:
        if "VTKHDF" not in f:
            fail("no /VTKHDF group")
        g = f["VTKHDF"]
        if list(g.attrs["Version"]) != [1, 0]:
            fail("Version %s" % g.attrs["Version"])
        t = g.attrs["Type"]
        if (t.decode() if isinstance(t, bytes) else t) != "UnstructuredGrid":
            fail("Type %r" % t)
        for name in ("NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"):
            if g[name].shape != (parts,):
                fail("%s has shape %s, expected (%d,)" % (name, g[name].shape, parts))
        n, c, k = (np.asarray(g[x][()]) for x in ("NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"))
        if g["Points"].shape != (n.sum(), 3) or g["Types"].shape != (c.sum(),) or g["Connectivity"].shape != (k.sum(),) \
                or g["Offsets"].shape != (c.sum() + parts,):
            fail("dataset lengths do not add up to the partitions' counts")
        for name in ("Points", "Connectivity", "Offsets", "Types", "PointData/level", "CellData/level"):
            d = g[name]
            filters = d.id.get_create_plist()
            ids = [filters.get_filter(i)[0] for i in range(filters.get_nfilters())]
            want = {"zlib": [h5py.h5z.FILTER_SHUFFLE, h5py.h5z.FILTER_DEFLATE], "lz4": [h5py.h5z.FILTER_SHUFFLE, 32004], "none": []}[compression]
            if d.size and ids != want:
                fail("%s has filters %s, expected %s (%s)" % (name, ids, want, compression))
        off = np.asarray(g["Offsets"][()])
        at = 0
        for p in range(parts):
            o = off[at : at + c[p] + 1]
            if o[0] != 0 or o[-1] != k[p] or np.any(np.diff(o) < 0):
                fail("Offsets of partition %d do not run from 0 to its connectivity length" % p)
            at += c[p] + 1
        return int(n.sum())


def cell_keys(grid):
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).astype(np.int64)
    off = vtk_to_numpy(grid.GetCells().GetOffsetsArray()).astype(np.int64)
    k = int(off[1] - off[0])
    c = pts[conn.reshape(-1, k)]
    return np.sort(c.reshape(len(c), -1).round(6).view([("", c.dtype)] * (k * 3)).ravel())


def compare(hdf, vtu, compression, parts):
    if hdf.endswith(".pvtu"):
        pr = vtk.vtkXMLPUnstructuredGridReader()
        pr.SetFileName(hdf)
        pr.UpdateInformation()
        if pr.GetNumberOfPieces() != parts:
            fail("%s lists %d pieces, expected %d" % (hdf, pr.GetNumberOfPieces(), parts))
        a = read(pr, hdf)
        total_points = a.GetNumberOfPoints()
    else:
        total_points = check_layout(hdf, compression, parts)
        a = read(vtk.vtkHDFReader(), hdf)
    b = read(vtk.vtkXMLUnstructuredGridReader(), vtu)
    if a.GetNumberOfCells() != b.GetNumberOfCells():
        fail("%d cells, the .vtu has %d" % (a.GetNumberOfCells(), b.GetNumberOfCells()))
    if a.GetNumberOfPoints() != total_points:
        fail("VTK read %d points, the file holds %d" % (a.GetNumberOfPoints(), total_points))
    ta, tb = vtk_to_numpy(a.GetCellTypesArray()), vtk_to_numpy(b.GetCellTypesArray())
    if not np.array_equal(np.sort(ta), np.sort(tb)):
        fail("cell types differ")
    pa, pb = arrays(a.GetPointData()), arrays(b.GetPointData())
    ca, cb = arrays(a.GetCellData()), arrays(b.GetCellData())
    if sorted(pa) != sorted(pb) or sorted(ca) != sorted(cb):
        fail("arrays differ: %s %s vs %s %s" % (sorted(pa), sorted(ca), sorted(pb), sorted(cb)))
    for name in pb:
        if pa[name].dtype != pb[name].dtype:
            fail("point array %s is %s, the .vtu's %s" % (name, pa[name].dtype, pb[name].dtype))
    xa, xb = vtk_to_numpy(a.GetPoints().GetData()), vtk_to_numpy(b.GetPoints().GetData())
    if parts == 1:
        if a.GetNumberOfPoints() != b.GetNumberOfPoints():
            fail("%d points, the .vtu has %d" % (a.GetNumberOfPoints(), b.GetNumberOfPoints()))
        if not np.array_equal(xa, xb):
            fail("points differ")
        conn_a = vtk_to_numpy(a.GetCells().GetConnectivityArray()).astype(np.int64)
        conn_b = vtk_to_numpy(b.GetCells().GetConnectivityArray()).astype(np.int64)
        if not np.array_equal(conn_a, conn_b) or not np.array_equal(ta, tb):
            fail("connectivity differs")
        for name in pb:
            if not np.array_equal(pa[name], pb[name]):
                fail("point array %s differs" % name)
        for name in cb:
            if not np.array_equal(ca[name], cb[name]):
                fail("cell array %s differs" % name)
    else:
        # Partitions repeat the nodes they share: compare (position, values) as sets.
        def triples(x, arr):
            cols = [x.astype(np.float64)] + [arr[n].astype(np.float64).reshape(len(x), -1) for n in sorted(arr)]
            return np.unique(np.hstack(cols).round(12), axis=0)
        if not np.array_equal(triples(xa, pa), triples(xb, pb)):
            fail("the (position, point values) sets differ")
        if not np.array_equal(cell_keys(a), cell_keys(b)):
            fail("the cells differ as sets of node positions")
    print("vtkhdf_compare: OK %s: %d cells, %d points, %d partition(s), %s" % (hdf, a.GetNumberOfCells(), a.GetNumberOfPoints(), parts, compression))


def main():
    args = sys.argv[1:]
    parts = 1
    if args[:1] == ["--parts"]:
        parts, args = int(args[1]), args[2:]
    if not args or len(args) % 3:
        print(__doc__)
        sys.exit(2)
    for i in range(0, len(args), 3):
        compare(args[i], args[i + 1], args[i + 2], parts)


if __name__ == "__main__":
    main()
