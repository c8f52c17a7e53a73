#!/usr/bin/python3
"""Contours meshes written by `wavamr convert` with VTK and looks for cracks.

usage: isosurface_check.py [--levels K] [--json OUT.json] [--png OUT.png]
                           [--reference REF.npy --origin X,Y,Z --spacing X,Y,Z]
                           MESH.vtu EXPECT [MESH.vtu EXPECT ...]

EXPECT is `crackfree` (no isosurface boundary edge inside the domain is
allowed) or `cracked` (at least one is required, over all levels). For each
mesh, K levels (default 5) are taken at fractions of the field's range from
1% to 50% (geometric steps), nudged off every node value so that no triangle is
degenerate. Each isosurface (vtkContourFilter, then vtkCleanPolyData merging
exactly coincident points only) is passed to vtkFeatureEdges with boundary
edges only: an isosurface of a continuous piecewise-linear field is closed
except where it meets the domain box, so a boundary edge whose two ends are
not on one face of the box is a crack (a hole along a T-junction).

--reference (a bounded grid's field decoded by `wavamr decode --dtype
float64`) also checks the values: a point on the grid carries the decoded
value there, a point added inside a leaf (on the half grid) the trilinear
interpolant of the decoded field, i.e. the field's own value, to 1e-9.

--png renders the first two meshes side by side (isosurface at the lowest
level, the largest one, cracks drawn in red); use xvfb-run for VTK's on-screen renderer.
Exit status 0 when every expectation holds; the failures are printed.
"""
import argparse
import json
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read(path):
    r = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    if g is None or g.GetNumberOfCells() == 0:
        raise SystemExit("isosurface_check: cannot read %s" % path)
    return g


def field_name(g):
    pd = g.GetPointData()
    for k in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(k)
        if a.GetName() != "level" and a.GetNumberOfComponents() == 1:
            return a.GetName()
    raise SystemExit("isosurface_check: no field array")


def levels(values, k):
    lo, hi = float(values.min()), float(values.max())
    # geometric from 1% to 50% of the range: fields that span decades (densities)
    # have their large, coarse-cell isosurfaces at the low end
    fr = [0.5] if k == 1 else list(np.geomspace(0.01, 0.5, k))
    out = []
    node_values = np.unique(values)
    for f in fr:
        v = lo + f * (hi - lo)
        # nudge off node values (a level equal to a node value makes flat triangles)
        step = 1e-7 * (hi - lo)
        while np.any(np.isclose(node_values, v, rtol=0, atol=step * 0.5)):
            v += step
        out.append(v)
    return out


def isosurface(g, name, value):
    g.GetPointData().SetActiveScalars(name)
    c = vtk.vtkContourFilter()
    c.SetInputData(g)
    c.SetValue(0, value)
    c.ComputeNormalsOff()
    c.ComputeScalarsOff()
    clean = vtk.vtkCleanPolyData()
    clean.SetInputConnection(c.GetOutputPort())
    clean.SetTolerance(0.0)
    clean.PointMergingOn()
    clean.Update()
    return clean.GetOutput()


def crack_edges(surface, box_lo, box_hi):
    """Boundary edges of @p surface not lying on a face of the box."""
    fe = vtk.vtkFeatureEdges()
    fe.SetInputData(surface)
    fe.BoundaryEdgesOn()
    fe.FeatureEdgesOff()
    fe.NonManifoldEdgesOff()
    fe.ManifoldEdgesOff()
    fe.ColoringOff()
    fe.Update()
    e = fe.GetOutput()
    n = e.GetNumberOfCells()
    if n == 0:
        return 0, vtk.vtkPolyData()
    pts = vtk_to_numpy(e.GetPoints().GetData()).astype(float)
    lines = vtk_to_numpy(e.GetLines().GetConnectivityArray()).reshape(-1, 2)
    a, b = pts[lines[:, 0]], pts[lines[:, 1]]
    scale = max(float(np.max(box_hi - box_lo)), 1e-300)
    tol = 1e-5 * scale
    on_face = np.zeros(len(lines), dtype=bool)
    for ax in range(3):
        for plane in (box_lo[ax], box_hi[ax]):
            on_face |= (np.abs(a[:, ax] - plane) <= tol) & (np.abs(b[:, ax] - plane) <= tol)
    inside = ~on_face
    keep = vtk.vtkPolyData()
    kp = vtk.vtkPoints()
    kl = vtk.vtkCellArray()
    for i in np.nonzero(inside)[0]:
        i0 = kp.InsertNextPoint(*a[i])
        i1 = kp.InsertNextPoint(*b[i])
        kl.InsertNextCell(2)
        kl.InsertCellPoint(i0)
        kl.InsertCellPoint(i1)
    keep.SetPoints(kp)
    keep.SetLines(kl)
    return int(inside.sum()), keep


