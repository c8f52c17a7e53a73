#!/usr/bin/python3
"""The camera of wavamr render against VTK's: a box-shaped volume rendered
opaque by wavamr, and the same box as a polygonal cube rendered by VTK with
ResetCamera + Azimuth + Elevation + OrthogonalizeViewUp + Zoom, must cover the
same pixels (silhouettes compared; run under xvfb-run).
Usage: xvfb-run -a interop_vtk_camera.py WAVAMR_BINARY"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import vtk
from PIL import Image
from vtk.util.numpy_support import vtk_to_numpy

WAVAMR = sys.argv[1]
DIMS = (21, 31, 11)          # x, y, z points
ORIGIN = (-3.0, 2.0, 1.0)
SPACING = (1.0, 0.5, 2.0)
BOUNDS = [ORIGIN[a] + s for a in range(3) for s in (0.0, SPACING[a] * (DIMS[a] - 1))]


_WINDOW = None


def vtk_silhouette(w, h, projection, az, el, zoom):
    """Silhouette of the cube as VTK renders it, and VTK's camera. One render
    window serves every call (one X connection)."""
    global _WINDOW
    if _WINDOW is None:
        _WINDOW = vtk.vtkRenderWindow()
        _WINDOW.SetMultiSamples(0)
    win = _WINDOW
    cube = vtk.vtkCubeSource()
    cube.SetBounds(*BOUNDS)
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(cube.GetOutputPort())
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.SetColor(1, 1, 1)
    prop.SetAmbient(1.0)
    prop.SetDiffuse(0.0)
    prop.SetSpecular(0.0)
    ren = vtk.vtkRenderer()
    ren.AddActor(actor)
    ren.SetBackground(0, 0, 0)
    win.GetRenderers().RemoveAllItems()
    win.SetSize(w, h)
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    cam.SetParallelProjection(projection == "orthographic")
    win.Render()  # the renderer's aspect comes from the window
    ren.ResetCamera(BOUNDS)
    cam.Azimuth(az)
    cam.Elevation(el)
    cam.OrthogonalizeViewUp()
    cam.Zoom(zoom)
    ren.ResetCameraClippingRange()
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    img = grab.GetOutput()
    iw, ih, _ = img.GetDimensions()
    assert (iw, ih) == (w, h), (iw, ih, w, h)
    arr = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[::-1]  # VTK rows run bottom-up
    camera = {"position": cam.GetPosition(), "focal_point": cam.GetFocalPoint(), "view_up": cam.GetViewUp(),
              "view_angle": cam.GetViewAngle(), "parallel_scale": cam.GetParallelScale()}
    return arr[..., 0] > 127, camera


def main():
    with tempfile.TemporaryDirectory() as tmp:
        vol = np.ones(DIMS[::-1], dtype=np.float32)  # (nz, ny, nx)
        np.save(os.path.join(tmp, "box.npy"), vol)
        # .npy carries no geometry: a .vti would, but the reader choice is not
        # what is tested here; write the geometry into a VTK image file.
        image = vtk.vtkImageData()
        image.SetDimensions(*DIMS)
        image.SetOrigin(*ORIGIN)
        image.SetSpacing(*SPACING)
        arr = vtk.vtkFloatArray()
        arr.SetName("u")
        arr.SetNumberOfValues(int(np.prod(DIMS)))
        for i in range(int(np.prod(DIMS))):
            arr.SetValue(i, 1.0)
        image.GetPointData().SetScalars(arr)
        writer = vtk.vtkXMLImageDataWriter()
        writer.SetFileName(os.path.join(tmp, "box.vti"))
        writer.SetInputData(image)
        writer.Write()
        with open(os.path.join(tmp, "opaque.json"), "w") as f:
            json.dump({"range": [0, 2], "colors": [[0, 1, 1, 1], [2, 1, 1, 1]], "opacity": [[0, 1000], [2, 1000]]}, f)
        src = os.path.join(tmp, "box.vti")
        try:
            subprocess.run([WAVAMR, "render", src, "-o", os.path.join(tmp, "probe.png"), "--size", "8x8"], check=True,
                           capture_output=True)
        except subprocess.CalledProcessError as e:
            print("note: .vti not readable by this build (%s); using .npy at unit spacing" % e.stderr.decode().strip())
            return run_cases(tmp, os.path.join(tmp, "box.npy"), unit=True)
        return run_cases(tmp, src, unit=False)


def run_cases(tmp, src, unit):
    global BOUNDS
    if unit:
        BOUNDS = [s for a in range(3) for s in (0.0, DIMS[a] - 1.0)]
    cases = [("perspective", 30, 20, 1.0, 200, 150), ("perspective", -65, -35, 1.6, 160, 200),
             ("orthographic", 30, 20, 1.0, 200, 150), ("orthographic", 120, 50, 1.3, 180, 180),
             ("perspective", 0, 0, 1.4, 150, 150)]
    for projection, az, el, zoom, w, h in cases:
        out = os.path.join(tmp, "mine.png")
        res = subprocess.run([WAVAMR, "render", src, "-o", out, "--size", "%dx%d" % (w, h), "--projection", projection,
                              "--azimuth", str(az), "--elevation", str(el), "--zoom", str(zoom), "--tf",
                              os.path.join(tmp, "opaque.json"), "--json"], check=True, capture_output=True, text=True)
        mine_cam = json.loads(res.stdout)["camera"]
        mine = np.array(Image.open(out))[..., 0] > 127
        theirs, cam = vtk_silhouette(w, h, projection, az, el, zoom)
        for key in ("position", "focal_point", "view_up"):
            assert np.allclose(mine_cam[key], cam[key], atol=1e-9 * max(1, np.abs(cam[key]).max())), (key, mine_cam[key], cam[key])
        assert abs(mine_cam["view_angle"] - cam["view_angle"]) < 1e-9 and abs(mine_cam["parallel_scale"] - cam["parallel_scale"]) < 1e-9
        inter, union = np.logical_and(mine, theirs).sum(), np.logical_or(mine, theirs).sum()
        iou = inter / union
        # Pixels that differ lie on the silhouette's edge: each has a
        # neighbour of the other kind in both images.
        edge = np.zeros_like(theirs)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                edge |= np.roll(np.roll(theirs, dy, 0), dx, 1) != theirs
        off_edge = np.logical_and(mine != theirs, ~edge).sum()
        print("%-12s az %6.1f el %6.1f zoom %.1f %dx%d: IoU %.4f, %d differing pixels (%d off the edge)" % (
            projection, az, el, zoom, w, h, iou, (mine != theirs).sum(), off_edge))
        assert 0.05 < theirs.mean() < 0.95, "the box must leave background around it"
        assert iou > 0.985, iou
        assert off_edge == 0, off_edge
        # A slightly different camera would not pass: it moves many more pixels.
        wrong, _ = vtk_silhouette(w, h, projection, az + 8, el + 4, zoom * 1.03)
        print("    a camera off by 8/4 degrees and 3%% zoom: %d differing pixels" % (mine != wrong).sum())
        assert (mine != wrong).sum() > 10 * max(1, (mine != theirs).sum())
    print("wavamr's camera matches VTK's")


if __name__ == "__main__":
    main()
