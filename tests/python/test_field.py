"""wavamr.encode / load / Field against numpy and against the command line's files."""
import os
import threading
import time
import unittest

import numpy as np

import wavamr
from wavamr_test_util import SHARED_DATA, TempDirTest, cli, smooth


class EncodeDecode(TempDirTest):
    def test_decode_within_the_eps_bound_all_orders(self):
        # Padded sizes, bounded and periodic axes, 3-D and 2-D.
        for shape in [(31, 29, 37), (29, 37)]:
            for periodic in (False, True):
                u = smooth(shape, periodic=periodic)
                norm = np.abs(u).max()
                for order in (2, 4, 6):
                    eps = 1e-4
                    f = wavamr.encode(u, eps=eps, order=order, periodic=periodic)
                    with self.subTest(shape=shape, periodic=periodic, order=order):
                        self.assertEqual(f.order, order)
                        self.assertEqual(tuple(f.shape), shape)
                        self.assertEqual(list(f.dims), list(shape[::-1]) + [1] * (3 - len(shape)))
                        self.assertEqual(list(f.periodic)[:len(shape)], [periodic] * len(shape))
                        back = f.decode()
                        self.assertEqual(back.shape, shape)
                        err = np.abs(back - u).max()
                        # The threshold's promise: max |u - u_eps| <= C eps ||u|| (C of order 10).
                        self.assertLess(err, 30 * eps * norm)
                        self.assertGreater(f.kept, 0)
                        self.assertAlmostEqual(f.sigma, f.kept / u.size)
                        self.assertEqual(sum(f.details_per_level), f.details)
                        self.assertEqual(f.levels, f.max_level + 1)
                        self.assertEqual(f.figures["points_kept"], f.kept)

    def test_evaluate_at_grid_points_is_decode(self):
        u = smooth((17, 21, 19))
        f = wavamr.encode(u, eps=1e-3, order=4, origin=(1.0, -2.0, 0.5), spacing=(0.5, 0.25, 2.0))
        back = f.decode()
        k, j, i = np.meshgrid(*[np.arange(n) for n in u.shape], indexing="ij")
        index = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1).astype(np.float64)
        got = f.evaluate(index, coordinates="index")
        np.testing.assert_allclose(got, back.ravel(), rtol=0, atol=1e-12 * np.abs(back).max())
        world = index * np.array([0.5, 0.25, 2.0]) + np.array([1.0, -2.0, 0.5])
        np.testing.assert_allclose(f.evaluate(world), back.ravel(), rtol=0, atol=1e-12 * np.abs(back).max())
        # Between the grid points: the trilinear interpolant of decode.
        mid = f.evaluate(np.array([[3.5, 4.0, 5.0]]), coordinates="index")[0]
        self.assertAlmostEqual(mid, 0.5 * (back[5, 4, 3] + back[5, 4, 4]), places=12)

    def test_same_file_values_as_cli_encode(self):
        u = smooth((21, 19, 23)).astype(np.float32)
        npy = self.path("u.npy")
        np.save(npy, u)
        cli("encode", npy, "-o", self.path("cli.wlt.h5"), "--eps", "1e-3", "--order", "6", "--periodic", "xz", "--json")
        f = wavamr.encode(u, eps=1e-3, order=6, periodic="xz")
        self.assertEqual(f.source_type, "float32")
        self.assertEqual(list(f.periodic), [True, False, True])
        same = wavamr.encode(u, eps=1e-3, order=6, periodic=(True, False, True))
        np.testing.assert_array_equal(same.decode(), f.decode())
        f.save(self.path("py.wlt.h5"))
        # The same file, byte for byte, at the defaults (format 3) and at each other format.
        with open(self.path("py.wlt.h5"), "rb") as a, open(self.path("cli.wlt.h5"), "rb") as b:
            self.assertEqual(a.read(), b.read())
        for version in (1, 2):
            cli("encode", npy, "-o", self.path("cli%d.wlt.h5" % version), "--eps", "1e-3", "--order", "6", "--periodic", "xz",
                "--format-version", version, "--zstd-level", 5, "--json")
            f.save(self.path("py%d.wlt.h5" % version), format_version=version, zstd_level=5)
            with open(self.path("py%d.wlt.h5" % version), "rb") as a, open(self.path("cli%d.wlt.h5" % version), "rb") as b:
                self.assertEqual(a.read(), b.read(), version)
        # Both files decode to the same values, bit for bit (CLI decode vs the module's).
        cli("decode", self.path("cli.wlt.h5"), "-o", self.path("cli.npy"), "--dtype", "float64", "--json")
        want = np.load(self.path("cli.npy"))
        got = wavamr.load(self.path("py.wlt.h5")).decode()
        np.testing.assert_array_equal(got, want)
        for level in range(f.max_level):
            cli("decode", self.path("cli.wlt.h5"), "-o", self.path("cli%d.npy" % level), "--level", level, "--dtype", "float64", "--json")
            np.testing.assert_array_equal(wavamr.load(self.path("py.wlt.h5")).decode(level=level), np.load(self.path("cli%d.npy" % level)))
        region = "2,10,3,9,1,12"
        cli("decode", self.path("cli.wlt.h5"), "-o", self.path("r.npy"), "--region", region, "--dtype", "float64", "--json")
        np.testing.assert_array_equal(wavamr.load(self.path("cli.wlt.h5")).decode(region=region), np.load(self.path("r.npy")))

    def test_load_reads_volumes_as_convert_encodes_them(self):
        u = smooth((13, 17, 15))
        np.save(self.path("v.npy"), u)
        a = wavamr.load(self.path("v.npy"), eps=1e-3, order=2)
        b = wavamr.encode(u, eps=1e-3, order=2)
        self.assertEqual(a.kind, "volume")
        self.assertEqual(b.kind, "array")
        self.assertEqual(a.kept, b.kept)
        np.testing.assert_array_equal(a.decode(), b.decode())


