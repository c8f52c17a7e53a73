// OpenVDB level grids straight from WABBIT blocks (wabbit_export.h). The
// voxels of tree level t are the nodes of the blocks of that level; a node's
// value is the owning block's (wabbit_source.h), the value wabbitField keeps
// there. Each block is one part of its level's grid (vdb.h, VdbGridSource).
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "export_util.h"
#include "wabbit_source.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/wabbit_export.h"

namespace wavamr {

namespace {

using detail::BlockSource;
using detail::NodeRef;

struct VdbPlan {
    GridHierarchy grid;
    double h = 1;  ///< world spacing of the fine grid
    int R = 0;
    std::vector<std::vector<int>> blocks;  ///< per tree level R..J: its blocks
};

std::string makeVdbPlan(const WabbitData& d, VdbPlan& plan) {
    if (d.pruned) return "the blocks do not cover the domain (a pruned tree)";
    if (d.values.empty()) return "no field in the file";
    plan.grid = wabbitGrid(d);
    const GridHierarchy& g = plan.grid;
    std::array<double, 3> spacing{1, 1, 1};
    for (int a = 0; a < d.dim; ++a) spacing[std::size_t(a)] = d.domain[std::size_t(a)] / d.fineCells[std::size_t(a)];
    if (!cubicCells(g, spacing)) return "the cells are not cubes: VDB voxels are";
    if (detail::usedAxes(g) != std::array<int, 3>{0, 1, 2}) return "unused axes before used ones";
    plan.h = spacing[0];
    plan.R = isotropicLevel(g);
    const int J = g.maxLevel();
    plan.blocks.assign(std::size_t(J - plan.R + 1), {});
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
        const int t = J - (d.maxLevel - d.blocks[b].level);
        if (t < plan.R) return "blocks of tree level " + std::to_string(t) + ", coarser than the root level " + std::to_string(plan.R);
        plan.blocks[std::size_t(t - plan.R)].push_back(int(b));
    }
    return "";
}

VdbPlan requireVdbPlan(const WabbitData& d, const std::string& path) {
    VdbPlan plan;
    const std::string why = makeVdbPlan(d, plan);
    if (!why.empty()) throw InputError(fileMessage(path, "OpenVDB straight from the blocks: " + why));
    return plan;
}

/// Appends block @p b's nodes as voxels of its level (voxel = fine index / stride).
void blockVoxels(const WabbitData& d, const GridHierarchy& g, const BlockSource& src, int component, int b, int S,
                 std::vector<std::array<int, 3>>& coords, std::vector<float>& values) {
    const WabbitBlock& blk = d.blocks[std::size_t(b)];
    const int D = d.dim, s = blk.stride;
    const int n[3] = {d.bs[0] + 1, D > 1 ? d.bs[1] + 1 : 1, D > 2 ? d.bs[2] + 1 : 1};
    const std::vector<double>& data = d.values[std::size_t(component)];
    const std::int64_t base = std::int64_t(b) * d.nodesPerBlock();
    for (int z = 0; z < n[2]; ++z)
        for (int y = 0; y < n[1]; ++y)
            for (int x = 0; x < n[0]; ++x) {
                const int l[3] = {x, y, z};
                bool interior = true;
                for (int a = 0; a < D; ++a) interior &= l[a] > 0 && l[a] < n[a] - 1;
                std::array<int, 3> p = {blk.lower[0] + x * s, blk.lower[1] + y * s, blk.lower[2] + z * s};
                coords.push_back({p[0] / S, p[1] / S, p[2] / S});
                double v;
                if (interior) {
                    v = data[std::size_t(base + x + std::int64_t(n[0]) * (y + std::int64_t(n[1]) * z))];
                } else {
                    for (int a = 0; a < D; ++a)
                        if (g.axis(a).periodic) p[std::size_t(a)] %= g.axis(a).paddedSize;
                    const NodeRef r = src.owner(p);
                    if (r.block < 0) throw RuntimeError(fileMessage(d.path, "internal error: a block node has no owner"));
                    v = src.nodeValue(r);
                }
                values.push_back(float(v));
            }
}

/// The grids as sources: one part per block of the level.
std::vector<VdbGridSource> levelSources(const WabbitData& d, const VdbPlan& plan, const BlockSource& src, int component) {
    const GridHierarchy& g = plan.grid;
    const int J = g.maxLevel(), R = plan.R;
    std::vector<VdbGridSource> out;
    for (int t = R; t <= J; ++t) {
        VdbGridSource s;
        const int n = J - t, S = g.stride(0, t);
        s.name = d.fieldNames[std::size_t(component)] + "_level_" + std::to_string(n);
        s.voxelSize = plan.h * S;
        s.intMeta = {{"MultiResGrid_Level", n}, {"MultiResGrid_Levels", J - R + 1}, {"wavamr_tree_level", t}};
        s.stringMeta = {{"wavamr_embedding", detail::embeddingNote(g, R)}, {"wavamr_values", "field at the corners of this level's leaf cells"}};
        const std::vector<int>& blocks = plan.blocks[std::size_t(t - R)];
        s.parts = std::int64_t(blocks.size());
        s.voxels = [&d, &g, &src, &blocks, component, S](std::int64_t part, std::vector<std::array<int, 3>>& c, std::vector<float>& v) {
            blockVoxels(d, g, src, component, blocks[std::size_t(part)], S, c, v);
        };
        out.push_back(std::move(s));
    }
    return out;
}

}  // namespace

