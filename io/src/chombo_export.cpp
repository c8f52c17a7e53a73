// Chombo export: block levels from the tree (amr/boxes.h), values from the
// decoded field, then the format-level writer (chombo_writer.cpp).
#include "wavamr/io/chombo_export.h"

#include <algorithm>
#include <cstdio>

#include "decoded_grid.h"
#include "export_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"

namespace wavamr {

namespace {

IndexBox toChomboAxes(const IndexBox& b, const std::array<int, 3>& axes, int dim) {
    IndexBox c;
    for (int q = 0; q < 3; ++q) {
        c.lo[std::size_t(q)] = q < dim ? b.lo[std::size_t(axes[std::size_t(q)])] : 0;
        c.hi[std::size_t(q)] = q < dim ? b.hi[std::size_t(axes[std::size_t(q)])] : 0;
    }
    return c;
}

}  // namespace

namespace {

/// Calls f(p) with the fine coordinates of the values of row (j, k) of box
/// @p c (Chombo axes, tree-level stride @p S), i ascending: cell centres, or
/// nodes (to hi + 1) when @p node.
template <class F>
void forRowSamples(const IndexBox& c, int D, const std::array<int, 3>& axes, int S, bool node, int j, int k, F&& f) {
    for (int i = c.lo[0]; i <= c.hi[0] + (node ? 1 : 0); ++i) {
        const int idx[3] = {i, j, k};
        double p[3] = {0, 0, 0};
        for (int q = 0; q < D; ++q) p[axes[std::size_t(q)]] = node ? double(idx[q]) * S : (idx[q] + 0.5) * S;
        f(p);
    }
}

/// The same over the whole box in the file's order (Fortran order, i fastest).
template <class F>
void forBoxSamples(const IndexBox& c, int D, const std::array<int, 3>& axes, int S, bool node, F&& f) {
    const int extra = node ? 1 : 0;
    const int kHi = D == 3 ? c.hi[2] + extra : 0;
    for (int k = c.lo[2]; k <= kHi; ++k)
        for (int j = c.lo[1]; j <= c.hi[1] + extra; ++j) forRowSamples(c, D, axes, S, node, j, k, f);
}

/// Everything buildChombo() derives from the tree before it evaluates the field.
struct ChomboPlan {
    std::array<int, 3> axes{0, 1, 2};
    int R = 0;
    TreeLevels levels;
    std::vector<LevelBoxes> blocks;
    std::vector<ChomboLevel> out;             ///< dx, domain, boxes (Chombo axes); no data yet
    std::vector<std::vector<std::int64_t>> offset;  ///< per level, first value of each box
    std::vector<std::uint64_t> points;        ///< the fine points the values read (sorted unique)
    std::int64_t collectBytes = 0;            ///< peak of collectPoints
};

ChomboPlan planChombo(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options, const detail::Reporter& report) {
    const GridHierarchy& g = field.grid;
    detail::checkExportable(field, tree, "Chombo");
    const int D = g.dimension();
    if (D < 2) throw InputError("Chombo: a " + std::to_string(D) + "-D field cannot be written: Chombo files hold 2-D or 3-D data");
    if (!cubicCells(g, field.spacing))
        throw InputError("Chombo: the cells are not cubes (spacing " + detail::triple(field.spacing, " x ") +
                         "): a Chombo level has one dx for all axes; use the .vtu, .htg or .npy outputs instead");
    ChomboPlan plan;
    plan.axes = detail::usedAxes(g);
    plan.R = isotropicLevel(g);
    plan.levels = treeLevels(tree, plan.R, "Chombo");
    report(10);
    plan.blocks = levelBoxes(plan.levels, g, options.boxes);
    report(20);
    const double h = field.spacing[std::size_t(plan.axes[0])];
    // Items for the point list: rows (fixed j, k) of every box of every level.
    struct RowRef {
        std::size_t level, box;
        std::int64_t firstRow;
    };
    std::vector<RowRef> boxRows;
    std::int64_t rows = 0;
    const int extra = options.nodeCentred ? 1 : 0;
    for (std::size_t b = 0; b < plan.blocks.size(); ++b) {
        const LevelBoxes& B = plan.blocks[b];
        ChomboLevel L;
        L.dx = h * g.stride(plan.axes[0], B.treeLevel);
        L.probDomain = toChomboAxes(B.domain, plan.axes, D);
        std::vector<std::int64_t> offset(1, 0);
        for (const IndexBox& box : B.boxes) {
            const IndexBox c = toChomboAxes(box, plan.axes, D);
            boxRows.push_back({b, L.boxes.size(), rows});
            rows += std::int64_t(c.hi[1] - c.lo[1] + 1 + extra) * (D == 3 ? c.hi[2] - c.lo[2] + 1 + extra : 1);
            L.boxes.push_back(c);
            offset.push_back(offset.back() + chomboBoxValues(c, D, options.nodeCentred));
        }
        plan.out.push_back(std::move(L));
        plan.offset.push_back(std::move(offset));
    }
    const detail::FieldSamples probe(field);
    plan.points = detail::collectPoints(rows, 16, [&](std::int64_t n, std::vector<std::uint64_t>& pts) {
        const auto it = std::upper_bound(boxRows.begin(), boxRows.end(), n, [](std::int64_t v, const RowRef& r) { return v < r.firstRow; }) - 1;
        const IndexBox& c = plan.out[it->level].boxes[it->box];
        const int S = g.stride(plan.axes[0], plan.blocks[it->level].treeLevel);
        const std::int64_t r = n - it->firstRow, ny = c.hi[1] - c.lo[1] + 1 + extra;
        const int j = c.lo[1] + int(r % ny), k = D == 3 ? c.lo[2] + int(r / ny) : 0;
        forRowSamples(c, D, plan.axes, S, options.nodeCentred, j, k, [&](const double* p) {
            if (options.nodeCentred) probe.needNode(int(p[0]), int(p[1]), int(p[2]), pts);
            else probe.needAt(p[0], p[1], p[2], pts);
        });
    }, &plan.collectBytes);
    return plan;
}

}  // namespace

std::int64_t chomboExportWorkBytes(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options) {
    const ProgressCallback none;
    const detail::Reporter quiet(none);
    const ChomboPlan plan = planChombo(field, tree, options, quiet);
    std::int64_t levelBytes = 0, widest = 0, values = 0, boxBytes = 0;
    for (const LevelCells& L : plan.levels.levels) {
        levelBytes += 9 * L.count();  // key + leaf flag
        widest = std::max(widest, L.count());
    }
    levelBytes += 16 * widest;  // treeLevels' leaves and split lists of one level while it builds
    for (std::size_t b = 0; b < plan.out.size(); ++b) {
        values += plan.offset[b].back();
        boxBytes += std::int64_t(plan.out[b].boxes.size() + plan.blocks[b].boxes.size()) * std::int64_t(sizeof(IndexBox)) + 8 * std::int64_t(plan.offset[b].size());
    }
    const std::int64_t U = std::int64_t(plan.points.size());
    const std::int64_t evaluate = detail::FieldSamples::workBytes(field, plan.points);
    const std::int64_t fill = 16 * U + 8 * values;  // keys and values, and the file's data
    return levelBytes + boxBytes + std::max({plan.collectBytes, evaluate, fill});
}

ChomboFile buildChombo(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options, ChomboExportFigures* figures) {
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    ChomboPlan plan = planChombo(field, tree, options, report);
    const int D = g.dimension();
    const std::array<int, 3> axes = plan.axes;
    const int R = plan.R;
    const std::vector<LevelBoxes>& blocks = plan.blocks;
    detail::FieldSamples samples(field);
    samples.evaluate(std::move(plan.points));
    report(50);

    ChomboFile cf;
    cf.spaceDim = D;
    cf.components = {field.name};
    cf.nodeCentred = options.nodeCentred;
    for (int q = 0; q < D; ++q) cf.periodic[std::size_t(q)] = g.axis(axes[std::size_t(q)]).periodic;
    std::int64_t values = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const int S = g.stride(axes[0], blocks[b].treeLevel);
        ChomboLevel& L = plan.out[b];
        const std::vector<std::int64_t>& offset = plan.offset[b];
        L.data.resize(std::size_t(offset.back()));
        parallelFor(0, std::int64_t(L.boxes.size()), [&](std::int64_t n) {
            double* out = L.data.data() + offset[std::size_t(n)];
            forBoxSamples(L.boxes[std::size_t(n)], D, axes, S, options.nodeCentred, [&](const double* p) {
                *out++ = options.nodeCentred ? samples.node(int(p[0]), int(p[1]), int(p[2])) : samples.at(p[0], p[1], p[2]);
            });
        });
        values += offset.back();
        cf.levels.push_back(std::move(L));
        report(50 + 50.0 * double(b + 1) / double(blocks.size()));
    }