class NoCopies(unittest.TestCase):
    def test_any_dtype_and_layout_is_read_in_place(self):
        # The array is read plane by plane where it lies (strides, dtype): the
        # same field as from a C-ordered float64 copy.
        u = smooth((12, 26, 15))
        views = [u[:, ::2, :], np.asfortranarray(u), u.astype(np.float32), (u * 1000).astype(np.int16),
                 (u * 100).astype(np.uint8)]
        for v in views:
            with self.subTest(dtype=str(v.dtype), c=v.flags.c_contiguous):
                a = wavamr.encode(v, eps=1e-3)
                b = wavamr.encode(np.ascontiguousarray(v, dtype=np.float64), eps=1e-3)
                self.assertEqual(a.source_type, str(v.dtype))
                self.assertEqual(a.kept, b.kept)
                np.testing.assert_array_equal(a.decode(), b.decode())
                np.testing.assert_array_equal(a.coarse, b.coarse)

    def test_arrays_own_their_vectors(self):
        f = wavamr.encode(smooth((9, 11, 13)), eps=1e-2)
        d = f.decode()
        self.assertFalse(d.flags.owndata)                 # memory held by the capsule, not copied into numpy
        self.assertEqual(type(d.base).__name__, "PyCapsule")
        self.assertTrue(d.flags.c_contiguous)
        c1, c2 = f.coarse, f.coarse
        self.assertTrue(np.shares_memory(c1, c2))        # views of the field's own coarse values
        self.assertIs(c1.base, f)
        self.assertFalse(c1.flags.writeable)
        e = f.evaluate(np.zeros((4, 3)), coordinates="index")
        self.assertEqual(type(e.base).__name__, "PyCapsule")

    def test_large_vectors_come_from_the_huge_page_allocator(self):
        # The module links wavamr::huge_pages (docs/library.md): a vector of
        # 8 MiB and more starts on a 2 MiB boundary (posix_memalign), which
        # glibc's own mmap'd chunks never do (they start 16 bytes into a page).
        # The decode hands that vector to numpy without a copy.
        f = wavamr.encode(smooth((129, 129, 65)), eps=1e-2)
        big = f.decode()
        self.assertGreaterEqual(big.nbytes, 8 << 20)
        self.assertEqual(big.ctypes.data % (2 << 20), 0, hex(big.ctypes.data))
        small = f.decode(level=f.max_level - 1)
        self.assertLess(small.nbytes, 8 << 20)
        self.assertNotEqual(small.ctypes.data % (2 << 20), 0)  # small ones stay plain malloc


