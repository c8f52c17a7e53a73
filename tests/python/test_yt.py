"""wavamr.to_yt: a yt dataset in memory; its cells, slices and projections
against the field (evaluate at the cell centres, decode)."""
import unittest

import numpy as np
import h5py
import vtk  # noqa: F401  (the module imports beside Debian's vtk, h5py and yt)
import yt

import wavamr
from wavamr.yt import amr_grids
from wavamr_test_util import TempDirTest, smooth

yt.set_log_level(50)


class ToYt(TempDirTest):
    @classmethod
    def setUpClass(cls):
        cls.u = smooth((33, 33, 33))
        cls.field = wavamr.encode(cls.u, eps=2e-3, order=4, origin=(-1.0, 0.0, 2.0), spacing=(0.125, 0.125, 0.125))
        cls.ds = wavamr.to_yt(cls.field)

    def test_levels_and_boxes_are_the_chombo_files(self):
        f = self.field
        f.convert(self.path("c.hdf5"))
        grids, cells, bbox, _ = amr_grids(f)
        with h5py.File(self.path("c.hdf5"), "r") as h:
            nlev = int(h.attrs["num_levels"])
            self.assertEqual(max(g["level"] for g in grids) + 1, nlev)
            for lev in range(nlev):
                boxes = h["level_%d" % lev]["boxes"][()]
                data = h["level_%d" % lev]["data:datatype=0"][()]
                ours = [g for g in grids if g["level"] == lev]
                self.assertEqual(len(ours), len(boxes))
                values = np.concatenate([g["u"].ravel(order="F") for g in ours])
                np.testing.assert_array_equal(values, data)
        self.assertEqual(self.ds.index.max_level, nlev - 1)
        np.testing.assert_allclose(self.ds.domain_left_edge.d, [-1.0, 0.0, 2.0])

    def test_every_leaf_cell_is_the_field_at_its_centre(self):
        ad = self.ds.all_data()
        centres = np.stack([ad["index", "x"].d, ad["index", "y"].d, ad["index", "z"].d], axis=1)
        got = ad["stream", "u"].d
        want = self.field.evaluate(centres)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11)
        # The leaves tile the domain once.
        volume = (ad["index", "dx"] * ad["index", "dy"] * ad["index", "dz"]).d.sum()
        np.testing.assert_allclose(volume, np.prod(self.ds.domain_width.d))

    def test_slice_and_projection_match_decode(self):
        # eps so small that every detail is kept: the leaves are the finest cells,
        # and yt's pixels must be decode's values exactly (a cell's value is the
        # trilinear interpolant at its centre: the mean of its 8 nodes).
        h = 0.125
        f = wavamr.encode(self.u, eps=1e-12, order=4, origin=(-1.0, 0.0, 2.0), spacing=(h, h, h))
        ds = wavamr.to_yt(f)
        self.assertEqual(ds.all_data()["index", "dx"].size, 32 ** 3)
        back = f.decode()  # (nz, ny, nx) nodes
        cells = sum(back[a:a + 32, b:b + 32, c:c + 32] for a in (0, 1) for b in (0, 1) for c in (0, 1)) / 8.0
        z = 2.0 + 16.5 * h  # the centres of the cells between node planes 16 and 17
        frb = ds.slice("z", z).to_frb(width=(4.0, "code_length"), height=(4.0, "code_length"), resolution=(32, 32),
                                      center=[1.0, 2.0, z])
        np.testing.assert_allclose(np.asarray(frb["stream", "u"]), cells[16], rtol=0, atol=1e-12)  # FRB rows: y
        proj = ds.proj(("stream", "u"), "z").to_frb(width=(4.0, "code_length"), height=(4.0, "code_length"),
                                                    resolution=(32, 32), center=[1.0, 2.0, 4.0])
        # The integral along z: the trapezoid rule over the decoded nodes, averaged over each cell's footprint.
        col = np.trapz(back, dx=h, axis=0)
        want = 0.25 * (col[:-1, :-1] + col[1:, :-1] + col[:-1, 1:] + col[1:, 1:])
        np.testing.assert_allclose(np.asarray(proj["stream", "u"]), want, rtol=0, atol=1e-11)

    def test_adaptive_projection_sums_the_leaves(self):
        # The adaptive dataset: every pixel of the projection is the sum of
        # value * dz over the leaves above it (no hole, no overlap between levels),
        # and the leaves' values are the field's (test above).
        ad = self.ds.all_data()
        x, y, dx, dy = (ad["index", k].d for k in ("x", "y", "dx", "dy"))
        vdz = (ad["stream", "u"] * ad["index", "dz"]).d
        proj = self.ds.proj(("stream", "u"), "z").to_frb(width=(4.0, "code_length"), height=(4.0, "code_length"),
                                                         resolution=(32, 32), center=[1.0, 2.0, 4.0])
        image = np.asarray(proj["stream", "u"])
        px = -1.0 + (np.arange(32) + 0.5) * 0.125
        py = 0.0 + (np.arange(32) + 0.5) * 0.125
        inx = np.abs(px[:, None] - x[None, :]) < dx[None, :] / 2          # (pixel x, cell)
        iny = np.abs(py[:, None] - y[None, :]) < dy[None, :] / 2
        want = (iny.astype(float) * vdz) @ inx.T.astype(float)            # (pixel y, pixel x)
        np.testing.assert_allclose(image, want, rtol=1e-12, atol=1e-12)
        self.assertGreater(self.ds.index.max_level, 0)

    def test_two_d_field(self):
        u2 = smooth((25, 33))
        f = wavamr.encode(u2, eps=1e-3)
        ds = wavamr.to_yt(f)
        ad = ds.all_data()
        pts = np.stack([ad["index", "x"].d, ad["index", "y"].d, np.zeros(ad["index", "x"].size)], axis=1)
        np.testing.assert_allclose(ad["stream", "u"].d, f.evaluate(pts), rtol=0, atol=1e-11)


if __name__ == "__main__":
    unittest.main()
