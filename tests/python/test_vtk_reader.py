"""The VTK/ParaView reader (wavamr.vtk_reader) through Debian's VTK Python:
points, cells and values equal the .vtu that `wavamr convert` writes."""
import os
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


if __name__ == "__main__":
    unittest.main()
