// VTK HyperTreeGrid export (kept apart: VTK's headers are slow to compile).
// The tree's levels from isotropicLevel down become hyper trees, one per root
// cell of the cropped domain, built depth first with a non-oriented cursor.
#include "wavamr/io/htg.h"

#include <algorithm>
#include <cerrno>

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
#include "wavamr/atomic_file.h"
#include "vtk_messages.h"

namespace wavamr {

namespace {

/// Bytes of VTK's HyperTreeGrid of @p trees hyper trees and @p vertices nodes:
/// the values (8 per node) and the trees' refinement arrays, 12 per node in all
/// (as vtkHyperTreeGrid::GetActualMemorySize reports), and about 1 KB per tree object.
std::int64_t htgGridBytes(std::int64_t trees, std::int64_t vertices) {
    constexpr std::int64_t kPerVertex = 12, kPerTree = 1024;
    return kPerTree * trees + kPerVertex * vertices;
}

/// Bytes VTK's XML writer adds while it writes that grid: per-tree descriptors
/// and the compressed appended-data buffers, about 28 per node (measured with
/// VmHWM around exportHtg of 10^3 to 10^6 nodes; VTK does not declare them).
std::int64_t htgWriterBytes(std::int64_t vertices) {
    constexpr std::int64_t kPerVertex = 28;
    return kPerVertex * vertices;
}

struct Builder {
    const GridHierarchy& g;
    const TreeLevels& levels;
    const detail::FieldSamples& samples;
    std::array<int, 3> axes;
    int dim;
    vtkDoubleArray* values;
    int depth = 0;

    /// Fine coordinates of the centre of cell c of level j.
    static std::array<double, 3> centre(const GridHierarchy& g, const std::array<int, 3>& axes, int dim, int j, const std::array<int, 3>& c) {
        std::array<double, 3> p{0, 0, 0};
        for (int q = 0; q < dim; ++q) {
            const int a = axes[std::size_t(q)];
            p[std::size_t(a)] = (c[std::size_t(a)] + 0.5) * g.stride(a, j);
        }
        return p;
    }

    // Cell c of level j, the cursor on its node: value, then children if it is split.
    // Child ichild has bit q set where it is the upper half along the q-th used
    // axis (VTK numbers children with the first axis fastest).
    void visit(vtkHyperTreeGridNonOrientedCursor* cursor, int j, const std::array<int, 3>& c) {
        const LevelCells& L = levels.at(j);
        const std::array<double, 3> p = centre(g, axes, dim, j, c);
        values->SetValue(cursor->GetGlobalNodeIndex(), samples.at(p[0], p[1], p[2]));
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

/// The corners of the centres of every cell of every level inside the cropped domain.
std::vector<std::uint64_t> htgPoints(const WaveletField& field, const TreeLevels& levels, std::int64_t* peak) {
    const GridHierarchy& g = field.grid;
    const int R = levels.first, J = g.maxLevel();
    const std::array<int, 3> axes = detail::usedAxes(g);
    const int dim = g.dimension();
    std::vector<std::int64_t> start{0};
    for (int j = R; j <= J; ++j) start.push_back(start.back() + levels.at(j).count());
    const detail::FieldSamples probe(field);
    return detail::collectPoints(start.back(), 4096, [&](std::int64_t n, std::vector<std::uint64_t>& pts) {
        const std::size_t l = std::size_t(std::upper_bound(start.begin(), start.end(), n) - start.begin()) - 1;
        const int j = R + int(l);
        const LevelCells& L = levels.at(j);
        const std::array<int, 3> c = L.cell(n - start[l]);
        const std::array<int, 3> d = croppedCellDims(g, R, j);
        if (c[0] >= d[0] || c[1] >= d[1] || c[2] >= d[2]) return;
        const std::array<double, 3> p = Builder::centre(g, axes, dim, j, c);
        probe.needAt(p[0], p[1], p[2], pts);
    }, peak);
}

}  // namespace

std::int64_t htgExportWorkBytes(const WaveletField& field, const AmrTree& tree, const HtgExportOptions&) {
    const GridHierarchy& g = field.grid;
    const int R = isotropicLevel(g), J = g.maxLevel();
    detail::checkExportable(field, tree, "HyperTreeGrid");
    const TreeLevels levels = treeLevels(tree, R, "HyperTreeGrid");
    std::int64_t levelBytes = 0, widest = 0, vertices = 0;
    for (int j = R; j <= J; ++j) {
        const LevelCells& L = levels.at(j);
        levelBytes += 9 * L.count();  // key + leaf flag
        widest = std::max(widest, L.count());
        const std::array<int, 3> d = croppedCellDims(g, R, j);
        for (std::int64_t t = 0; t < L.count(); ++t) {
            const std::array<int, 3> c = L.cell(t);
            vertices += c[0] < d[0] && c[1] < d[1] && c[2] < d[2];
        }
    }
    levelBytes += 16 * widest;  // treeLevels' leaves and split lists of one level while it builds
    std::int64_t collect = 0;
    const std::vector<std::uint64_t> points = htgPoints(field, levels, &collect);
    const std::int64_t U = std::int64_t(points.size());
    const std::array<int, 3> roots = croppedCellDims(g, R, R);
    const std::int64_t trees = std::int64_t(roots[0]) * roots[1] * roots[2];
    // The looked-up points are released once VTK holds every value, before the writer runs.
    const std::int64_t grid = htgGridBytes(trees, vertices);
    return levelBytes + std::max({collect, detail::FieldSamples::workBytes(field, points), 16 * U + grid, grid + htgWriterBytes(vertices)});
}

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
    detail::FieldSamples samples(field);
    samples.evaluate(htgPoints(field, levels, nullptr));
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
    Builder b{g, levels, samples, detail::usedAxes(g), g.dimension(), values, 0};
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
    samples.release();  // every value is in VTK's array now

    AtomicOutput out(path);
    {
        VtkMessages messages;
        vtkNew<vtkXMLHyperTreeGridWriter> writer;
        writer->SetInputData(htg);
        writer->SetFileName(out.tempPath().c_str());
        errno = 0;
        const int ok = writer->Write();
        const int err = errno;
        if (ok != 1 || writer->GetErrorCode() != 0) out.fail(vtkWriteFailure(writer->GetErrorCode(), err, messages.firstError()));
    }
    report(100);  // before the rename: a stop asked now still leaves nothing
    out.commit();
    fig.bytes = fileBytes(path);
    return fig;
}

}  // namespace wavamr
