"""Reads a VTK HyperTreeGrid (.htg) with VTK's own XML reader and checks it.
Usage: htg_check.py FILE EXPECT.json
EXPECT.json: {"dim": D, "trees": T, "leaves": N, "array": NAME, "branch_factor": 2,
              "cells": [[cx, cy, cz, wx, wy, wz, value], ...]  every leaf: world centre, widths, value
              "tolerance": t}
Walks every tree with a geometry cursor; each leaf must be one of the expected
cells (same centre and widths) with the expected value, and every expected cell
must be found exactly once. Exit 0 when everything matches, 1 otherwise."""
import json
import sys

from vtkmodules.vtkCommonDataModel import vtkHyperTreeGridNonOrientedGeometryCursor
from vtkmodules.vtkIOXML import vtkXMLHyperTreeGridReader

path, exp = sys.argv[1], json.load(open(sys.argv[2]))
errors = []
reader = vtkXMLHyperTreeGridReader()
reader.SetFileName(path)
reader.Update()
htg = reader.GetOutput()
if htg is None or htg.GetNumberOfLeaves() == 0:
    print("VTK read no HyperTreeGrid from " + path, file=sys.stderr)
    sys.exit(1)
if htg.GetDimension() != exp["dim"]:
    errors.append("dimension %d, expected %d" % (htg.GetDimension(), exp["dim"]))
if htg.GetBranchFactor() != exp.get("branch_factor", 2):
    errors.append("branch factor %d" % htg.GetBranchFactor())
if htg.GetMaxNumberOfTrees() != exp["trees"]:
    errors.append("%d trees, expected %d" % (htg.GetMaxNumberOfTrees(), exp["trees"]))
if htg.GetNumberOfLeaves() != exp["leaves"]:
    errors.append("%d leaves, expected %d" % (htg.GetNumberOfLeaves(), exp["leaves"]))
arr = htg.GetCellData().GetArray(exp["array"])
if arr is None:
    errors.append("no cell array " + exp["array"])
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)

# Expected leaves keyed by their centre, rounded to a fraction of the smallest width.
cells = exp["cells"]
unit = min(min(w for w in c[3:6] if w > 0) for c in cells) * 1e-3


def key(c):
    return tuple(int(round(v / unit)) for v in c)


want = {}
for c in cells:
    want[key(c[0:3])] = c
seen = set()
worst = 0.0
leaves = 0


def walk(cur):
    global worst, leaves
    if cur.IsLeaf():
        leaves += 1
        b = [0.0] * 6
        cur.GetBounds(b)
        centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
        widths = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
        k = key(centre)
        if k not in want:
            if len(errors) < 20:
                errors.append("unexpected leaf at %s, widths %s" % (centre, widths))
            return
        if k in seen:
            errors.append("leaf at %s seen twice" % centre)
        seen.add(k)
        c = want[k]
        if max(abs(widths[a] - c[3 + a]) for a in range(3)) > unit:
            errors.append("leaf at %s has widths %s, expected %s" % (centre, widths, c[3:6]))
        worst = max(worst, abs(arr.GetValue(cur.GetGlobalNodeIndex()) - c[6]))
        return
    for i in range(cur.GetNumberOfChildren()):
        cur.ToChild(i)
        walk(cur)
        cur.ToParent()


for t in range(htg.GetMaxNumberOfTrees()):
    cur = vtkHyperTreeGridNonOrientedGeometryCursor()
    htg.InitializeNonOrientedGeometryCursor(cur, t)
    if cur.GetTree() is None:
        errors.append("tree %d is missing" % t)
        continue
    walk(cur)
if leaves != exp["leaves"]:
    errors.append("walked %d leaves, expected %d" % (leaves, exp["leaves"]))
if len(seen) != len(want):
    errors.append("%d of %d expected leaves found" % (len(seen), len(want)))
if worst > exp["tolerance"]:
    errors.append("leaf values differ by up to %g (tolerance %g)" % (worst, exp["tolerance"]))
print(json.dumps({"leaves": leaves, "trees": htg.GetMaxNumberOfTrees(), "worst": worst}))
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
