#!/usr/bin/python3
"""Render a tetrahedral .vtu with one of VTK's unstructured-grid volume mappers,
with the camera and transfer function of `wavamr render`, so that the PNG
compares pixel by pixel with wavamr's images (docs/rendering.md).

Usage (under X: xvfb-run -a /usr/bin/python3 vtk_render.py ...):
  vtk_render.py MESH.vtu OUT.png --mapper projected|raycast|zsweep [--size WxH]
                [--reference INPUT] [--wavamr BIN] [--azimuth A] [--elevation E]
                [--zoom Z] [--view-angle 30] [--projection perspective|orthographic]
                [--tf MAP[:RAMP]|FILE.json] [--range LO,HI] [--density D]

--reference INPUT (a volume or a *.wlt.h5): `wavamr render INPUT --json` with
the same options gives the camera and the transfer function (its "tf" object),
and its image, the ground truth, is compared with VTK's (`wavamr compare`):
the JSON line then has "psnr_db", "ssim", "reference_png". The mesh is
clipped to wavamr's box ("bounds" in its JSON) where it extends past it (the
duplicate plane of periodic axes), before rendering and not timed. Without it the
transfer function must be a JSON file and the camera is set up by VTK's own
calls (ResetCamera on the mesh bounds, Azimuth, Elevation,
OrthogonalizeViewUp, Zoom: the same camera, see docs/rendering.md).

Transfer function mapping: colours are the same RGB points
(vtkColorTransferFunction, RGB space, clamped). wavamr's opacity curve is an
extinction a(x) per unit world length; all three VTK mappers read the scalar
opacity o(x) as an attenuation coefficient per ScalarOpacityUnitDistance u
(alpha = 1 - exp(-o d / u)), so o = a u with u = 1 / max a keeps o in [0, 1]
and the curve piecewise linear in x, as wavamr's.

Prints one JSON line: {"seconds": time of the first vtkRenderWindow::Render
(as the paper times it; includes the mapper's set-up and sorting),
"seconds_second": a second Render, "cpu_seconds": process CPU time of the
first Render (Mesa's llvmpipe renders on several threads), "mapper", "cells",
"points", "width", "height", ...}."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import vtk

MAPPERS = {
    "projected": vtk.vtkProjectedTetrahedraMapper,
    "raycast": vtk.vtkUnstructuredGridVolumeRayCastMapper,
    "zsweep": vtk.vtkUnstructuredGridVolumeZSweepMapper,
}


def parse_size(s):
    w, _, h = s.lower().partition("x")
    return int(w), int(h or w)


def fail(msg, code=2):
    print("vtk_render.py: " + msg, file=sys.stderr)
    sys.exit(code)


def default_wavamr():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(os.path.dirname(os.path.dirname(here)), "build", "converter", "wavamr")


def reference_render(args, out_png):
    """Runs wavamr render on the reference with the same options; returns its JSON."""
    cmd = [args.wavamr, "render", args.reference, "-o", out_png, "--json", "--size", args.size,
           "--azimuth", str(args.azimuth), "--elevation", str(args.elevation), "--zoom", str(args.zoom),
           "--view-angle", str(args.view_angle), "--projection", args.projection, "--tf", args.tf,
           "--density", str(args.density)] + (["--range", args.range] if args.range else []) + args.wavamr_args
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail("wavamr render failed: " + " ".join(cmd) + "\n" + r.stderr, r.returncode)
    return json.loads(r.stdout), cmd


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mesh")
    p.add_argument("output")
    p.add_argument("--mapper", required=True, choices=sorted(MAPPERS))
    p.add_argument("--size", default="500x500")
    p.add_argument("--reference")
    p.add_argument("--wavamr", default=default_wavamr())
    p.add_argument("--wavamr-args", nargs="*", default=[], help="extra arguments of the reference's wavamr render")
    p.add_argument("--azimuth", type=float, default=0.0)
    p.add_argument("--elevation", type=float, default=0.0)
    p.add_argument("--zoom", type=float, default=1.0)
    p.add_argument("--view-angle", type=float, default=30.0)
    p.add_argument("--projection", default="perspective", choices=["perspective", "orthographic"])
    p.add_argument("--tf", default="viridis")
    p.add_argument("--range")
    p.add_argument("--density", type=float, default=10.0)
    args = p.parse_args()
    w, h = parse_size(args.size)
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        fail("--size: width and height must be in 1..16384")
    if not os.path.isfile(args.mesh):
        fail(args.mesh + ": no such file")

    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(args.mesh)
    reader.Update()
    grid = reader.GetOutput()
    if grid.GetNumberOfCells() == 0:
        fail(args.mesh + ": no cells")
    pd = grid.GetPointData()
    if pd.GetNumberOfArrays() == 0:
        fail(args.mesh + ": no point data")
    if pd.GetScalars() is None:
        pd.SetActiveScalars(pd.GetArrayName(0))
    types = {grid.GetCellType(i) for i in range(0, grid.GetNumberOfCells(), max(1, grid.GetNumberOfCells() // 1000))}
    if types != {vtk.VTK_TETRA}:
        fail(args.mesh + ": the unstructured-grid mappers need tetrahedra (convert --cells tetra)")

    result = {"mapper": args.mapper, "mesh": args.mesh, "cells": grid.GetNumberOfCells(),
              "points": grid.GetNumberOfPoints(), "width": w, "height": h}
    camera_json = None
    ref_png = None
    if args.reference:
        ref_png = os.path.splitext(args.output)[0] + "_reference.png"
        ref, cmd = reference_render(args, ref_png)
        if "tf" not in ref:
            fail("wavamr render --json printed no transfer function (an older wavamr?)")
        tf = ref["tf"]
        camera_json = ref["camera"]
        result["reference_command"] = " ".join(cmd)
        result["reference_seconds_render"] = ref["seconds_render"]
    else:
        if not args.tf.endswith(".json"):
            fail("without --reference the transfer function must be a JSON file (--tf FILE.json)")
        with open(args.tf) as f:
            tf = json.load(f)

    if args.reference and "bounds" in ref:
        # Periodic axes: the .vtu closes the box with the duplicate plane, one
        # cell past the box wavamr renders (the input's extent). Clip the mesh
        # to that box (not timed) and re-tetrahedralise the cut cells.
        rb, mb = ref["bounds"], grid.GetBounds()
        tol = 1e-9 * max(rb[1] - rb[0], rb[3] - rb[2], rb[5] - rb[4])
        if any(mb[2 * k] < rb[2 * k] - tol or mb[2 * k + 1] > rb[2 * k + 1] + tol for k in range(3)):
            box = vtk.vtkBox()
            box.SetBounds(*rb)
            clip = vtk.vtkClipDataSet()
            clip.SetInputData(grid)
            clip.SetClipFunction(box)
            clip.InsideOutOn()
            tets = vtk.vtkDataSetTriangleFilter()
            tets.SetInputConnection(clip.GetOutputPort())
            tets.TetrahedraOnlyOn()
            tets.Update()
            grid = tets.GetOutput()
            result["clipped_to"] = rb
            result["cells"] = grid.GetNumberOfCells()
            result["points"] = grid.GetNumberOfPoints()

    colors = vtk.vtkColorTransferFunction()
    colors.SetColorSpaceToRGB()
    for x, r, g, b in tf["colors"]:
        colors.AddRGBPoint(x, r, g, b)
    amax = max(a for _, a in tf["opacity"])
    unit = 1.0 / amax if amax > 0 else 1.0
    opacity = vtk.vtkPiecewiseFunction()
    for x, a in tf["opacity"]:
        opacity.AddPoint(x, a * unit)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colors)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = MAPPERS[args.mapper]()
    mapper.SetInputData(grid)
    if hasattr(mapper, "SetAutoAdjustSampleDistances"):
        # The ray caster and ZSweep otherwise lower the image resolution to
        # reach an interactive frame rate: one ray per pixel, as wavamr.
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetImageSampleDistance(1.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(volume)
    win = vtk.vtkRenderWindow()
    win.SetMultiSamples(0)
    win.SetSize(w, h)
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    cam.SetParallelProjection(args.projection == "orthographic")
    if camera_json:
        cam.SetPosition(*camera_json["position"])
        cam.SetFocalPoint(*camera_json["focal_point"])
        cam.SetViewUp(*camera_json["view_up"])
        cam.SetViewAngle(camera_json["view_angle"])
        cam.SetParallelScale(camera_json["parallel_scale"])
    else:
        cam.SetViewAngle(args.view_angle)
        ren.ResetCamera(grid.GetBounds())
        cam.Azimuth(args.azimuth)
        cam.Elevation(args.elevation)
        cam.OrthogonalizeViewUp()
        cam.Zoom(args.zoom)
    ren.ResetCameraClippingRange(grid.GetBounds())

    c0, t0 = time.process_time(), time.perf_counter()
    win.Render()
    t1, c1 = time.perf_counter(), time.process_time()
    win.Render()
    t2 = time.perf_counter()
    result["seconds"] = t1 - t0
    result["cpu_seconds"] = c1 - c0
    result["seconds_second"] = t2 - t1

    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    out_dir = os.path.dirname(os.path.abspath(args.output))
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=out_dir)
    os.close(fd)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(tmp)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    os.replace(tmp, args.output)
    result["output"] = args.output

    if ref_png:
        r = subprocess.run([args.wavamr, "compare", ref_png, args.output, "--json"], capture_output=True, text=True)
        if r.returncode != 0:
            fail("wavamr compare failed: " + r.stderr, r.returncode)
        m = json.loads(r.stdout)
        result["reference_png"] = ref_png
        result["psnr_db"] = m["psnr_db"]
        result["ssim"] = m["ssim"]
        result["max_abs_diff"] = m["max_abs_diff"]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
