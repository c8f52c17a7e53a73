"""A large sparse field (2049^3 effective, a few hundred details): the module's
load, convert, partial decode and evaluate hold memory that follows the details,
never the finest grid (8 bytes a point would be 69 GB)."""
import os
import subprocess
import sys
import unittest

from wavamr_test_util import TempDirTest, cli

CHILD = r"""
import resource, sys
import numpy as np
import wavamr
f = wavamr.load(sys.argv[1])
assert f.dims == [2049, 2049, 2049], f.dims
figures = f.convert(sys.argv[2], cells="voxel")
coarse = f.decode(level=4)                       # the level-4 grid through the sparse inverse
n4 = (2048 >> (f.max_level - 4)) + 1
assert coarse.shape == (n4, n4, n4), (coarse.shape, f.max_level)
part = f.decode(region="0.48,0.52,0.48,0.52,0.48,0.52")
values = f.evaluate(np.array([[0.5, 0.5, 0.5], [0.1, 0.2, 0.3]]))
print(f.details, figures["leaf_cells"], coarse.shape, part.shape, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


class Sparse(TempDirTest):
    def test_memory_follows_the_details(self):
        big = self.path("big.wlt.h5")
        cli("sample", "gaussian", "-o", big, "--n", "2049", "--sparse", "--width", "0.01", "--eps", "1e-2", "--json")
        p = subprocess.run([sys.executable, "-c", CHILD, big, self.path("big.vtu")], capture_output=True, text=True,
                           env=dict(os.environ, WAVAMR_KEEP_PEAK="1"))
        self.assertEqual(p.returncode, 0, p.stderr)
        words = p.stdout.split()
        details, peak = int(words[0]), int(words[-1])
        self.assertGreater(details, 0)
        points = 2049 ** 3
        self.assertLess(peak, 400 << 20)          # the interpreter, numpy and the libraries included (~105 MB measured)
        self.assertLess(peak, points * 8 / 100)


if __name__ == "__main__":
    unittest.main()