class Gil(unittest.TestCase):
    def test_encode_releases_the_gil(self):
        # A Python thread spins while encode runs. With the GIL held through
        # each call it would run only between calls (at most a switch interval,
        # 5 ms, per call); with the GIL released it runs all along, at a good
        # share of its rate alone (measured first, same thread, same loop).
        u = smooth((160, 160, 160))
        ticks = [0]
        stop = threading.Event()
        go = threading.Event()

        def spin():
            go.wait()
            while not stop.is_set():
                ticks[0] += 1

        t = threading.Thread(target=spin)
        t.start()
        go.set()
        time.sleep(0.2)
        rate = ticks[0] / 0.2  # ticks a second, alone (roughly)
        before = ticks[0]
        t0 = time.perf_counter()
        calls = 0
        while time.perf_counter() - t0 < 0.5 or calls == 0:  # however fast one encode is
            wavamr.encode(u, eps=1e-3, order=6)
            calls += 1
        seconds = time.perf_counter() - t0
        during = ticks[0] - before
        stop.set()
        t.join()
        held_at_most = rate * 0.005 * calls  # what switch intervals alone would give
        self.assertGreater(during, 3 * held_at_most, (during, rate, seconds, calls))
        self.assertGreater(during, 0.15 * rate * seconds, (during, rate, seconds, calls))


class Imports(unittest.TestCase):
    def test_beside_vtk_h5py_and_yt(self):
        # wavamr first, then Debian's vtk, h5py and yt (test_yt and test_render import them first).
        import subprocess
        import sys
        work = ("f = wavamr.encode(np.random.default_rng(0).random((9, 9, 9)))\n"
                "assert vtk.vtkVersion.GetVTKMajorVersion() == 9 and h5py.version.hdf5_version and yt.__version__\n"
                "print(f.kept)\n")
        for first, then in [("import wavamr", "import vtk, h5py, yt")]:
            code = "import numpy as np\n%s\n%s\n%s" % (first, then, work)
            p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
            self.assertEqual(p.returncode, 0, p.stderr)


class Interrupt(unittest.TestCase):
    def test_ctrl_c_stops_a_long_encode(self):
        # SIGINT while encode runs in C++: the library's progress check sees it,
        # the call stops early and raises KeyboardInterrupt.
        code = ("import os, signal, threading, time\n"
                "import numpy as np, wavamr\n"
                "u = np.random.default_rng(1).random((200, 200, 200))\n"
                "threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
                "t0 = time.perf_counter()\n"
                "try:\n"
                "    wavamr.encode(u, eps=1e-3, order=6)\n"
                "    print('finished', time.perf_counter() - t0)\n"
                "except KeyboardInterrupt:\n"
                "    print('interrupted', time.perf_counter() - t0)\n")
        import subprocess
        import sys
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(p.stdout.startswith("interrupted"), p.stdout)


