// OpenVDB export: level grids from the tree, or one resampled grid; the
// format-level writer (vdb_writer.cpp) does the OpenVDB part.
#include "wavamr/io/vdb_export.h"

#include <algorithm>
#include <cmath>
#include <tbb/parallel_sort.h>

#include "decoded_grid.h"
#include "export_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/atomic_file.h"

namespace wavamr {

namespace {

void checkCubic(const WaveletField& field) {
    if (!cubicCells(field.grid, field.spacing))
        throw InputError("OpenVDB: the cells are not cubes (spacing " + detail::triple(field.spacing, " x ") +
                         "): VDB voxels are cubes; use the .vtu, .htg or .npy outputs instead");
}

}  // namespace

namespace {

/// The level grids with their voxels and metadata but no values yet, and the
/// tree's levels they came from.
struct VdbLevelPlan {
    TreeLevels levels;
    std::vector<VdbGrid> grids;
    std::vector<int> stride;          ///< per grid: fine points per voxel step
    std::int64_t keyBytes = 0;        ///< peak of the corner keys of one level
};

VdbLevelPlan planLevelGrids(const WaveletField& field, const AmrTree& tree, const detail::Reporter& report) {
    const GridHierarchy& g = field.grid;
    detail::checkExportable(field, tree, "OpenVDB");
    checkCubic(field);
    const int R = isotropicLevel(g), J = g.maxLevel();
    VdbLevelPlan plan;
    plan.levels = treeLevels(tree, R, "OpenVDB");
    report(10);
    const std::array<int, 3> axes = detail::usedAxes(g);
    const int dim = g.dimension();
    const double h = field.spacing[std::size_t(axes[0])];
    for (int j = R; j <= J; ++j) {
        const LevelCells& L = plan.levels.at(j);
        const std::array<int, 3> dom = croppedCellDims(g, R, j);
        const int S = dim > 0 ? g.stride(axes[0], j) : 1;
        // Node keys over (cells + 1) per axis: every corner of every leaf inside the domain.
        const std::uint64_t nx = std::uint64_t(dom[0]) + 1, ny = std::uint64_t(dom[1]) + 1;
        std::vector<std::uint64_t> keys;
        keys.reserve(std::size_t(L.count()) << dim);
        plan.keyBytes = std::max(plan.keyBytes, std::int64_t(8 * keys.capacity()));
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
        parallelFor(0, std::int64_t(keys.size()), [&](std::int64_t i) {
            const std::uint64_t k = keys[std::size_t(i)];
            grid.coords[std::size_t(i)] = {int(k % nx), int(k / nx % ny), int(k / nx / ny)};
        }, 4096);
        grid.intMeta = {{"MultiResGrid_Level", n}, {"MultiResGrid_Levels", J - R + 1}, {"wavamr_tree_level", j}};
        grid.stringMeta = {{"wavamr_embedding", detail::embeddingNote(g, R)}, {"wavamr_values", "field at the corners of this level's leaf cells"}};
        plan.grids.push_back(std::move(grid));
        plan.stride.push_back(S);
    }
    return plan;
}

/// Calls f(grid, voxel) for the voxels of @p grids numbered [0, total) across them.
struct VoxelIndex {
    std::vector<std::int64_t> start{0};
    explicit VoxelIndex(const std::vector<VdbGrid>& grids) {
        for (const VdbGrid& gr : grids) start.push_back(start.back() + std::int64_t(gr.coords.size()));
    }
    std::int64_t total() const { return start.back(); }
    std::pair<std::size_t, std::size_t> at(std::int64_t n) const {
        const std::size_t g = std::size_t(std::upper_bound(start.begin(), start.end(), n) - start.begin()) - 1;
        return {g, std::size_t(n - start[g])};
    }
};

std::vector<std::uint64_t> levelGridPoints(const WaveletField& field, const VdbLevelPlan& plan, std::int64_t* peak) {
    const detail::FieldSamples probe(field);
    const VoxelIndex index(plan.grids);
    return detail::collectPoints(index.total(), 4096, [&](std::int64_t n, std::vector<std::uint64_t>& pts) {
        const auto [gi, i] = index.at(n);
        const std::array<int, 3>& v = plan.grids[gi].coords[i];
        const int S = plan.stride[gi];
        probe.needNode(v[0] * S, v[1] * S, v[2] * S, pts);
    }, peak);
}

std::int64_t levelBytes(const TreeLevels& levels) {
    std::int64_t bytes = 0, widest = 0;
    for (const LevelCells& L : levels.levels) {
        bytes += 9 * L.count();  // key + leaf flag
        widest = std::max(widest, L.count());
    }
    return bytes + 16 * widest;  // treeLevels' leaves and split lists of one level while it builds
}

std::int64_t gridBytes(const std::vector<VdbGrid>& grids) {
    std::int64_t bytes = 0;
    for (const VdbGrid& gr : grids) bytes += std::int64_t(gr.coords.size() * sizeof(gr.coords[0]) + gr.values.size() * sizeof(float));
    return bytes;
}

}  // namespace

std::vector<VdbGrid> vdbLevelGrids(const WaveletField& field, const AmrTree& tree, const VdbExportOptions& options) {
    const detail::Reporter report(options.progress);
    report(0);
    VdbLevelPlan plan = planLevelGrids(field, tree, report);
    detail::FieldSamples samples(field);
    samples.evaluate(levelGridPoints(field, plan, nullptr));
    report(40);
    for (std::size_t gi = 0; gi < plan.grids.size(); ++gi) {
        VdbGrid& grid = plan.grids[gi];
        const int S = plan.stride[gi];
        grid.values.resize(grid.coords.size());
        parallelFor(0, std::int64_t(grid.coords.size()), [&](std::int64_t i) {
            const std::array<int, 3>& v = grid.coords[std::size_t(i)];
            grid.values[std::size_t(i)] = float(samples.node(v[0] * S, v[1] * S, v[2] * S));
        }, 4096);
        report(40 + 60.0 * double(gi + 1) / double(plan.grids.size()));
    }
    return std::move(plan.grids);
}

namespace {

/// The resampling lattice: samples per axis and the fine step between them,
/// from the longest axis; bounded axes are sampled end to end, periodic ones
/// over one period.
std::array<int, 3> resampleLattice(const GridHierarchy& g, int N, double& step) {
    if (N < 2 || N > 4096) throw InputError("OpenVDB: --vdb-resolution " + std::to_string(N) + " is not in 2..4096");
    double longest = 0;
    step = 1;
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
    return n;
}

/// Slabs of the resampling lattice evaluated together: about 2^22 listed
/// corner points per batch (32 MB of keys), at least one slab.
int resampleBatchSlabs(const GridHierarchy& g, const std::array<int, 3>& n) {
    constexpr std::int64_t kBatchPoints = std::int64_t(1) << 22;
    const std::int64_t perSlab = (std::int64_t(n[0]) * n[1]) << g.dimension();
    return int(std::max<std::int64_t>(1, std::min<std::int64_t>(n[2], kBatchPoints / std::max<std::int64_t>(1, perSlab))));
}

/// The corners the lattice samples of slabs [k0, k1) read.
template <class Pos>
std::vector<std::uint64_t> resamplePoints(const detail::FieldSamples& samples, const std::array<int, 3>& n, int k0, int k1, const Pos& pos,
                                          std::int64_t* peak) {
    return detail::collectPoints(std::int64_t(k1 - k0) * n[1], 16, [&](std::int64_t r, std::vector<std::uint64_t>& pts) {
        const int j = int(r % n[1]), k = k0 + int(r / n[1]);
        for (int i = 0; i < n[0]; ++i) samples.needAt(pos(0, i), pos(1, j), pos(2, k), pts);
    }, peak);
}

}  // namespace

VdbGrid vdbResampledGrid(const WaveletField& field, const VdbExportOptions& options, double* thresholdOut, std::array<int, 3>* latticeOut) {
    const GridHierarchy& g = field.grid;
    const detail::Reporter report(options.progress);
    report(0);
    checkCubic(field);
    double step = 1;
    const std::array<int, 3> n = resampleLattice(g, options.resolution, step);
    const double rel = options.activeThreshold >= 0 ? options.activeThreshold : field.eps > 0 ? field.eps : 1e-3;
    const double cut = rel * field.normValue;
    auto pos = [&](int a, int i) {  // round-off must not step past a bounded axis' last sample
        const AxisLayout& ax = g.axis(a);
        return ax.periodic ? i * step : std::min(i * step, double(ax.size - 1));
    };
    // One slab per z: active voxels in z, y, x order, concatenated in z order.
    // The lattice is evaluated a batch of slabs at a time (one sparse inverse
    // each), so memory follows a batch and the active voxels.
    std::vector<std::vector<std::array<int, 3>>> coords(static_cast<std::size_t>(n[2]));
    std::vector<std::vector<float>> values(static_cast<std::size_t>(n[2]));
    detail::FieldSamples samples(field);
    const int batch = resampleBatchSlabs(g, n);
    for (int k0 = 0; k0 < n[2]; k0 += batch) {
        const int k1 = std::min(n[2], k0 + batch);
        samples.evaluate(resamplePoints(samples, n, k0, k1, pos, nullptr));
        parallelFor(k0, k1, [&](std::int64_t k) {
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i) {
                    const double v = samples.at(pos(0, i), pos(1, j), pos(2, int(k)));
                    if (std::abs(v) > cut) {
                        coords[std::size_t(k)].push_back({i, j, int(k)});
                        values[std::size_t(k)].push_back(float(v));
                    }
                }
        });
        report(40 + 50.0 * double(k1) / double(n[2]));
    }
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

std::int64_t vdbExportWorkBytes(const WaveletField& field, const AmrTree& tree, const VdbExportOptions& options) {
    const ProgressCallback none;
    const detail::Reporter quiet(none);
    if (options.mode == VdbMode::Levels) {
        VdbLevelPlan plan = planLevelGrids(field, tree, quiet);
        std::int64_t collect = 0;
        const std::vector<std::uint64_t> points = levelGridPoints(field, plan, &collect);
        for (VdbGrid& gr : plan.grids) gr.values.resize(gr.coords.size());
        const std::int64_t grids = gridBytes(plan.grids);
        const std::int64_t U = std::int64_t(points.size());
        const std::int64_t build = levelBytes(plan.levels) +
                                   std::max({plan.keyBytes + grids, grids + collect, grids + detail::FieldSamples::workBytes(field, points), grids + 16 * U});
        return std::max(build, grids + writeVdbWorkBytes(plan.grids));
    }
    // Single: a batch of slabs at a time, and at most every lattice sample active.
    const GridHierarchy& g = field.grid;
    double step = 1;
    const std::array<int, 3> n = resampleLattice(g, options.resolution, step);
    const std::int64_t samples = std::int64_t(n[0]) * n[1] * n[2];
    const std::int64_t batchPoints = (std::int64_t(n[0]) * n[1] * resampleBatchSlabs(g, n)) << g.dimension();
    // Listed corners (16 per point while collected), keys and values, valuesAt on them (estimated as 4 more per key).
    const std::int64_t batch = 16 * batchPoints + 16 * batchPoints + 32 * batchPoints;
    auto blocks = [&](int shift) {
        std::int64_t b = 1;
        for (int a = 0; a < 3; ++a) b *= (std::int64_t(n[std::size_t(a)]) + (1 << shift) - 1) >> shift;
        return b;
    };
    const std::int64_t voxels = 2 * 16 * samples;  // per-slab lists beside the joined grid, 12 + 4 bytes a voxel
    return std::max(voxels + batch, 16 * samples + vdbTreeBytes(blocks(3), blocks(7), blocks(12)));
}

VdbExportFigures exportVdb(const WaveletField& field, const AmrTree& tree, const std::string& path, const VdbExportOptions& options) {
    checkOutputPath(path);
    VdbExportFigures fig;
    std::vector<VdbGrid> grids;
    // The grids take 0..90 % of the progress, the write the rest.
    VdbExportOptions build = options;
    if (options.progress) build.progress = [&options](double p) { return options.progress(0.9 * p); };
    try {
        if (options.mode == VdbMode::Single) grids.push_back(vdbResampledGrid(field, build, &fig.activeThreshold, &fig.lattice));
        else grids = vdbLevelGrids(field, tree, build);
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
    vo.progress = options.progress;
    writeVdb(path, grids, vo);
    fig.bytes = fileBytes(path);
    return fig;
}

}  // namespace wavamr