std::string wabbitVdbUnsupported(const WabbitData& d) {
    VdbPlan plan;
    return makeVdbPlan(d, plan);
}

std::int64_t wabbitVdbWorkBytes(const WabbitData& d) {
    const VdbPlan plan = requireVdbPlan(d, d.path);
    const GridHierarchy& g = plan.grid;
    const int D = d.dim;
    // OpenVDB nodes the blocks' voxels fall in: leaves of 8^3 voxels, lower
    // nodes of 128^3, upper nodes of 4096^3, per level.
    std::int64_t tree = 0;
    for (std::size_t L = 0; L < plan.blocks.size(); ++L) {
        const int S = g.stride(0, plan.R + int(L));
        std::int64_t counts[3] = {0, 0, 0};
        const int shifts[3] = {3, 7, 12};
        for (int q = 0; q < 3; ++q) {
            std::unordered_set<std::uint64_t> keys;
            for (const int b : plan.blocks[L]) {
                const WabbitBlock& blk = d.blocks[std::size_t(b)];
                int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
                for (int a = 0; a < D; ++a) {
                    lo[a] = (blk.lower[std::size_t(a)] / S) >> shifts[q];
                    hi[a] = ((blk.lower[std::size_t(a)] + d.bs[std::size_t(a)] * blk.stride) / S) >> shifts[q];
                }
                for (int z = lo[2]; z <= hi[2]; ++z)
                    for (int y = lo[1]; y <= hi[1]; ++y)
                        for (int x = lo[0]; x <= hi[0]; ++x)
                            keys.insert((std::uint64_t(std::uint32_t(x)) << 42) ^ (std::uint64_t(std::uint32_t(y)) << 21) ^ std::uint64_t(std::uint32_t(z)));
            }
            counts[q] = std::int64_t(keys.size());
        }
        tree += vdbTreeBytes(counts[0], counts[1], counts[2]);
    }
    std::int64_t widest = 0;
    for (const auto& L : plan.blocks) widest = std::max(widest, std::int64_t(L.size()));
    // Coordinates and values of a batch of blocks (at most 256, at most a level's), with vector slack.
    const std::int64_t batch = std::min<std::int64_t>(256, widest) * d.nodesPerBlock() * 16 * 2;
    return 24 * std::int64_t(d.blocks.size()) + tree + batch;
}

std::vector<VdbGrid> wabbitVdbLevelGrids(const WabbitData& d, int component) {
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    const VdbPlan plan = requireVdbPlan(d, d.path);
    const BlockSource src(d, plan.grid, component);
    std::vector<VdbGrid> grids;
    for (const VdbGridSource& s : levelSources(d, plan, src, component)) {
        VdbGrid g;
        g.name = s.name;
        g.voxelSize = s.voxelSize;
        g.origin = s.origin;
        g.intMeta = s.intMeta;
        g.stringMeta = s.stringMeta;
        std::vector<std::array<int, 3>> c;
        std::vector<float> v;
        for (std::int64_t p = 0; p < s.parts; ++p) s.voxels(p, c, v);
        std::vector<std::size_t> order(c.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        auto key = [&](std::size_t i) { return std::make_tuple(c[i][2], c[i][1], c[i][0]); };
        std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
        for (std::size_t k = 0; k < order.size(); ++k) {
            if (k > 0 && key(order[k]) == key(order[k - 1])) continue;
            g.coords.push_back(c[order[k]]);
            g.values.push_back(v[order[k]]);
        }
        grids.push_back(std::move(g));
    }
    return grids;
}

VdbExportFigures exportWabbitVdb(const WabbitData& d, const std::string& path, const VdbExportOptions& options, int component) {
    checkOutputPath(path);
    if (options.mode != VdbMode::Levels) throw InputError(fileMessage(path, "OpenVDB straight from the blocks writes the level grids only"));
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    const detail::Reporter report(options.progress);
    report(0);
    const VdbPlan plan = requireVdbPlan(d, path);
    const BlockSource src(d, plan.grid, component);
    const std::vector<VdbGridSource> sources = levelSources(d, plan, src, component);
    VdbOptions vo;
    vo.blosc = options.blosc;
    vo.progress = options.progress;  // 100 before the file takes its name
    const std::vector<std::int64_t> active = writeVdb(path, sources, vo);
    VdbExportFigures fig;
    for (std::size_t i = 0; i < sources.size(); ++i)
        fig.grids.push_back({sources[i].name, plan.R + int(i), sources[i].voxelSize, active[i]});
    fig.bytes = fileBytes(path);
    return fig;
}

}  // namespace wavamr