def render(panels, path):
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(640 * len(panels), 640)
    cam = None
    for k, (title, surf, cracks, box_lo, box_hi) in enumerate(panels):
        ren = vtk.vtkRenderer()
        ren.SetViewport(k / len(panels), 0, (k + 1) / len(panels), 1)
        ren.SetBackground(1, 1, 1)
        normals = vtk.vtkPolyDataNormals()
        normals.SetInputData(surf)
        m = vtk.vtkPolyDataMapper()
        m.SetInputConnection(normals.GetOutputPort())
        m.ScalarVisibilityOff()
        act = vtk.vtkActor()
        act.SetMapper(m)
        act.GetProperty().SetColor(0.55, 0.7, 0.9)
        act.GetProperty().BackfaceCullingOff()
        ren.AddActor(act)
        tube = vtk.vtkTubeFilter()
        tube.SetInputData(cracks)
        sb = surf.GetBounds()
        tube.SetRadius(0.004 * max(sb[1] - sb[0], sb[3] - sb[2], sb[5] - sb[4]))
        tube.SetNumberOfSides(8)
        cm = vtk.vtkPolyDataMapper()
        cm.SetInputConnection(tube.GetOutputPort())
        ca = vtk.vtkActor()
        ca.SetMapper(cm)
        ca.GetProperty().SetColor(0.85, 0.05, 0.05)
        ren.AddActor(ca)
        txt = vtk.vtkTextActor()
        txt.SetInput(title)
        txt.GetTextProperty().SetFontSize(22)
        txt.GetTextProperty().SetColor(0, 0, 0)
        txt.SetPosition(12, 600)
        ren.AddActor2D(txt)
        if cam is None:
            ren.ResetCamera()
            cam = ren.GetActiveCamera()
            cam.Azimuth(35)
            cam.Elevation(25)
            cam.Zoom(1.1)
        else:
            ren.SetActiveCamera(cam)
        win.AddRenderer(ren)
    win.Render()
    w2i = vtk.vtkWindowToImageFilter()
    w2i.SetInput(win)
    w2i.Update()
    png = vtk.vtkPNGWriter()
    png.SetFileName(path)
    png.SetInputConnection(w2i.GetOutputPort())
    png.Write()


def check_values(g, name, ref_path, origin, spacing):
    ref = np.load(ref_path).astype(np.float64)
    ref = ref.reshape((1,) * (3 - ref.ndim) + ref.shape)  # (nz, ny, nx)
    pts = vtk_to_numpy(g.GetPoints().GetData()).astype(np.float64)
    u = vtk_to_numpy(g.GetPointData().GetArray(name)).astype(np.float64)
    x = (pts - origin) / spacing
    half = np.rint(2 * x) / 2  # points lie on the half grid (float32 coordinates)
    if np.abs(half - x).max() > 1e-3:
        return "points off the half grid"
    dims = np.array(ref.shape[::-1])
    lo = np.floor(half).astype(np.int64)
    w = half - lo
    val = np.zeros(len(u))
    for c in range(8):
        idx, wt = [], np.ones(len(u))
        for a in range(3):
            bit = (c >> a) & 1
            i = np.minimum(lo[:, a] + bit, dims[a] - 1)
            idx.append(i)
            wt = wt * (w[:, a] if bit else 1 - w[:, a])
        val += wt * ref[idx[2], idx[1], idx[0]]
    err = np.abs(u - val).max()
    off = int(np.count_nonzero(np.any(w != 0, axis=1)))
    print("  values: max error %g against the decoded field (%d points between grid points)" % (err, off))
    if err > 1e-9 * max(1.0, np.abs(ref).max()):
        return "values differ from the field by %g" % err
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=5)
    ap.add_argument("--json")
    ap.add_argument("--png")
    ap.add_argument("--reference")
    ap.add_argument("--origin", default="0,0,0")
    ap.add_argument("--spacing", default="1,1,1")
    ap.add_argument("pairs", nargs="+")
    a = ap.parse_args()
    if len(a.pairs) % 2:
        raise SystemExit("isosurface_check: MESH EXPECT pairs needed")
    failures, report, panels = [], [], []
    for i in range(0, len(a.pairs), 2):
        path, expect = a.pairs[i], a.pairs[i + 1]
        if expect not in ("crackfree", "cracked"):
            raise SystemExit("isosurface_check: EXPECT is crackfree or cracked, not " + expect)
        g = read(path)
        name = field_name(g)
        values = vtk_to_numpy(g.GetPointData().GetArray(name)).astype(float)
        b = g.GetBounds()
        box_lo, box_hi = np.array(b[0::2]), np.array(b[1::2])
        total = 0
        per = []
        lv = levels(values, a.levels)
        for v in lv:
            s = isosurface(g, name, v)
            n, cracks = crack_edges(s, box_lo, box_hi)
            per.append({"level": v, "triangles": s.GetNumberOfCells(), "crack_edges": n})
            total += n
            if s.GetNumberOfCells() == 0:
                failures.append("%s: empty isosurface at %g" % (path, v))
        report.append({"mesh": path, "expect": expect, "crack_edges": total, "levels": per})
        print("%s: %s, %d crack edges over %d levels %s" % (path, expect, total, len(lv), [p["crack_edges"] for p in per]))
        if a.reference:
            why = check_values(g, name, a.reference, np.array([float(v) for v in a.origin.split(",")]),
                               np.array([float(v) for v in a.spacing.split(",")]))
            if why:
                failures.append("%s: %s" % (path, why))
        if expect == "crackfree" and total != 0:
            failures.append("%s: %d isosurface boundary edges inside the domain" % (path, total))
        if expect == "cracked" and total == 0:
            failures.append("%s: expected cracks, found none" % path)
        if a.png and len(panels) < 2:
            s = isosurface(g, name, lv[0])
            n, cracks = crack_edges(s, box_lo, box_hi)
            title = "%s: %d crack edges" % (path.rsplit("/", 1)[-1], n)
            panels.append((title, s, cracks, box_lo, box_hi))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=1)
    if a.png and panels:
        render(panels, a.png)
    for f in failures:
        print("isosurface_check: FAIL: " + f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
