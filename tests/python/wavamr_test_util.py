"""Shared helpers of tests/python: the CLI binary, temporary folders, smooth fields.

Run by ctest with PYTHONPATH=<build>/python, WAVAMR_BINARY, WAVAMR_SOURCE_DIR and
WAVAMR_SHARED_DATA set (tests/python/CMakeLists.txt). A missing module is an
ImportError: the test fails."""
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import wavamr  # noqa: F401  (fails the test when the module is missing)

BINARY = os.environ.get("WAVAMR_BINARY", "wavamr")
SOURCE_DIR = os.environ.get("WAVAMR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SHARED_DATA = os.environ.get("WAVAMR_SHARED_DATA", os.path.join(SOURCE_DIR, "..", "shared", "data"))


def cli(*args, expect=0):
    """Runs the wavamr command line; returns (figures of --json or None, stderr)."""
    p = subprocess.run([BINARY] + [str(a) for a in args], capture_output=True, text=True)
    if p.returncode != expect:
        raise AssertionError("wavamr %s: exit %d (expected %d)\n%s" % (" ".join(map(str, args)), p.returncode, expect, p.stderr))
    out = p.stdout.strip()
    figures = json.loads(out.splitlines()[-1]) if "--json" in args and out else None
    return figures, p.stderr


def smooth(shape, periodic=False, seed=0):
    """A smooth test field on a grid of @p shape (numpy order), values in about [-1, 2]."""
    axes = [np.arange(n, dtype=np.float64) for n in shape]
    grids = np.meshgrid(*axes, indexing="ij")
    if periodic:
        u = np.ones(shape)
        for g, n in zip(grids, shape):
            u = u * (1.0 + 0.5 * np.sin(2 * np.pi * g / n + 0.3 + seed))
        return u
    u = np.zeros(shape)
    for g, n in zip(grids, shape):
        c = 0.45 * (n - 1)
        u = u + ((g - c) / max(n, 2)) ** 2
    return np.exp(-u / 0.03) + 0.2 * np.cos(3.0 * grids[-1] / max(shape[-1], 2))


class TempDirTest(unittest.TestCase):
    """A test case with a fresh temporary folder self.tmp."""

    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="wavamr_py_")
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)