class Errors(TempDirTest):
    def test_input_error_carries_the_cli_message_and_the_file(self):
        missing = self.path("missing.wlt.h5")
        with self.assertRaises(wavamr.InputError) as e:
            wavamr.load(missing)
        self.assertIsInstance(e.exception, ValueError)
        self.assertIn(missing, str(e.exception))
        _, stderr = cli("convert", missing, "-o", self.path("x.vtu"), expect=2)
        self.assertIn(str(e.exception), stderr)

        junk = self.path("junk.h5")
        with open(junk, "wb") as out:
            out.write(b"not an HDF5 file at all")
        with self.assertRaises(wavamr.InputError) as e:
            wavamr.load(junk)
        _, stderr = cli("convert", junk, "-o", self.path("x.vtu"), expect=2)
        self.assertIn(str(e.exception), stderr)
        self.assertIn(junk, str(e.exception))

    def test_options_and_outputs_refused(self):
        f = wavamr.encode(smooth((9, 9, 9)), eps=1e-2)
        f.save(self.path("f.wlt.h5"))
        g = wavamr.load(self.path("f.wlt.h5"))
        with self.assertRaises(wavamr.InputError) as e:
            g.save(self.path("f.wlt.h5"))
        self.assertIn("refusing to overwrite an input", str(e.exception))
        with self.assertRaises(wavamr.InputError) as e:
            g.decode(level=99)
        self.assertIn("past the finest level", str(e.exception))
        self.assertIn(self.path("f.wlt.h5"), str(e.exception))
        with self.assertRaises(wavamr.InputError) as e:
            f.save(self.path("f.npy"))
        self.assertIn("must end in .wlt.h5", str(e.exception))
        with self.assertRaises(wavamr.InputError) as e:
            f.convert(self.path("out.xyz"))
        _, stderr = cli("convert", self.path("f.wlt.h5"), "-o", self.path("out.xyz"), expect=2)
        self.assertIn(str(e.exception), stderr)
        with self.assertRaises(wavamr.InputError):
            f.convert(self.path("out.vtu"), cells="pyramids")
        with self.assertRaises(wavamr.InputError):
            wavamr.encode(np.zeros((4, 4)), eps=0)
        with self.assertRaises(wavamr.InputError):
            wavamr.encode(np.array([[1.0, np.nan], [0, 0]]))
        self.assertFalse(os.path.exists(self.path("out.vtu")))


def same_file(a, b):
    """Byte for byte; an OpenVDB file's header holds a random UUID (36 characters
    from byte 21: two runs of the CLI differ there too), which is left out."""
    with open(a, "rb") as fa, open(b, "rb") as fb:
        x, y = fa.read(), fb.read()
    if a.endswith(".vdb") and len(x) == len(y) and len(x) > 57:
        x, y = x[:21] + x[57:], y[:21] + y[57:]
    return x == y


