"""The README's Python quick start runs as written (in a fresh folder)."""
import os
import re
import subprocess
import sys
import unittest

from wavamr_test_util import SOURCE_DIR, TempDirTest


class Readme(TempDirTest):
    def test_python_quick_start_runs(self):
        with open(os.path.join(SOURCE_DIR, "README.md")) as f:
            text = f.read()
        section = text[text.index("## Python quick start"):]
        code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
        p = subprocess.run([sys.executable, "-c", code], cwd=self.tmp, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("(240, 320, 3) uint8", p.stdout)
        for name in ("gauss.wlt.h5", "gauss.vtu"):
            self.assertTrue(os.path.isfile(os.path.join(self.tmp, name)), name)


if __name__ == "__main__":
    unittest.main()
