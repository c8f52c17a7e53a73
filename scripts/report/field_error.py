#!/usr/bin/python3
"""Max and RMS difference of two .npy arrays of the same shape, slab by slab
(memory-mapped: the report never holds a whole decoded field).
Usage: field_error.py GOT.npy WANT.npy  -> one JSON line: max_error, rms_error, count."""
import json
import sys

import numpy as np


def field_error(got_path, want_path, slab_bytes=64 << 20):
    got = np.load(got_path, mmap_mode="r")
    want = np.load(want_path, mmap_mode="r")
    if got.shape != want.shape:
        raise SystemExit("field_error: shapes differ: %s %s" % (got.shape, want.shape))
    got2 = got.reshape(got.shape[0], -1) if got.ndim else got.reshape(1, 1)
    want2 = want.reshape(want.shape[0], -1) if want.ndim else want.reshape(1, 1)
    rows = max(1, slab_bytes // max(1, got2.shape[1] * 8))
    mx, ss = 0.0, 0.0
    for r0 in range(0, got2.shape[0], rows):
        d = np.abs(np.asarray(got2[r0:r0 + rows], dtype=np.float64) - np.asarray(want2[r0:r0 + rows], dtype=np.float64))
        if d.size:
            mx = max(mx, float(d.max()))
            ss += float(np.square(d).sum())
    n = int(got.size)
    return {"max_error": mx, "rms_error": (ss / n) ** 0.5 if n else 0.0, "count": n}


if __name__ == "__main__":
    print(json.dumps(field_error(sys.argv[1], sys.argv[2])))
