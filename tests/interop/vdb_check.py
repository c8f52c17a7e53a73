"""Reads an OpenVDB file with pyopenvdb (the real reader) and checks grids.
Usage: vdb_check.py FILE EXPECT.json
EXPECT.json: {"grids": {NAME: {"voxel_size": h, "origin": [x, y, z], "active": n,
              "samples": [[i, j, k, value], ...], "meta": {KEY: value}}}, "tolerance": t}
Also runs vdb_print and checks it lists every grid."""
import json
import subprocess
import sys

import pyopenvdb as vdb

path, exp = sys.argv[1], json.load(open(sys.argv[2]))
errors = []
names = [g.name for g in vdb.readAllGridMetadata(path)]
for name, e in exp["grids"].items():
    if name not in names:
        errors.append("grid %s missing (file has %s)" % (name, names))
        continue
    g = vdb.read(path, name)
    if str(g.gridClass) not in ("fog volume", "GRID_FOG_VOLUME", "fog"):
        errors.append("%s: class %s" % (name, g.gridClass))
    vs = g.transform.voxelSize()
    if abs(vs[0] - e["voxel_size"]) > 1e-12 * e["voxel_size"]:
        errors.append("%s: voxel size %s, expected %s" % (name, vs, e["voxel_size"]))
    w = g.transform.indexToWorld((0, 0, 0))
    if max(abs(w[a] - e["origin"][a]) for a in range(3)) > 1e-9:
        errors.append("%s: voxel (0,0,0) at %s, expected %s" % (name, w, e["origin"]))
    if g.activeVoxelCount() != e["active"]:
        errors.append("%s: %d active voxels, expected %d" % (name, g.activeVoxelCount(), e["active"]))
    acc = g.getConstAccessor()
    worst = 0.0
    for i, j, k, v in e["samples"]:
        val, active = acc.probeValue((i, j, k))
        if not active:
            errors.append("%s: voxel %s not active" % (name, (i, j, k)))
        worst = max(worst, abs(val - v))
    if worst > exp["tolerance"]:
        errors.append("%s: values differ by up to %g" % (name, worst))
    for key, v in e.get("meta", {}).items():
        if key not in g.metadata or g.metadata[key] != v:
            errors.append("%s: metadata %s = %s, expected %s" % (name, key, g.metadata.get(key), v))
out = subprocess.run(["vdb_print", path], capture_output=True, text=True)
if out.returncode != 0:
    errors.append("vdb_print failed: " + out.stderr)
for name in exp["grids"]:
    if name not in out.stdout:
        errors.append("vdb_print does not list " + name)
print(json.dumps({"grids": names}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