class Convert(TempDirTest):
    def test_every_format_is_the_cli_file(self):
        u = smooth((17, 19, 21))
        np.save(self.path("u.npy"), u)
        cli("encode", self.path("u.npy"), "-o", self.path("f.wlt.h5"), "--eps", "3e-3", "--json")
        f = wavamr.load(self.path("f.wlt.h5"))
        cases = [("a.vtu", {"cells": "tetra"}, []), ("b.vtu", {"cells": "voxel"}, ["--cells", "voxel"]),
                 ("c.vtu", {"cells": "conforming"}, ["--cells", "conforming"]), ("d.vtk", {}, []),
                 ("e.vtkhdf", {}, []), ("f.hdf5", {"centering": "node"}, ["--centering", "node"]),
                 ("g.vdb", {}, []), ("h.htg", {}, []),
                 ("i.vtu", {"eps": 1e-2, "cells": "voxel"}, ["--eps", "1e-2", "--cells", "voxel"]),
                 ("j.vtu", {"max_level": 2}, ["--max-level", "2"])]
        for name, kw, args in cases:
            with self.subTest(output=name):
                figures = f.convert(self.path("py_" + name), **kw)
                want, _ = cli("convert", self.path("f.wlt.h5"), "-o", self.path("cli_" + name), "--json", *args)
                self.assertTrue(same_file(self.path("py_" + name), self.path("cli_" + name)), name)
                for key in ("bytes", "leaf_cells", "cells", "sigma", "points_kept"):
                    if key in want:
                        self.assertEqual(figures[key], want[key], key)
                self.assertEqual(set(want) - set(figures), set())

    def test_same_bytes_at_one_and_two_threads(self):
        u = smooth((17, 19, 21))
        try:
            outputs = {}
            for n in (1, 2):
                wavamr.set_threads(n)
                self.assertEqual(wavamr.threads(), n)
                f = wavamr.encode(u, eps=1e-3, order=6)
                f.save(self.path("t%d.wlt.h5" % n))
                f.convert(self.path("t%d.vtu" % n), cells="conforming")
                f.convert(self.path("t%d.hdf5" % n))
                outputs[n] = (f.decode(), wavamr.render(f, size=(24, 20)))
        finally:
            wavamr.set_threads(0)
        for ext in (".wlt.h5", ".vtu", ".hdf5"):
            self.assertTrue(same_file(self.path("t1" + ext), self.path("t2" + ext)), ext)
        for a, b in zip(outputs[1], outputs[2]):
            np.testing.assert_array_equal(a, b)

    def test_regions_and_raw_volumes_as_the_cli(self):
        u = smooth((17, 19, 21))
        np.save(self.path("u.npy"), u)
        cli("encode", self.path("u.npy"), "-o", self.path("f.wlt.h5"), "--eps", "3e-3", "--json")
        f = wavamr.load(self.path("f.wlt.h5"))
        region = (2.0, 12.0, 3.0, 15.0, 1.0, 9.0)
        for name, args in [("r.vtu", ["--cells", "voxel"]), ("r.hdf5", [])]:
            f.convert(self.path("py_" + name), region=region, **({"cells": "voxel"} if args else {}))
            cli("convert", self.path("f.wlt.h5"), "-o", self.path("cli_" + name), "--region", "2,12,3,15,1,9", "--json", *args)
            self.assertTrue(same_file(self.path("py_" + name), self.path("cli_" + name)), name)
        raw = os.path.join(SHARED_DATA, "volumes", "ironProt_68x68x68_uint8.raw")
        g = wavamr.load(raw, dims=(68, 68, 68), dtype="uint8", eps=2e-2, order=2, periodic="z")
        self.assertEqual(g.source_type, "uint8")
        g.convert(self.path("py_raw.vtu"), cells="voxel")
        cli("convert", raw, "-o", self.path("cli_raw.vtu"), "--dims", "68,68,68", "--dtype", "uint8", "--eps", "2e-2",
            "--order", "2", "--periodic", "z", "--cells", "voxel", "--json")
        self.assertTrue(same_file(self.path("py_raw.vtu"), self.path("cli_raw.vtu")))
        with self.assertRaises(wavamr.InputError) as e:
            wavamr.load(raw)
        _, stderr = cli("convert", raw, "-o", self.path("x.vtu"), expect=2)
        self.assertIn(str(e.exception), stderr)

    def test_wabbit_as_the_cli_converts_it(self):
        wabbit = os.path.join(SHARED_DATA, "wabbit", "TESTING__conv__blob_adaptive_3D_CDF40__phi1_000000000000.h5")
        two = os.path.join(SHARED_DATA, "wabbit", "TESTING__conv__blob_adaptive_2D_CDF40__phi1_000000000000.h5")
        g = wavamr.load(two)
        self.assertEqual(len(g.shape), 2)
        g.convert(self.path("py_2d.vtu"))
        cli("convert", two, "-o", self.path("cli_2d.vtu"), "--json")
        self.assertTrue(same_file(self.path("py_2d.vtu"), self.path("cli_2d.vtu")))
        f = wavamr.load(wabbit)
        self.assertEqual(f.kind, "wabbit")
        self.assertIn("solver", f.figures)
        for name, kw, args in [("w.vtu", {"cells": "voxel"}, ["--cells", "voxel"]), ("w.hdf5", {}, []),
                               ("w.vdb", {}, []), ("f.hdf5", {"via": "field"}, ["--via", "field"]),
                               ("e.vtu", {"eps": 1e-2}, ["--eps", "1e-2"]), ("m.vtu", {"max_level": 2}, ["--max-level", "2"])]:
            with self.subTest(output=name):
                figures = f.convert(self.path("py_" + name), **kw)
                want, _ = cli("convert", wabbit, "-o", self.path("cli_" + name), "--json", *args)
                self.assertEqual(figures.get("via"), want.get("via"))
                self.assertTrue(same_file(self.path("py_" + name), self.path("cli_" + name)), name)


if __name__ == "__main__":
    unittest.main()