    // Provenance and geometry Chombo's layout has no place for.
    const std::array<int, 3> rootCells = croppedCellDims(g, R, R);
    const std::string embedding = detail::embeddingNote(g, R);
    std::string axisNames;
    for (int q = 0; q < D; ++q) axisNames += "xyz"[axes[std::size_t(q)]];
    cf.notes = {{"wavamr_axes", axisNames},
                {"wavamr_origin", detail::triple(field.origin, " ")},
                {"wavamr_spacing", detail::triple(field.spacing, " ")},
                {"wavamr_input_dims", detail::triple(g.dims(), " ")},
                {"wavamr_padded_dims", detail::triple(g.paddedDims(), " ")},
                {"wavamr_root_tree_level", std::to_string(R)},
                {"wavamr_embedding", embedding},
                {"wavamr_centering", options.nodeCentred ? "node" : "cell"},
                {"wavamr_eps", detail::number(field.eps)},
                {"wavamr_norm", std::string(normName(field.norm)) + " " + detail::number(field.normValue)}};

    if (figures) {
        *figures = {};
        figures->axes = axes;
        for (int q = 0; q < 3; ++q) figures->domainCells[std::size_t(q)] = q < D ? rootCells[std::size_t(axes[std::size_t(q)])] : 1;
        figures->embedded = embedding != "none";
        figures->values = values;
        for (std::size_t b = 0; b < blocks.size(); ++b) {
            ChomboLevelFigures lf;
            lf.treeLevel = blocks[b].treeLevel;
            lf.dx = cf.levels[b].dx;
            lf.boxes = cf.levels[b].boxes;
            lf.treeCells = blocks[b].treeCells;
            lf.boxCells = blocks[b].boxCells;
            lf.efficiency = blocks[b].efficiency();
            figures->levels.push_back(std::move(lf));
        }
    }
    return cf;
}

ChomboExportFigures exportChombo(const WaveletField& field, const AmrTree& tree, const std::string& path, const ChomboExportOptions& options) {
    checkOutputPath(path);
    ChomboExportFigures fig;
    const ChomboFile cf = [&] {
        try {
            return buildChombo(field, tree, options, &fig);
        } catch (const InputError& e) {
            throw InputError(fileMessage(path, e.what()));
        }
    }();
    writeChombo(path, cf, true);
    fig.bytes = fileBytes(path);
    return fig;
}

}  // namespace wavamr
