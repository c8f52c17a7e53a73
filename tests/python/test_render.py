"""wavamr.render against `wavamr render`: the same options give the PNG's pixels."""
import json
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

import wavamr
from wavamr_test_util import TempDirTest, cli, smooth


def read_png(path):
    """(height, width, channels) uint8, rows top first, read by VTK (an independent PNG reader)."""
    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars())
    return a.reshape(h, w, -1)[::-1]  # VTK's rows start at the bottom


class Render(TempDirTest):
    @classmethod
    def setUpClass(cls):
        cls.u = smooth((20, 22, 24))

    def setUp(self):
        super().setUp()
        np.save(self.path("u.npy"), self.u)
        cli("encode", self.path("u.npy"), "-o", self.path("f.wlt.h5"), "--eps", "2e-3", "--json")
        self.field = wavamr.load(self.path("f.wlt.h5"))

    def check(self, name, kw, args, source=None):
        source = source or self.path("f.wlt.h5")
        cli("render", source, "-o", self.path(name), "--json", *args)
        want = read_png(self.path(name))
        got = wavamr.render(self.field if source.endswith(".wlt.h5") else self.u, **kw)
        self.assertEqual(got.dtype, np.uint8)
        self.assertEqual(got.shape, want.shape)
        np.testing.assert_array_equal(got, want)
        return got

    def test_methods_and_cameras_pixel_for_pixel(self):
        self.check("w.png", {"size": (48, 40)}, ["--size", "48x40"])
        self.check("a.png", {"size": (40, 32), "method": "amr", "azimuth": 30, "elevation": 20},
                   ["--size", "40x32", "--method", "amr", "--azimuth", "30", "--elevation", "20"])
        self.check("u.png", {"size": (36, 36), "method": "uniform", "projection": "orthographic", "zoom": 1.5,
                             "tf": "hot:tent", "range": (0.0, 1.0), "density": 4, "background": (0.2, 0.3, 0.4)},
                   ["--size", "36x36", "--method", "uniform", "--projection", "orthographic", "--zoom", "1.5",
                    "--tf", "hot:tent", "--range", "0,1", "--density", "4", "--background", "0.2,0.3,0.4"])
        rgba = self.check("alpha.png", {"size": (32, 24), "alpha": True, "max_level": 2, "view_angle": 40},
                          ["--size", "32x24", "--alpha", "--max-level", "2", "--view-angle", "40"])
        self.assertEqual(rgba.shape[2], 4)

    def test_transfer_function_dict_and_volume_input(self):
        _, _ = cli("render", self.path("f.wlt.h5"), "-o", self.path("t.png"), "--size", "24x24", "--json")
        figures = cli("render", self.path("f.wlt.h5"), "-o", self.path("t2.png"), "--size", "24x24", "--json")[0]
        tf = figures["tf"]
        with open(self.path("tf.json"), "w") as out:
            json.dump(tf, out)
        self.check("tf.png", {"size": (30, 20), "tf": tf, "method": "amr"},
                   ["--size", "30x20", "--tf", self.path("tf.json"), "--method", "amr"])
        # A numpy volume renders as `render u.npy` (uniform).
        self.check("vol.png", {"size": (28, 28), "method": "uniform"}, ["--size", "28x28"], source=self.path("u.npy"))

    def test_figures_and_radiance(self):
        img, figures = wavamr.render(self.field, size=(16, 12), figures=True)
        want, _ = cli("render", self.path("f.wlt.h5"), "-o", self.path("x.png"), "--size", "16x12", "--json")
        self.assertEqual(figures["camera"], want["camera"])
        self.assertEqual(figures["rays"], want["rays"])
        rad = wavamr.render(self.field, size=(16, 12), output="radiance")
        self.assertEqual(rad.shape, (12, 16, 4))
        self.assertEqual(rad.dtype, np.float64)
        # Over a black background the 8-bit RGB is the radiance clamped and rounded (render/image.h toPixels).
        np.testing.assert_array_equal(np.floor(np.clip(rad[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8), img)

    def test_bad_options_raise_the_cli_message(self):
        with self.assertRaises(wavamr.InputError) as e:
            wavamr.render(self.field, method="splat")
        _, stderr = cli("render", self.path("f.wlt.h5"), "-o", self.path("x.png"), "--method", "splat", expect=2)
        self.assertIn(str(e.exception), stderr)
        with self.assertRaises(wavamr.InputError):
            wavamr.render(self.u, method="amr")
        with self.assertRaises(wavamr.InputError):
            wavamr.render(self.field, size=(0, 10))


if __name__ == "__main__":
    unittest.main()
