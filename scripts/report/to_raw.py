#!/usr/bin/python3
"""Helpers for the ZFP peer: volume -> float32 raw (x fastest), or the max
and RMS difference of two float32 raw files. Prints one JSON object."""
import json
import sys

import numpy as np

if sys.argv[1] == "--maxdiff":
    a = np.fromfile(sys.argv[2], dtype=np.float32)
    b = np.fromfile(sys.argv[3], dtype=np.float32)
    d = np.abs(a.astype(np.float64) - b)
    print(json.dumps({"max_error": float(np.max(d)), "rms_error": float(np.sqrt(np.mean(d * d)))}))
    sys.exit(0)
src, dst = sys.argv[1], sys.argv[2]
if src.endswith(".npy"):
    v = np.load(src)
elif src.endswith(".raw"):
    args = sys.argv[3:]
    dims = [int(x) for x in args[args.index("--dims") + 1].split(",")]
    dtype = {"uint8": np.uint8, "int16": "<i2", "uint16": "<u2", "float32": "<f4", "float64": "<f8"}[args[args.index("--dtype") + 1]]
    v = np.fromfile(src, dtype=dtype).reshape(dims[::-1])
else:
    raise SystemExit("zfp peer: unsupported input " + src)
np.ascontiguousarray(v, dtype=np.float32).tofile(dst)
print(json.dumps({"shape": list(v.shape)}))
