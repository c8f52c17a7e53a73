// Chombo export: block levels from the tree (amr/boxes.h), values from the
// decoded field, then the format-level writer (chombo_writer.cpp).
#include "wavamr/io/chombo_export.h"

#include <cstdio>

#include "decoded_grid.h"
#include "export_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"

namespace wavamr {

namespace {

Box toChomboAxes(const Box& b, const std::array<int, 3>& axes, int dim) {
    Box c;
    for (int q = 0; q < 3; ++q) {
        c.lo[std::size_t(q)] = q < dim ? b.lo[std::size_t(axes[std::size_t(q)])] : 0;
        c.hi[std::size_t(q)] = q < dim ? b.hi[std::size_t(axes[std::size_t(q)])] : 0;
    }
    return c;
}

}  // namespace

ChomboFile buildChombo(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options, ChomboExportFigures* figures) {
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    detail::checkExportable(field, tree, "Chombo");
    const int D = g.dimension();
    if (D < 2) throw InputError("Chombo: a " + std::to_string(D) + "-D field cannot be written: Chombo files hold 2-D or 3-D data");
    if (!cubicCells(g, field.spacing))
        throw InputError("Chombo: the cells are not cubes (spacing " + detail::triple(field.spacing, " x ") +
                         "): a Chombo level has one dx for all axes; use the .vtu, .htg or .npy outputs instead");
    const std::array<int, 3> axes = detail::usedAxes(g);
    const int R = isotropicLevel(g);
    const TreeLevels levels = treeLevels(tree, R, "Chombo");
    report(10);
    const std::vector<LevelBoxes> blocks = levelBoxes(levels, g, options.boxes);
    report(20);
    const detail::DecodedGrid dg(field);
    report(50);

    ChomboFile cf;
    cf.spaceDim = D;
    cf.components = {field.name};
    cf.nodeCentred = options.nodeCentred;
    for (int q = 0; q < D; ++q) cf.periodic[std::size_t(q)] = g.axis(axes[std::size_t(q)]).periodic;
    const double h = field.spacing[std::size_t(axes[0])];
    const int nodeExtra = options.nodeCentred ? 1 : 0;
    std::int64_t values = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const LevelBoxes& B = blocks[b];
        const int S = g.stride(axes[0], B.treeLevel);
        ChomboLevel L;
        L.dx = h * S;
        L.probDomain = toChomboAxes(B.domain, axes, D);
        std::vector<std::int64_t> offset(1, 0);
        for (const Box& box : B.boxes) {
            L.boxes.push_back(toChomboAxes(box, axes, D));
            offset.push_back(offset.back() + chomboBoxValues(L.boxes.back(), D, options.nodeCentred));
        }
        L.data.resize(std::size_t(offset.back()));
        // Fortran order over Chombo's axes: i fastest.
        parallelFor(0, std::int64_t(L.boxes.size()), [&](std::int64_t n) {
            const Box& c = L.boxes[std::size_t(n)];
            double* out = L.data.data() + offset[std::size_t(n)];
            const int kHi = D == 3 ? c.hi[2] + nodeExtra : 0;
            for (int k = c.lo[2]; k <= kHi; ++k)
                for (int j = c.lo[1]; j <= c.hi[1] + nodeExtra; ++j)
                    for (int i = c.lo[0]; i <= c.hi[0] + nodeExtra; ++i) {
                        const int idx[3] = {i, j, k};
                        double p[3] = {0, 0, 0};
                        for (int q = 0; q < D; ++q)
                            p[axes[std::size_t(q)]] = options.nodeCentred ? double(idx[q]) * S : (idx[q] + 0.5) * S;
                        *out++ = options.nodeCentred ? dg.node(int(p[0]), int(p[1]), int(p[2])) : dg.at(p[0], p[1], p[2]);
                    }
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
