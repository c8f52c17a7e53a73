// OpenVDB export: level grids from the tree, or one resampled grid; the
// format-level writer (vdb_writer.cpp) does the OpenVDB part.
#include "wavamr/io/vdb_export.h"

#include <algorithm>
#include <cmath>
#include <tbb/parallel_sort.h>

#include "decoded_grid.h"
#include "export_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/io/atomic_file.h"

namespace wavamr {

namespace {

void checkCubic(const WaveletField& field) {
    if (!cubicCells(field.grid, field.spacing))
        throw InputError("OpenVDB: the cells are not cubes (spacing " + detail::triple(field.spacing, " x ") +
                         "): VDB voxels are cubes; use the .vtu, .htg or .npy outputs instead");
}

}  // namespace

std::vector<VdbGrid> vdbLevelGrids(const WaveletField& field, const AmrTree& tree, const VdbExportOptions& options) {
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    detail::checkExportable(field, tree, "OpenVDB");
    checkCubic(field);
    const int R = isotropicLevel(g), J = g.maxLevel();
    const TreeLevels levels = treeLevels(tree, R, "OpenVDB");
    report(10);
    const detail::DecodedGrid dg(field);
    report(40);
    const std::array<int, 3> axes = detail::usedAxes(g);
    const int dim = g.dimension();
    const double h = field.spacing[std::size_t(axes[0])];
    std::vector<VdbGrid> out;
    for (int j = R; j <= J; ++j) {
        const LevelCells& L = levels.at(j);
        const std::array<int, 3> dom = croppedCellDims(g, R, j);
        const int S = dim > 0 ? g.stride(axes[0], j) : 1;
        // Node keys over (cells + 1) per axis: every corner of every leaf inside the domain.
        const std::uint64_t nx = std::uint64_t(dom[0]) + 1, ny = std::uint64_t(dom[1]) + 1;
        std::vector<std::uint64_t> keys;
        keys.reserve(std::size_t(L.count()) << dim);
        for (std::int64_t t = 0; t < L.count(); ++t) {
            if (!L.leaf[std::size_t(t)]) continue;
            const std::array<int, 3> c = L.cell(t);
            if (c[0] >= dom[0] || c[1] >= dom[1] || c[2] >= dom[2]) continue;
            for (int corner = 0; corner < (1 << dim); ++corner) {
                std::uint64_t p[3] = {std::uint64_t(c[0]), std::uint64_t(c[1]), std::uint64_t(c[2])};
                for (int q = 0; q < dim; ++q) p[axes[std::size_t(q)]] += (corner >> q) & 1;
                keys.push_back(p[0] + nx * (p[1] + ny * p[2]));
            }
        }
        tbb::parallel_sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        VdbGrid grid;
        const int n = J - j;
        grid.name = field.name + "_level_" + std::to_string(n);
        grid.voxelSize = h * S;
        grid.origin = field.origin;
        grid.coords.resize(keys.size());
        grid.values.resize(keys.size());
        parallelFor(0, std::int64_t(keys.size()), [&](std::int64_t i) {
            const std::uint64_t k = keys[std::size_t(i)];
            const std::array<int, 3> v{int(k % nx), int(k / nx % ny), int(k / nx / ny)};
            grid.coords[std::size_t(i)] = v;
            grid.values[std::size_t(i)] = float(dg.node(v[0] * S, v[1] * S, v[2] * S));
        }, 4096);
        grid.intMeta = {{"MultiResGrid_Level", n}, {"MultiResGrid_Levels", J - R + 1}, {"wavamr_tree_level", j}};
        grid.stringMeta = {{"wavamr_embedding", detail::embeddingNote(g, R)}, {"wavamr_values", "field at the corners of this level's leaf cells"}};
        out.push_back(std::move(grid));
        report(40 + 60.0 * double(j - R + 1) / double(J - R + 1));
    }
    return out;
}

VdbGrid vdbResampledGrid(const WaveletField& field, const VdbExportOptions& options, double* thresholdOut, std::array<int, 3>* latticeOut) {
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    checkCubic(field);
    const int N = options.resolution;
    if (N < 2 || N > 4096) throw InputError("OpenVDB: --vdb-resolution " + std::to_string(N) + " is not in 2..4096");
    // Fine step from the longest axis; bounded axes are sampled end to end,
    // periodic ones over one period.
    double longest = 0, step = 1;
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1) continue;
        const double extent = ax.periodic ? ax.size : ax.size - 1;
        if (extent > longest) {
            longest = extent;
            step = ax.periodic ? extent / N : extent / (N - 1);
        }
    }
    std::array<int, 3> n{1, 1, 1};
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1) continue;
        n[std::size_t(a)] = ax.periodic ? int(std::ceil(ax.size / step - 1e-9)) : int(std::floor((ax.size - 1) / step + 1e-9)) + 1;
    }
    const double rel = options.activeThreshold >= 0 ? options.activeThreshold : field.eps > 0 ? field.eps : 1e-3;
    const double cut = rel * field.normValue;
    const detail::DecodedGrid dg(field);
    report(40);
    auto pos = [&](int a, int i) {  // round-off must not step past a bounded axis' last sample
        const AxisLayout& ax = g.axis(a);
        return ax.periodic ? i * step : std::min(i * step, double(ax.size - 1));
    };
    // One slab per z: active voxels in z, y, x order, concatenated in z order.
    std::vector<std::vector<std::array<int, 3>>> coords(static_cast<std::size_t>(n[2]));
    std::vector<std::vector<float>> values(static_cast<std::size_t>(n[2]));
    parallelFor(0, n[2], [&](std::int64_t k) {
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double v = dg.at(pos(0, i), pos(1, j), pos(2, int(k)));
                if (std::abs(v) > cut) {
                    coords[std::size_t(k)].push_back({i, j, int(k)});
                    values[std::size_t(k)].push_back(float(v));
                }
            }
    });
    VdbGrid grid;
    grid.name = field.name;
    grid.voxelSize = step * field.spacing[std::size_t(detail::usedAxes(g)[0])];
    grid.origin = field.origin;
    for (int k = 0; k < n[2]; ++k) {
        grid.coords.insert(grid.coords.end(), coords[std::size_t(k)].begin(), coords[std::size_t(k)].end());
        grid.values.insert(grid.values.end(), values[std::size_t(k)].begin(), values[std::size_t(k)].end());
    }
    grid.stringMeta = {{"wavamr_active_rule", "|u| > " + detail::number(rel) + " * " + normName(field.norm) + " norm " + detail::number(field.normValue)},
                       {"wavamr_lattice", detail::triple(n, "x")}};
    if (thresholdOut) *thresholdOut = rel;
    if (latticeOut) *latticeOut = n;
    report(100);
    return grid;
}

VdbExportFigures exportVdb(const WaveletField& field, const AmrTree& tree, const std::string& path, const VdbExportOptions& options) {
    checkOutputPath(path);
    VdbExportFigures fig;
    std::vector<VdbGrid> grids;
    try {
        if (options.mode == VdbMode::Single) grids.push_back(vdbResampledGrid(field, options, &fig.activeThreshold, &fig.lattice));
        else grids = vdbLevelGrids(field, tree, options);
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    for (const VdbGrid& gr : grids) {
        VdbGridFigures gf;
        gf.name = gr.name;
        for (const auto& m : gr.intMeta)
            if (m.first == "wavamr_tree_level") gf.treeLevel = int(m.second);
        gf.voxelSize = gr.voxelSize;
        gf.activeVoxels = std::int64_t(gr.coords.size());
        fig.grids.push_back(gf);
    }
    VdbOptions vo;
    vo.blosc = options.blosc;
    writeVdb(path, grids, vo);
    fig.bytes = fileBytes(path);
    return fig;
}

}  // namespace wavamr
