#!/usr/bin/python3
"""Slice images of the sample fields (docs/samples/*.png).

Usage: scripts/sample_slices.py WAVAMR_BINARY OUT_DIR [N]
Makes each sample with `wavamr sample NAME --n N` (default 129) and draws the
x-z slice through the middle of y (z up; convection: the x-z plane that cuts
the most plumes, plus the x-y plane at z = 0.3), coloured over the field's range.
Needs the Debian interpreter (/usr/bin/python3) with numpy and matplotlib.
"""
import json
import os
import subprocess
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

SAMPLES = [
    ("hydrogen", [], "hydrogen |psi_420|^2 (Bohr radii)", "magma"),
    ("hydrogen", ["--qn", "3,2,1", "--real"], "hydrogen real 3d(m=1) (Bohr radii)", "magma"),
    ("convection", [], "convection temperature (periodic x, y)", "coolwarm"),
    ("gaussian", [], "gaussian", "viridis"),
    ("ramp", [], "ramp x + 2y + 3z", "viridis"),
    ("step", [], "step at x = 1/2", "viridis"),
]


def main():
    binary, out_dir = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 129
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, extra, title, cmap in SAMPLES:
            npy = os.path.join(tmp, name + ".npy")
            fig_json = subprocess.run([binary, "sample", name, "-o", npy, "--n", str(n), "--json"] + extra,
                                      check=True, capture_output=True, text=True).stdout
            figures = json.loads(fig_json)
            u = np.load(npy)  # (nz, ny, nx)
            nz, ny, nx = u.shape
            h = figures["spacing"][0]
            x0, y0, z0 = figures["origin"]
            # Vertical x-z slice through the middle of y (convection: through the
            # most plumes), and for convection a horizontal slice at z = 0.3.
            j = ny // 2
            if name == "convection":  # the x-z plane that cuts most plumes
                j = int(np.argmax(u.std(axis=(0, 2))))
            panels = [(u[:, j, :], [x0, x0 + (nx - 1) * h, z0, z0 + (nz - 1) * h], "z", title)]
            if name == "convection":
                k = int(round(0.3 * (nz - 1)))
                panels.append((u[k, :, :], [x0, x0 + (nx - 1) * h, y0, y0 + (ny - 1) * h], "y", "z = 0.3"))
            fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), dpi=80, squeeze=False)
            for ax, (sl, extent, ylabel, label) in zip(axes[0], panels):
                im = ax.imshow(sl, origin="lower", extent=extent, cmap=cmap, interpolation="nearest",
                               vmin=figures["range"][0], vmax=figures["range"][1])
                ax.set_title(label, fontsize=9)
                ax.set_xlabel("x")
                ax.set_ylabel(ylabel)
                fig.colorbar(im, ax=ax, shrink=0.85)
            fig.tight_layout()
            tag = name if not extra else name + "_" + "_".join(e.strip("-").replace(",", "") for e in extra)
            fig.savefig(os.path.join(out_dir, tag + ".png"))
            plt.close(fig)
            print(tag, figures["range"], "%.3f s" % figures["seconds_generate"])


if __name__ == "__main__":
    main()
