"""Opens two VTK HyperTreeGrid files with VTK's reader and compares them tree by
tree, vertex by vertex (a non-oriented cursor walks both in child order): the
same root grid, the same refinement, the first array's values within TOL.
Usage: htg_compare.py A.htg B.htg TOL
Exit 0 when they match, 1 with a message otherwise."""
import sys

from vtkmodules.vtkCommonDataModel import vtkHyperTreeGridNonOrientedCursor
from vtkmodules.vtkIOXML import vtkXMLHyperTreeGridReader


def load(path):
    r = vtkXMLHyperTreeGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


a, b, tol = load(sys.argv[1]), load(sys.argv[2]), float(sys.argv[3])
errors = []
if a.GetDimensions() != b.GetDimensions():
    errors.append("root grids differ: %s and %s" % (a.GetDimensions(), b.GetDimensions()))
if a.GetNumberOfVertices() != b.GetNumberOfVertices():
    errors.append("vertices differ: %d and %d" % (a.GetNumberOfVertices(), b.GetNumberOfVertices()))
for axis in ("X", "Y", "Z"):
    ca, cb = getattr(a, "Get%sCoordinates" % axis)(), getattr(b, "Get%sCoordinates" % axis)()
    if ca.GetNumberOfTuples() != cb.GetNumberOfTuples() or any(abs(ca.GetValue(i) - cb.GetValue(i)) > 1e-12 for i in range(ca.GetNumberOfTuples())):
        errors.append("%s coordinates differ" % axis)
va, vb = a.GetCellData().GetArray(0), b.GetCellData().GetArray(0)
if va is None or vb is None or va.GetName() != vb.GetName():
    errors.append("cell arrays differ: %s and %s" % (va and va.GetName(), vb and vb.GetName()))
worst, seen = 0.0, 0
if not errors:
    ca, cb = vtkHyperTreeGridNonOrientedCursor(), vtkHyperTreeGridNonOrientedCursor()
    stack = []
    for t in range(a.GetMaxNumberOfTrees()):
        a.InitializeNonOrientedCursor(ca, t)
        b.InitializeNonOrientedCursor(cb, t)

        def walk():
            global worst, seen
            if ca.IsLeaf() != cb.IsLeaf():
                errors.append("tree %d: a vertex at depth %d is a leaf in one file only" % (t, ca.GetLevel()))
                return
            worst = max(worst, abs(va.GetValue(ca.GetGlobalNodeIndex()) - vb.GetValue(cb.GetGlobalNodeIndex())))
            seen += 1
            if not ca.IsLeaf():
                for c in range(ca.GetNumberOfChildren()):
                    ca.ToChild(c)
                    cb.ToChild(c)
                    walk()
                    ca.ToParent()
                    cb.ToParent()

        walk()
        if len(errors) > 5:
            break
    if seen != a.GetNumberOfVertices():
        errors.append("walked %d of %d vertices" % (seen, a.GetNumberOfVertices()))
    if worst > tol:
        errors.append("largest value difference %g > %g" % (worst, tol))
print({"vertices": seen, "worst": worst})
if errors:
    print("\n".join(errors[:10]))
    sys.exit(1)
