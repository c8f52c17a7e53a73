"""The VTK/ParaView reader (wavamr.vtk_reader) through Debian's VTK Python:
points, cells and values equal the .vtu that `wavamr convert` writes."""
import json
import os
import subprocess
import sys
import textwrap
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

import wavamr
from wavamr.vtk_reader import WavamrReader
from wavamr_test_util import SHARED_DATA, TempDirTest, cli, smooth


def arrays(grid):
    """Points, connectivity, offsets, cell types and every point-data array of a vtkUnstructuredGrid."""
    cells = grid.GetCells()
    out = {"points": vtk_to_numpy(grid.GetPoints().GetData()),
           "connectivity": vtk_to_numpy(cells.GetConnectivityArray()).astype(np.int64),
           "offsets": vtk_to_numpy(cells.GetOffsetsArray()).astype(np.int64),
           "types": vtk_to_numpy(grid.GetCellTypesArray())}
    pd = grid.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        out["point:" + pd.GetArrayName(i)] = vtk_to_numpy(pd.GetArray(i))
    cd = grid.GetCellData()
    for i in range(cd.GetNumberOfArrays()):
        out["cell:" + cd.GetArrayName(i)] = vtk_to_numpy(cd.GetArray(i))
    return out


def read_vtu(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


class Reader(TempDirTest):
    def compare(self, source, cells, eps, args):
        reader = WavamrReader()
        reader.SetFileName(source)
        reader.SetCells(cells)
        reader.SetEps(eps)
        reader.Update()
        got = arrays(reader.GetOutput())
        cli("convert", source, "-o", self.path("cli.vtu"), "--cells", cells, "--json", *args)
        want = arrays(read_vtu(self.path("cli.vtu")))
        self.assertEqual(sorted(got), sorted(want))
        self.assertGreater(len(want["types"]), 0)
        for key in want:
            np.testing.assert_array_equal(got[key], want[key], err_msg=key)
        return reader

    def test_wavelet_file_cells_and_level_of_detail(self):
        np.save(self.path("u.npy"), smooth((15, 17, 19)))
        cli("encode", self.path("u.npy"), "-o", self.path("f.wlt.h5"), "--eps", "1e-3", "--json")
        r = self.compare(self.path("f.wlt.h5"), "tetra", 0.0, [])
        fine = r.GetOutput().GetNumberOfCells()
        self.compare(self.path("f.wlt.h5"), "voxel", 0.0, [])
        r = self.compare(self.path("f.wlt.h5"), "voxel", 2e-2, ["--eps", "2e-2"])
        self.assertLess(r.GetOutput().GetNumberOfCells() * 6, fine)  # coarser with a larger eps
        # Changing a property re-executes; the same properties do not reconvert.
        r.SetCells("conforming")
        r.Update()
        self.assertEqual(r.figures["cells_kind"], "conforming")

    def test_wabbit_file(self):
        wabbit = os.path.join(SHARED_DATA, "wabbit", "TESTING__conv__blob_adaptive_3D_CDF40__phi1_000000000000.h5")
        self.compare(wabbit, "voxel", 0.0, [])

    def test_errors(self):
        r = WavamrReader()
        with self.assertRaises(ValueError):
            r.SetCells("prisms")
        r.SetFileName(self.path("missing.wlt.h5"))
        # The request fails (VTK prints the InputError) and the output stays empty.
        from vtkmodules.vtkCommonCore import vtkObject
        vtkObject.GlobalWarningDisplayOff()
        try:
            self.assertEqual(r.GetExecutive().Update(), 0)
        finally:
            vtkObject.GlobalWarningDisplayOn()
        self.assertEqual(r.GetOutput().GetNumberOfCells(), 0)
        with self.assertRaises(wavamr.InputError) as e:
            r._load()
        self.assertIn("missing.wlt.h5: no such file", str(e.exception))

    def test_plugin_file_without_paraview(self):
        import importlib
        plugin = importlib.import_module("wavamr.paraview_plugin")
        self.assertIs(plugin.WavamrReader, WavamrReader)
        self.assertIs(wavamr.WavamrReader, WavamrReader)

    def test_paraview_registration(self):
        """The plugin under a recording stand-in of paraview.util.vtkAlgorithm
        (ParaView itself cannot be installed beside Debian's VTK here): the
        decorators must declare a reader for .wlt.h5 and .h5 files whose every
        property names a setter the class has, with defaults the setter takes,
        and the Cells list must be the reader's cell kinds."""
        script = textwrap.dedent(r'''
            import json, sys, types
            import xml.etree.ElementTree as ET
            recorded = {"readers": [], "props": []}
            def tag(kind):
                def make(*args, **kwargs):
                    def deco(f):
                        recorded["props"].append({"kind": kind, "func": f.__name__, "args": list(args), "kwargs": kwargs})
                        return f
                    return deco
                return make
            class Group:
                def __init__(self, group):
                    self.group = group
                def __getattr__(self, kind):
                    return tag(self.group + "." + kind)
            class Proxy:
                def reader(self, **kwargs):
                    def deco(cls):
                        recorded["readers"].append({"class": cls.__name__, **kwargs})
                        return cls
                    return deco
            mod = types.ModuleType("paraview.util.vtkAlgorithm")
            mod.smproxy, mod.smproperty, mod.smdomain, mod.smhint = Proxy(), Group("smproperty"), Group("smdomain"), Group("smhint")
            sys.modules["paraview"] = types.ModuleType("paraview")
            sys.modules["paraview.util"] = types.ModuleType("paraview.util")
            sys.modules["paraview.util.vtkAlgorithm"] = mod
            import wavamr.paraview_plugin as plugin
            r = plugin.WavamrReader()
            out = {"readers": recorded["readers"], "props": []}
            for p in recorded["props"]:
                if not p["kind"].startswith("smproperty."):
                    continue
                entry = {"kind": p["kind"], "func": p["func"], "has": callable(getattr(r, p["func"], None))}
                if p["kind"] == "smproperty.xml":
                    x = ET.fromstring(p["args"][0])
                    entry.update(name=x.get("name"), command=x.get("command"), default=x.get("default_values"),
                                 values=[e.get("value") for e in x.iter("String")])
                    getattr(r, x.get("command"))(x.get("default_values"))
                else:
                    entry["name"] = p["kwargs"].get("name")
                    if "default_values" in p["kwargs"]:
                        getattr(r, p["func"])(p["kwargs"]["default_values"])
                out["props"].append(entry)
            out["cell_kinds"] = list(plugin.CELL_KINDS) if hasattr(plugin, "CELL_KINDS") else list(sys.modules["wavamr.vtk_reader"].CELL_KINDS)
            print(json.dumps(out))
        ''')
        env = dict(os.environ)
        res = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True)
        self.assertEqual(res.returncode, 0, res.stderr)
        got = json.loads(res.stdout.strip().splitlines()[-1])
        self.assertEqual(len(got["readers"]), 1)
        reader = got["readers"][0]
        self.assertEqual(reader["class"], "WavamrReader")
        self.assertEqual(reader["extensions"].split(), ["wlt.h5", "h5"])
        props = {p["name"]: p for p in got["props"]}
        self.assertEqual(sorted(props), ["Cells", "Eps", "FileName", "MaxLevel"])
        for p in got["props"]:
            self.assertTrue(p["has"], p)
        self.assertEqual(props["Cells"]["command"], "SetCells")
        self.assertEqual(props["Cells"]["values"], got["cell_kinds"])
        self.assertEqual(props["Cells"]["default"], "tetra")
        self.assertEqual(props["FileName"]["func"], "SetFileName")


if __name__ == "__main__":
    unittest.main()
