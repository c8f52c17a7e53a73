"""Reads a Chombo HDF5 file with h5py and checks root attributes and values at
chosen cells or nodes of chosen boxes (yt reads cell-centred Chombo data only,
so node-centred files, data_centering = 7, are checked here).
Usage: chombo_node_check.py FILE EXPECT.json
EXPECT.json: {"dim": D, "centering": "cell"|"node",
              "int_attrs": {NAME: value}          root attributes that must be int32 and equal
              "attrs_contain": {NAME: substring}  root fixed-length string attributes
              "samples": [[level, box, i, j, k, value], ...]  cell/node indices of the level
              "tolerance": t}
Exit 0 when everything matches, 1 with a message otherwise."""
import json
import sys

import h5py
import numpy as np

path, exp = sys.argv[1], json.load(open(sys.argv[2]))
errors = []
D = exp["dim"]
extra = 1 if exp.get("centering") == "node" else 0
with h5py.File(path, "r") as f:
    root = f["/"]
    for name, v in exp.get("int_attrs", {}).items():
        if name not in root.attrs:
            errors.append("no root attribute " + name)
            continue
        a = root.attrs[name]
        if np.asarray(a).dtype != np.int32:
            errors.append("%s is %s, not int32" % (name, np.asarray(a).dtype))
        if int(a) != v:
            errors.append("%s = %s, expected %s" % (name, a, v))
    for name, sub in exp.get("attrs_contain", {}).items():
        if name not in root.attrs:
            errors.append("no root attribute " + name)
            continue
        t = root.attrs.get_id(name).get_type()
        if not isinstance(t, h5py.h5t.TypeStringID) or t.is_variable_str():
            errors.append("%s is not a fixed-length string" % name)
        s = root.attrs[name]
        s = s.decode() if isinstance(s, bytes) else str(s)
        if sub not in s:
            errors.append("%s = %r does not contain %r" % (name, s, sub))
    if "data_centering" in root.attrs and extra == 0:
        errors.append("cell-centred file has data_centering")
    worst = 0.0
    for level, box, i, j, k, v in exp.get("samples", []):
        g = f["level_%d" % level]
        b = g["boxes"][box]
        lo = [int(b[n]) for n in range(D)]
        hi = [int(b[D + n]) for n in range(D)]
        shape = [hi[n] - lo[n] + 1 + extra for n in range(D)]
        off = g["data:offsets=0"][box : box + 2]
        if off[1] - off[0] != int(np.prod(shape)):
            errors.append("level %d box %d holds %d values, expected %d" % (level, box, off[1] - off[0], np.prod(shape)))
            continue
        data = g["data:datatype=0"][off[0] : off[1]].reshape(shape, order="F")
        idx = [i, j, k][:D]
        rel = tuple(idx[n] - lo[n] for n in range(D))
        if any(r < 0 or r >= s for r, s in zip(rel, shape)):
            errors.append("sample %s outside box %d of level %d" % (idx, box, level))
            continue
        worst = max(worst, abs(float(data[rel]) - v))
    if worst > exp.get("tolerance", 0.0):
        errors.append("values differ by up to %g (tolerance %g)" % (worst, exp["tolerance"]))
print(json.dumps({"worst": worst, "samples": len(exp.get("samples", []))}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
