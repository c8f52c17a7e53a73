// VTK HyperTreeGrid export (kept apart: VTK's headers are slow to compile).
// The tree's levels from isotropicLevel down become hyper trees, one per root
// cell of the cropped domain, built depth first with a non-oriented cursor.
#include "wavamr/io/htg.h"

#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkHyperTree.h>
#include <vtkHyperTreeGrid.h>
#include <vtkHyperTreeGridNonOrientedCursor.h>
#include <vtkNew.h>
#include <vtkXMLHyperTreeGridWriter.h>

#include "decoded_grid.h"
#include "export_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/io/atomic_file.h"

namespace wavamr {

namespace {

struct Builder {
    const GridHierarchy& g;
    const TreeLevels& levels;
    const detail::DecodedGrid& dg;
    std::array<int, 3> axes;
    int dim;
    vtkDoubleArray* values;
    int depth = 0;

    // Cell c of level j, the cursor on its node: value, then children if it is split.
    // Child ichild has bit q set where it is the upper half along the q-th used
    // axis (VTK numbers children with the first axis fastest).
    void visit(vtkHyperTreeGridNonOrientedCursor* cursor, int j, const std::array<int, 3>& c) {
        const LevelCells& L = levels.at(j);
        double p[3] = {0, 0, 0};
        for (int q = 0; q < dim; ++q) {
            const int a = axes[std::size_t(q)];
            p[a] = (c[std::size_t(a)] + 0.5) * g.stride(a, j);
        }
        values->SetValue(cursor->GetGlobalNodeIndex(), dg.at(p[0], p[1], p[2]));
        depth = std::max(depth, j - levels.first + 1);
        const std::int64_t n = L.find(L.key(c[0], c[1], c[2]));
        if (n < 0) throw RuntimeError("HyperTreeGrid: internal error, cell missing from the tree's levels");
        if (L.leaf[std::size_t(n)]) return;
        cursor->SubdivideLeaf();
        for (int ichild = 0; ichild < (1 << dim); ++ichild) {
            std::array<int, 3> child = c;
            for (int q = 0; q < dim; ++q) {
                const std::size_t a = std::size_t(axes[std::size_t(q)]);
                child[a] = 2 * c[a] + ((ichild >> q) & 1);
            }
            cursor->ToChild(static_cast<unsigned char>(ichild));
            visit(cursor, j + 1, child);
            cursor->ToParent();
        }
    }
};

}  // namespace

HtgExportFigures exportHtg(const WaveletField& field, const AmrTree& tree, const std::string& path, const HtgExportOptions& options) {
    checkOutputPath(path);
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    HtgExportFigures fig;
    const int R = isotropicLevel(g), J = g.maxLevel();
    TreeLevels levels;
    try {
        detail::checkExportable(field, tree, "HyperTreeGrid");
        levels = treeLevels(tree, R, "HyperTreeGrid");
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    report(10);
    const detail::DecodedGrid dg(field);
    report(40);
    const std::array<int, 3> roots = croppedCellDims(g, R, R);
    fig.rootCells = roots;

    vtkNew<vtkHyperTreeGrid> htg;
    htg->SetDimensions(roots[0] + (g.axis(0).size > 1 ? 1 : 0), roots[1] + (g.axis(1).size > 1 ? 1 : 0), roots[2] + (g.axis(2).size > 1 ? 1 : 0));
    htg->SetBranchFactor(2);
    vtkNew<vtkDoubleArray> coords[3];
    for (int a = 0; a < 3; ++a) {
        const bool used = g.axis(a).size > 1;
        const int n = used ? roots[std::size_t(a)] + 1 : 1;
        coords[a]->SetNumberOfTuples(n);
        for (int i = 0; i < n; ++i)
            coords[a]->SetValue(i, field.origin[std::size_t(a)] + field.spacing[std::size_t(a)] * double(i) * (used ? g.stride(a, R) : 0));
    }
    htg->SetXCoordinates(coords[0]);
    htg->SetYCoordinates(coords[1]);
    htg->SetZCoordinates(coords[2]);

    // Every node's value, indexed by global node index: count the nodes first.
    std::int64_t vertices = 0;
    for (int j = R; j <= J; ++j) {
        const LevelCells& L = levels.at(j);
        const std::array<int, 3> d = croppedCellDims(g, R, j);
        for (std::int64_t t = 0; t < L.count(); ++t) {
            const std::array<int, 3> c = L.cell(t);
            if (c[0] < d[0] && c[1] < d[1] && c[2] < d[2]) {
                ++vertices;
                fig.leaves += L.leaf[std::size_t(t)];
            }
        }
    }
    vtkNew<vtkDoubleArray> values;
    values->SetName(field.name.c_str());
    values->SetNumberOfTuples(vertices);
    Builder b{g, levels, dg, detail::usedAxes(g), g.dimension(), values, 0};
    vtkNew<vtkHyperTreeGridNonOrientedCursor> cursor;
    const vtkIdType trees = htg->GetMaxNumberOfTrees();
    vtkIdType offset = 0;
    for (vtkIdType t = 0; t < trees; ++t) {
        unsigned int ijk[3];
        htg->GetLevelZeroCoordinatesFromIndex(t, ijk[0], ijk[1], ijk[2]);
        htg->InitializeNonOrientedCursor(cursor, t, true);
        cursor->SetGlobalIndexStart(offset);
        b.visit(cursor, R, {int(ijk[0]), int(ijk[1]), int(ijk[2])});
        offset += cursor->GetTree()->GetNumberOfVertices();
        if ((t & 1023) == 0) report(40 + 40.0 * double(t) / double(trees));
    }
    if (offset != vertices) throw RuntimeError("HyperTreeGrid: internal error, " + std::to_string(offset) + " nodes built for " + std::to_string(vertices) + " cells");
    htg->GetCellData()->SetScalars(values);
    fig.trees = trees;
    fig.vertices = vertices;
    fig.depth = b.depth;
    report(80);

    AtomicOutput out(path);
    vtkNew<vtkXMLHyperTreeGridWriter> writer;
    writer->SetInputData(htg);
    writer->SetFileName(out.tempPath().c_str());
    if (writer->Write() != 1 || writer->GetErrorCode() != 0) throw RuntimeError(fileMessage(path, "VTK could not write the HyperTreeGrid"));
    out.commit();
    fig.bytes = fileBytes(path);
    report(100);
    return fig;
}

}  // namespace wavamr
