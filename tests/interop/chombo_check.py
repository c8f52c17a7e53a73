"""Opens a Chombo HDF5 file with yt and h5py (the real readers) and checks it.
Usage: chombo_check.py FILE EXPECT.json
EXPECT.json: {"levels": L, "grids": [n0, n1, ...], "dim": 3, "component": "u",
              "samples": [[x, y, z, value], ...], "tolerance": t, "centering": "cell"|"node"}
Exit 0 when everything matches, 1 with a message otherwise."""
import json
import sys

import h5py
import numpy as np

path, expect_path = sys.argv[1], sys.argv[2]
exp = json.load(open(expect_path))
errors = []

# --- h5py: attribute names and types of the layout
with h5py.File(path, "r") as f:
    def want(obj, name, kind):
        if name not in obj.attrs:
            errors.append("missing attribute %s on %s" % (name, obj.name))
            return
        v = obj.attrs[name]
        dt = np.asarray(v).dtype
        if kind == "int32" and dt != np.int32:
            errors.append("%s:%s is %s, not int32" % (obj.name, name, dt))
        if kind == "float64" and dt != np.float64:
            errors.append("%s:%s is %s, not float64" % (obj.name, name, dt))
        if kind == "fixedstr":
            t = obj.attrs.get_id(name).get_type()
            if not isinstance(t, h5py.h5t.TypeStringID) or t.is_variable_str():
                errors.append("%s:%s is not a fixed-length string" % (obj.name, name))
    root = f["/"]
    for n in ["num_levels", "num_components", "iteration", "max_level"]:
        want(root, n, "int32")
    want(root, "time", "float64")
    want(root, "filetype", "fixedstr")
    want(root, "component_0", "fixedstr")
    comp = root.attrs["component_0"]
    comp = comp.decode() if isinstance(comp, bytes) else str(comp)
    if comp != exp["component"]:
        errors.append("component_0 is %r, expected %r" % (comp, exp["component"]))
    want(f["Chombo_global"], "SpaceDim", "int32")
    if "testReal" not in f["Chombo_global"].attrs:
        errors.append("Chombo_global has no testReal")
    if int(root.attrs["num_levels"]) != exp["levels"]:
        errors.append("num_levels %d, expected %d" % (root.attrs["num_levels"], exp["levels"]))
    for l in range(exp["levels"]):
        g = f["level_%d" % l]
        for n in ["dx", "dt", "time"]:
            want(g, n, "float64")
        want(g, "ref_ratio", "int32")
        pd = g.attrs["prob_domain"]
        names = pd.dtype.names
        axes = "ijk"[: exp["dim"]]
        if names != tuple(["lo_" + a for a in axes] + ["hi_" + a for a in axes]):
            errors.append("level_%d prob_domain fields %s" % (l, names))
        for n in ["boxes", "data:datatype=0", "data:offsets=0", "Processors"]:
            if n not in g:
                errors.append("level_%d has no %s" % (l, n))
        if g["data:offsets=0"].dtype != np.int64:
            errors.append("data:offsets=0 is not int64")
        if len(g["data:offsets=0"]) != len(g["boxes"]) + 1:
            errors.append("data:offsets=0 is not nboxes+1 long")
        if len(g["boxes"]) != exp["grids"][l]:
            errors.append("level_%d has %d boxes, expected %d" % (l, len(g["boxes"]), exp["grids"][l]))
        da = g["data_attributes"]
        for n in ["outputGhost", "ghost", "comps", "objectType"]:
            if n not in da.attrs:
                errors.append("level_%d/data_attributes has no %s" % (l, n))

# --- yt: a ChomboDataset with the right levels, grids, parents and values
import yt  # noqa: E402

yt.set_log_level(50)
ds = yt.load(path)
if type(ds).__name__ != "ChomboDataset":
    errors.append("yt loaded a %s" % type(ds).__name__)
ds.index
grids = ds.index.grids
levels = [int(g.Level) for g in grids]
for l in range(exp["levels"]):
    if levels.count(l) != exp["grids"][l]:
        errors.append("yt sees %d grids on level %d, expected %d" % (levels.count(l), l, exp["grids"][l]))
for g in grids:
    if g.Level > 0:
        if g.Parent is None:
            errors.append("grid %d on level %d has no parent" % (g.id, g.Level))
        else:
            par = g.Parent if not isinstance(g.Parent, list) else g.Parent[0]
            if par.Level != g.Level - 1:
                errors.append("grid %d's parent is on level %d" % (g.id, par.Level))
field = ("chombo", exp["component"])
worst = 0.0
for x, y, z, v in exp["samples"]:
    p = [x, y, z][: exp["dim"]] + [0.5] * (3 - exp["dim"])
    got = float(ds.point(ds.arr(p, "code_length"))[field][0])
    worst = max(worst, abs(got - v))
if worst > exp["tolerance"]:
    errors.append("values at sample points differ by up to %g (tolerance %g)" % (worst, exp["tolerance"]))
# covering grid of the finest level over the whole domain: no cell left empty
cg = ds.covering_grid(level=0, left_edge=ds.domain_left_edge, dims=ds.domain_dimensions)
vals = np.asarray(cg[field])
if not np.all(np.isfinite(vals)):
    errors.append("covering grid has non-finite values")
print(json.dumps({"worst_sample_error": worst, "grids": len(grids), "levels": max(levels) + 1}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
