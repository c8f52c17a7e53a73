// Chombo straight from WABBIT blocks (wabbit_export.h).
//
// The general path builds the wavelet field of the blocks (every block node
// kept), completes nothing (the blocks' cells are the leaves), clusters the
// cells of each level into boxes and evaluates the field at the boxes' cell
// centres by the sparse inverse. Here the boxes are the blocks themselves and
// the tiles of each level that finer blocks refine, and each value is read or
// predicted from the blocks:
//   V(p)  at a block node: the owning block's value (wabbit_source.h);
//   P(p)  at a point between the nodes of the finest block around it (level l):
//         the inverse transform's tensor prediction from level l - 1, summed in
//         its order (predict), the stencil points' values found the same way;
//   trilinearAt at a cell centre of the finest level (decoded_grid.h).
// On a 2:1-graded tree without holes the field's inverse has no other kept
// point, so these are its values up to the round-off of prediction + detail.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <tuple>

#include <tbb/task_arena.h>

#include "decoded_grid.h"
#include "export_util.h"
#include "wabbit_source.h"
#include "xml_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/wabbit_export.h"
#include "wavamr/parallel.h"

namespace wavamr {

namespace {

using detail::AxisTerms;
using detail::BlockSource;
using detail::NodeRef;
using detail::predict;
using detail::stencilOf;

/// Block cells of halo beyond each face: the order-4 stencils of the block's own level.
constexpr int kHalo = 2;

struct LevelPlan {
    int treeLevel = 0;
    int stride = 1;          ///< fine cells a cell of the level spans
    IndexBox domain;              ///< the level's cells
    std::vector<IndexBox> boxes;  ///< cell indices of the level (x, y[, z]: WABBIT's axes are Chombo's)
    std::vector<int> block;  ///< per box: the block it is, or -1 for a refined tile
    int tileSide = 1;        ///< cells a side of the level's tiles (the block size; boxes start on multiples of it)
};

struct Plan {
    GridHierarchy grid;
    std::array<double, 3> spacing{1, 1, 1};
    int R = 0;
    std::vector<LevelPlan> levels;  ///< tree levels R .. J
};

std::string levelName(int t) { return "tree level " + std::to_string(t); }

/// The plan, or why there is none.
std::string makePlan(const WabbitData& d, Plan& plan) {
    if (d.pruned) return "the blocks do not cover the domain (a pruned tree): Chombo level 0 must";
    if (d.dim != 2 && d.dim != 3) return "a " + std::to_string(d.dim) + "-D file";
    if (d.values.empty()) return "no field in the file";
    for (int a = 0; a < d.dim; ++a)
        if (d.bs[std::size_t(a)] < 4 || d.bs[std::size_t(a)] % 2 != 0)
            return "block size " + std::to_string(d.bs[std::size_t(a)]) + " (the blocks are boxes only for even sizes of 4 cells or more)";
    plan.grid = wabbitGrid(d);
    const GridHierarchy& g = plan.grid;
    const int D = d.dim, J = g.maxLevel();
    for (int a = 0; a < D; ++a) plan.spacing[std::size_t(a)] = d.domain[std::size_t(a)] / d.fineCells[std::size_t(a)];
    if (!cubicCells(g, plan.spacing)) return "the cells are not cubes: a Chombo level has one dx";
    if (detail::usedAxes(g) != std::array<int, 3>{0, 1, 2}) return "unused axes before used ones";
    plan.R = isotropicLevel(g);
    const int R = plan.R;
    std::vector<std::vector<int>> byLevel(std::size_t(J + 1));
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
        const int t = J - (d.maxLevel - d.blocks[b].level);
        if (t < R) return "blocks of " + levelName(t) + ", coarser than Chombo's level 0 (" + levelName(R) + ")";
        byLevel[std::size_t(t)].push_back(int(b));
    }

    // 2:1 grading: every block-sized region next to a block (it lies in the
    // region's blocks whole or not at all, all being aligned tiles) is covered
    // by blocks at most one level coarser. Then no stencil point of a block
    // node is outside every block's nodes, and the field keeps nothing else.
    const BlockSource src(d, g, 0);
    std::string jump;
    for (std::size_t b = 0; b < d.blocks.size() && jump.empty(); ++b) {
        const WabbitBlock& blk = d.blocks[b];
        const int reach[3] = {1, D > 1 ? 1 : 0, D > 2 ? 1 : 0};
        for (int oz = -reach[2]; oz <= reach[2] && jump.empty(); ++oz)
            for (int oy = -reach[1]; oy <= reach[1] && jump.empty(); ++oy)
                for (int ox = -reach[0]; ox <= reach[0] && jump.empty(); ++ox) {
                    if (ox == 0 && oy == 0 && oz == 0) continue;
                    const int o[3] = {ox, oy, oz};
                    std::array<int, 3> p{0, 0, 0};
                    bool inside = true;
                    for (int a = 0; a < D; ++a) {
                        const int w = d.bs[std::size_t(a)] * blk.stride;
                        int c = blk.lower[std::size_t(a)] + o[a] * w + w / 2;
                        const int n = d.fineCells[std::size_t(a)];
                        if (d.periodic[std::size_t(a)]) c = ((c % n) + n) % n;
                        else if (c < 0 || c > n) inside = false;
                        p[std::size_t(a)] = c;
                    }
                    if (!inside) continue;
                    const int c = src.covering(p);
                    if (c < 0) jump = "a hole next to block " + std::to_string(b);
                    else if (d.blocks[std::size_t(c)].level < blk.level - 1)
                        jump = "block " + std::to_string(b) + " (level " + std::to_string(blk.level) + ") touches block " + std::to_string(c) +
                               " of level " + std::to_string(d.blocks[std::size_t(c)].level) + ": the tree is not 2:1 graded";
                }
    }
    if (!jump.empty()) return jump;

    // Levels from the finest down: the blocks of the level, then the tiles
    // (Bs cells a side, cut at the domain) that the next finer level refines.
    std::vector<LevelPlan> down;
    for (int t = J; t >= R; --t) {
        LevelPlan L;
        L.treeLevel = t;
        L.stride = g.stride(0, t);
        L.tileSide = d.bs[0];
        const std::array<int, 3> cells = croppedCellDims(g, R, t);
        for (int a = 0; a < 3; ++a) L.domain.lo[std::size_t(a)] = 0, L.domain.hi[std::size_t(a)] = a < D ? cells[std::size_t(a)] - 1 : 0;
        struct Item {
            IndexBox box;
            int block;
        };
        std::vector<Item> items;
        for (const int b : byLevel[std::size_t(t)]) {
            const WabbitBlock& blk = d.blocks[std::size_t(b)];
            IndexBox box;
            for (int a = 0; a < 3; ++a) {
                const int s = a < D ? g.stride(a, t) : 1;
                if (a < D && blk.lower[std::size_t(a)] % s != 0) return "block " + std::to_string(b) + " is not on the cells of its level";
                box.lo[std::size_t(a)] = a < D ? blk.lower[std::size_t(a)] / s : 0;
                box.hi[std::size_t(a)] = a < D ? box.lo[std::size_t(a)] + d.bs[std::size_t(a)] - 1 : 0;
            }
            items.push_back({box, b});
        }
        if (!down.empty()) {
            std::map<std::array<int, 3>, std::int64_t> tiles;  // (z, y, x) tile -> cells refined
            for (const IndexBox& f : down.back().boxes) {
                IndexBox c = f;
                std::array<int, 3> key{0, 0, 0};
                for (int a = 0; a < D; ++a) {
                    const std::size_t A = std::size_t(a);
                    if (f.lo[A] % 2 != 0 || (f.hi[A] + 1) % 2 != 0) return levelName(t + 1) + " has a box of odd cells";
                    c.lo[A] = f.lo[A] / 2;
                    c.hi[A] = (f.hi[A] + 1) / 2 - 1;
                    key[std::size_t(2 - a)] = c.lo[A] / d.bs[A];
                    if (c.hi[A] / d.bs[A] != c.lo[A] / d.bs[A]) return levelName(t + 1) + " has a box across block tiles";
                }
                tiles[key] += c.cells();
            }
            for (const auto& [key, n] : tiles) {
                IndexBox tile;
                for (int a = 0; a < 3; ++a) {
                    const std::size_t A = std::size_t(a);
                    tile.lo[A] = a < D ? key[std::size_t(2 - a)] * d.bs[A] : 0;
                    tile.hi[A] = a < D ? std::min(tile.lo[A] + d.bs[A], cells[A]) - 1 : 0;
                }
                if (n != tile.cells()) return levelName(t) + " is refined in part of a block tile (not a WABBIT octree)";
                items.push_back({tile, -1});
            }
        }
        std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
            return std::make_tuple(x.box.lo[2], x.box.lo[1], x.box.lo[0]) < std::make_tuple(y.box.lo[2], y.box.lo[1], y.box.lo[0]);
        });
        for (const Item& it : items) {
            L.boxes.push_back(it.box);
            L.block.push_back(it.block);
        }
        down.push_back(std::move(L));
    }
    std::int64_t rootCells = 0;
    for (const IndexBox& b : down.back().boxes) rootCells += b.cells();
    if (rootCells != down.back().domain.cells()) return "the blocks do not cover Chombo's level 0";
    plan.levels.assign(down.rbegin(), down.rend());
    return "";
}

/// The values of the boxes.
class BoxValues {
public:
    BoxValues(const WabbitData& d, const Plan& plan, int component, bool nodeCentred)
        : d_(d), g_(plan.grid), plan_(plan), src_(d, plan.grid, component), node_(nodeCentred), component_(component) {}
    /// Over the blocks' places in @p d with the values of some (BlockSource's
    /// slot and record: a share of the blocks, or the dry run that lists them).
    BoxValues(const WabbitData& d, const Plan& plan, bool nodeCentred, const std::vector<double>& values, const std::vector<int>* slot,
              std::atomic<std::uint8_t>* record)
        : d_(d), g_(plan.grid), plan_(plan), src_(d, plan.grid, values, slot, record), node_(nodeCentred), component_(0) {}

    /// Values of box @p n of level @p b, Fortran order (x fastest), to @p out.
    void fill(std::size_t b, std::size_t n, double* out) const {
        const LevelPlan& L = plan_.levels[b];
        const IndexBox& box = L.boxes[n];
        const int D = d_.dim, S = L.stride, extra = node_ ? 1 : 0;
        const int hi[3] = {box.hi[0] + extra, D > 1 ? box.hi[1] + extra : 0, D > 2 ? box.hi[2] + extra : 0};
        const int blockId = L.block[n];
        if (blockId < 0) {
            // A refined tile: its nodes and cell centres are nodes of finer blocks.
            const int half = node_ ? 0 : S / 2;
            for (int k = box.lo[2]; k <= hi[2]; ++k)
                for (int j = box.lo[1]; j <= hi[1]; ++j)
                    for (int i = box.lo[0]; i <= hi[0]; ++i) {
                        const std::array<int, 3> p = {i * S + half, D > 1 ? j * S + half : 0, D > 2 ? k * S + half : 0};
                        if (!value(p, *out++, 0)) missing(p);
                    }
            return;
        }
        // A block: its nodes with a halo where the prediction reaches.
        const WabbitBlock& blk = d_.blocks[std::size_t(blockId)];
        const bool predicted = !node_ && L.treeLevel < g_.maxLevel();
        int nn[3], h[3], e[3];
        for (int a = 0; a < 3; ++a) {
            nn[a] = a < D ? d_.bs[std::size_t(a)] + 1 : 1;
            h[a] = a < D && predicted ? kHalo : 0;
            e[a] = nn[a] + 2 * h[a];
        }
        const int s = blk.stride;
        const double nan = std::nan("");
        std::vector<double> A(std::size_t(e[0]) * e[1] * e[2], nan);
        for (int z = 0; z < e[2]; ++z)
            for (int y = 0; y < e[1]; ++y)
                for (int x = 0; x < e[0]; ++x) {
                    const int l[3] = {x - h[0], y - h[1], z - h[2]};
                    bool interior = true;
                    for (int a = 0; a < D; ++a) interior &= l[a] > 0 && l[a] < nn[a] - 1;
                    double& v = A[std::size_t(x + std::int64_t(e[0]) * (y + std::int64_t(e[1]) * z))];
                    if (interior) {  // no other block has an interior node
                        v = src_.nodeValue({blockId, l[0] + std::int64_t(nn[0]) * (l[1] + std::int64_t(nn[1]) * l[2])});
                        continue;
                    }
                    const std::array<int, 3> p = {blk.lower[0] + l[0] * s, blk.lower[1] + l[1] * s, blk.lower[2] + l[2] * s};
                    double w;
                    if (value(p, w, 0)) v = w;
                }
        auto at = [&](int x, int y, int z) { return A[std::size_t((x + h[0]) + std::int64_t(e[0]) * ((y + h[1]) + std::int64_t(e[1]) * (z + h[2])))]; };
        auto local = [&](int x, int y, int z, double& v) {
            const int c[3] = {x, y, z};
            std::int64_t idx = 0, mul = 1;
            for (int a = 0; a < 3; ++a) {
                const int q = detail::haloIndex(g_, D, blk, a, nn[a], h[a], e[a], c[a]);
                if (q < 0) return false;
                idx += q * mul;
                mul *= e[a];
            }
            v = A[std::size_t(idx)];
            return !std::isnan(v);
        };
        const int nc[3] = {d_.bs[0] + extra, D > 1 ? d_.bs[1] + extra : 1, D > 2 ? d_.bs[2] + extra : 1};
        auto centre = [&](int i, int j, int k) {
            return std::array<int, 3>{blk.lower[0] + i * s + s / 2, D > 1 ? blk.lower[1] + j * s + s / 2 : 0, D > 2 ? blk.lower[2] + k * s + s / 2 : 0};
        };
        auto global = [&](int i, int j, int k, double& v) {
            const std::array<int, 3> p = centre(i, j, k);
            AxisTerms t[3];
            stencilOf(g_, L.treeLevel + 1, p, t);
            if (!predict(t, local, v) && !predict(t, [&](int x, int y, int z, double& w) { return value({x, y, z}, w, 1); }, v)) missing(p);
        };
        if (predicted) {
            // The tensor prediction of every centre, axis by axis: the sums
            // predict() forms (sx over x for each (y, z), then sy, then sz, each
            // from 0 in stencil order) are formed once and shared between the
            // centres that use them, so the doubles are predict()'s own.
            struct Axis1 {
                int len = 1;
                int idx[6] = {0, 0, 0, 0, 0, 0};  // A index along the axis
                const double* w = &detail::kOne;
                bool ok = true;  // every stencil point inside A
            };
            std::vector<Axis1> ax[3];
            for (int a = 0; a < 3; ++a) {
                ax[a].resize(std::size_t(nc[a]));
                if (a >= D) continue;
                for (int i = 0; i < nc[a]; ++i) {
                    std::array<int, 3> p = centre(0, 0, 0);
                    p[std::size_t(a)] = blk.lower[std::size_t(a)] + i * s + s / 2;
                    AxisTerms t[3];
                    stencilOf(g_, L.treeLevel + 1, p, t);
                    Axis1& x = ax[a][std::size_t(i)];
                    x.len = t[a].len;
                    x.w = t[a].w;
                    for (int q = 0; q < x.len; ++q) {
                        const int c = detail::haloIndex(g_, D, blk, a, nn[a], h[a], e[a], t[a].coord[q]);
                        x.ok &= c >= 0;
                        x.idx[q] = x.ok ? c : 0;
                    }
                }
            }
            const std::int64_t e0 = e[0], e1 = e[1];
            std::vector<double> X(std::size_t(nc[0]) * e[1] * e[2]), Y(std::size_t(nc[0]) * nc[1] * e[2]);
            for (int z = 0; z < e[2]; ++z)
                for (int y = 0; y < e[1]; ++y)
                    for (int i = 0; i < nc[0]; ++i) {
                        const Axis1& x = ax[0][std::size_t(i)];
                        double sx = 0.0;
                        for (int q = 0; q < x.len; ++q) sx += x.w[q] * A[std::size_t(x.idx[q] + e0 * (y + e1 * z))];
                        X[std::size_t(i + nc[0] * (y + e1 * z))] = sx;
                    }
            for (int z = 0; z < e[2]; ++z)
                for (int j = 0; j < nc[1]; ++j) {
                    const Axis1& yq = ax[1][std::size_t(j)];
                    for (int i = 0; i < nc[0]; ++i) {
                        double sy = 0.0;
                        for (int q = 0; q < yq.len; ++q) sy += yq.w[q] * X[std::size_t(i + nc[0] * (yq.idx[q] + e1 * z))];
                        Y[std::size_t(i + nc[0] * (j + std::int64_t(nc[1]) * z))] = sy;
                    }
                }
            for (int k = 0; k < nc[2]; ++k) {
                const Axis1& zq = ax[2][std::size_t(k)];
                for (int j = 0; j < nc[1]; ++j)
                    for (int i = 0; i < nc[0]; ++i) {
                        double& v = *out++;
                        if (!(ax[0][std::size_t(i)].ok && ax[1][std::size_t(j)].ok && zq.ok)) {
                            global(i, j, k, v);
                            continue;
                        }
                        double sz = 0.0;
                        for (int q = 0; q < zq.len; ++q) sz += zq.w[q] * Y[std::size_t(i + nc[0] * (j + std::int64_t(nc[1]) * zq.idx[q]))];
                        if (std::isnan(sz)) global(i, j, k, sz);  // a stencil point no block has as a node
                        v = sz;
                    }
            }
            return;
        }
        for (int k = 0; k < nc[2]; ++k)
            for (int j = 0; j < nc[1]; ++j)
                for (int i = 0; i < nc[0]; ++i) {
                    double& v = *out++;
                    if (node_) {
                        v = at(i, j, k);
                        if (std::isnan(v)) missing({blk.lower[0] + i * s, blk.lower[1] + j * s, blk.lower[2] + k * s});
                    } else {
                        // Finest level: the trilinear mean of the cell's corners.
                        const double c[3] = {blk.lower[0] + i + 0.5, D > 1 ? blk.lower[1] + j + 0.5 : 0.0, D > 2 ? blk.lower[2] + k + 0.5 : 0.0};
                        v = detail::trilinearAt(g_, c[0], c[1], c[2], [&](int x, int y, int z) {
                            return at((x - blk.lower[0]) / s, D > 1 ? (y - blk.lower[1]) / s : 0, D > 2 ? (z - blk.lower[2]) / s : 0);
                        });
                    }
                }
    }

private:
    /// The field's value at fine point p: a node's own value, else the
    /// prediction from the level below (recursively). False outside the domain
    /// or where a stencil point has no value.
    bool value(std::array<int, 3> p, double& v, int depth) const {
        for (int a = 0; a < d_.dim; ++a) {
            const AxisLayout& ax = g_.axis(a);
            int& c = p[std::size_t(a)];
            if (ax.periodic) c = ((c % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
            else if (c < 0 || c >= ax.paddedSize) return false;
        }
        const NodeRef r = src_.owner(p);
        if (r.block >= 0) {
            v = src_.nodeValue(r);
            return true;
        }
        const int l = g_.pointLevel(p[0], p[1], p[2]);
        if (l == 0 || depth > 2 * g_.maxLevel() + 2) return false;
        AxisTerms t[3];
        stencilOf(g_, l, p, t);
        return predict(t, [&](int x, int y, int z, double& w) { return value({x, y, z}, w, depth + 1); }, v);
    }

    [[noreturn]] void missing(const std::array<int, 3>& p) const {
        throw RuntimeError(fileMessage(d_.path, "internal error: no value at fine point (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                                                    ", " + std::to_string(p[2]) + ") for the Chombo export"));
    }

    const WabbitData& d_;
    const GridHierarchy& g_;
    const Plan& plan_;
    const BlockSource src_;
    const bool node_;
    const int component_;
};

Plan requirePlan(const WabbitData& d, const std::string& path) {
    Plan plan;
    const std::string why = makePlan(d, plan);
    if (!why.empty()) throw InputError(fileMessage(path, "Chombo straight from the blocks: " + why));
    return plan;
}

}  // namespace

std::string wabbitChomboUnsupported(const WabbitData& d) {
    Plan plan;
    return makePlan(d, plan);
}

std::int64_t wabbitChomboWorkBytes(const WabbitData& d, const ChomboExportOptions& options) {
    const Plan plan = requirePlan(d, d.path);
    std::int64_t boxes = 0;
    for (const LevelPlan& L : plan.levels) boxes += std::int64_t(L.boxes.size());
    // The block hash (two slots a block, 12 bytes a slot), the boxes (a IndexBox and
    // a block id, twice: the plan and the file's levels), a block array with
    // its halo per thread, and the write batch.
    const std::int64_t perThread = 8 * std::int64_t(d.bs[0] + 1 + 2 * kHalo) * (d.bs[1] + 1 + 2 * kHalo) * (d.dim > 2 ? d.bs[2] + 1 + 2 * kHalo : 1);
    std::int64_t largest = 0;
    for (const LevelPlan& L : plan.levels) {
        std::int64_t v = 0;
        for (const IndexBox& b : L.boxes) v += chomboBoxValues(b, d.dim, options.nodeCentred);
        largest = std::max(largest, v);
    }
    return 24 * std::int64_t(d.blocks.size()) + boxes * (2 * std::int64_t(sizeof(IndexBox)) + 4) +
           perThread * std::int64_t(tbb::this_task_arena::max_concurrency()) + chomboStreamWorkBytes(std::int64_t(1) << 22, largest);
}

namespace {

/// The file without its data, the figures and the plan.
struct Prepared {
    Plan plan;
    ChomboFile file;
    ChomboExportFigures figures;
};

/// The largest |value| of component @p component's block nodes (the scale wabbitField gives).
double maxAbsValue(const WabbitData& d, int component) {
    const std::vector<double>& data = d.values[std::size_t(component)];
    const std::int64_t chunks = std::max<std::int64_t>(1, std::int64_t(data.size()) >> 20);
    std::vector<double> part(std::size_t(chunks), 0.0);
    parallelFor(0, chunks, [&](std::int64_t c) {
        const std::size_t step = data.size() / std::size_t(chunks);
        const std::size_t lo = std::size_t(c) * step, hi = c + 1 == chunks ? data.size() : lo + step;
        double m = 0;
        for (std::size_t i = lo; i < hi; ++i) m = std::max(m, std::abs(data[i]));
        part[std::size_t(c)] = m;
    });
    return *std::max_element(part.begin(), part.end());
}

/// The file without data for the blocks' places in @p d (values not read),
/// named @p fieldName, with @p normValue in its wavamr_norm note.
Prepared prepareLayout(const WabbitData& d, const std::string& path, const ChomboExportOptions& options, const std::string& fieldName,
                       double normValue) {
    Prepared out;
    out.plan = requirePlan(d, path);
    const Plan& plan = out.plan;
    const GridHierarchy& g = plan.grid;
    const int D = d.dim, R = plan.R;
    ChomboFile& cf = out.file;
    cf.spaceDim = D;
    cf.components = {fieldName};
    cf.nodeCentred = options.nodeCentred;
    cf.time = d.time;
    cf.iteration = d.iteration;
    for (int a = 0; a < D; ++a) cf.periodic[std::size_t(a)] = g.axis(a).periodic;
    ChomboExportFigures& fig = out.figures;
    fig.axes = {0, 1, 2};
    for (const LevelPlan& L : plan.levels) {
        ChomboLevel lv;
        lv.dx = plan.spacing[0] * L.stride;
        lv.probDomain = L.domain;
        lv.boxes = L.boxes;
        ChomboLevelFigures lf;
        lf.treeLevel = L.treeLevel;
        lf.dx = lv.dx;
        lf.boxes = L.boxes;
        for (const IndexBox& b : L.boxes) {
            lf.treeCells += b.cells();
            fig.values += chomboBoxValues(b, D, options.nodeCentred);
        }
        lf.boxCells = lf.treeCells;
        lf.efficiency = 1;
        fig.levels.push_back(std::move(lf));
        cf.levels.push_back(std::move(lv));
    }
    const std::array<int, 3> rootCells = croppedCellDims(g, R, R);
    for (int q = 0; q < 3; ++q) fig.domainCells[std::size_t(q)] = q < D ? rootCells[std::size_t(q)] : 1;
    const std::string embedding = detail::embeddingNote(g, R);
    fig.embedded = embedding != "none";

    cf.notes = {{"wavamr_axes", D == 3 ? "xyz" : "xy"},
                {"wavamr_origin", detail::triple(std::array<double, 3>{0, 0, 0}, " ")},
                {"wavamr_spacing", detail::triple(plan.spacing, " ")},
                {"wavamr_input_dims", detail::triple(g.dims(), " ")},
                {"wavamr_padded_dims", detail::triple(g.paddedDims(), " ")},
                {"wavamr_root_tree_level", std::to_string(R)},
                {"wavamr_embedding", embedding},
                {"wavamr_centering", options.nodeCentred ? "node" : "cell"},
                {"wavamr_eps", detail::number(0.0)},
                {"wavamr_norm", std::string(normName(NormKind::Max)) + " " + detail::number(normValue)},
                {"wavamr_source", "wabbit blocks"}};
    return out;
}

Prepared prepare(const WabbitData& d, const std::string& path, const ChomboExportOptions& options, int component) {
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    return prepareLayout(d, path, options, d.fieldNames[std::size_t(component)], maxAbsValue(d, component));
}

/// Fills boxes [first, end) of level @p level, in parallel, one after another to @p out.
void fillBoxes(const BoxValues& values, const Plan& plan, int D, bool node, std::size_t level, std::size_t first, std::size_t end, double* out) {
    const LevelPlan& L = plan.levels[level];
    std::vector<std::int64_t> offset(end - first + 1, 0);
    for (std::size_t n = first; n < end; ++n) offset[n - first + 1] = offset[n - first] + chomboBoxValues(L.boxes[n], D, node);
    parallelFor(std::int64_t(first), std::int64_t(end), [&](std::int64_t n) { values.fill(level, std::size_t(n), out + offset[std::size_t(n) - first]); });
}

}  // namespace

ChomboFile buildWabbitChombo(const WabbitData& d, const ChomboExportOptions& options, ChomboExportFigures* figures, int component) {
    const detail::Reporter report(options.progress);
    Prepared p = prepare(d, d.path, options, component);
    const BoxValues values(d, p.plan, component, options.nodeCentred);
    for (std::size_t b = 0; b < p.file.levels.size(); ++b) {
        ChomboLevel& L = p.file.levels[b];
        std::int64_t n = 0;
        for (const IndexBox& box : L.boxes) n += chomboBoxValues(box, d.dim, options.nodeCentred);
        L.data.resize(std::size_t(n));
        fillBoxes(values, p.plan, d.dim, options.nodeCentred, b, 0, L.boxes.size(), L.data.data());
        report(100.0 * double(b + 1) / double(p.file.levels.size()));
    }
    if (figures) *figures = p.figures;
    return std::move(p.file);
}

ChomboExportFigures exportWabbitChombo(const WabbitData& d, const std::string& path, const ChomboExportOptions& options, int component) {
    checkOutputPath(path);
    const detail::Reporter report(options.progress);
    report(0);
    const Prepared p = prepare(d, path, options, component);
    const BoxValues values(d, p.plan, component, options.nodeCentred);
    std::int64_t done = 0;
    const ChomboFill fill = [&](std::size_t level, std::size_t first, std::size_t end, double* out) {
        fillBoxes(values, p.plan, d.dim, options.nodeCentred, level, first, end, out);
        for (std::size_t n = first; n < end; ++n) done += chomboBoxValues(p.plan.levels[level].boxes[n], d.dim, options.nodeCentred);
        report(100.0 * double(done) / double(std::max<std::int64_t>(1, p.figures.values)));
    };
    writeChombo(path, p.file, fill, true);
    ChomboExportFigures fig = p.figures;
    fig.bytes = fileBytes(path);
    return fig;
}

// ---- A share of the boxes (wavamr-mpi) -------------------------------------------

struct WabbitChomboParts::Impl {
    WabbitData layout;  ///< the blocks' places; values: one empty component (makePlan's check)
    Prepared prepared;
    std::vector<std::vector<int>> boxBlocks;
    bool node = false;
    std::unique_ptr<BoxValues> values;
};

WabbitChomboParts::WabbitChomboParts(const WabbitData& layout, const std::string& path, const ChomboExportOptions& options)
    : impl_(std::make_unique<Impl>()) {
    impl_->layout = layout;
    impl_->layout.values.assign(1, {});
    impl_->node = options.nodeCentred;
    if (layout.fieldNames.empty()) throw InputError(fileMessage(layout.path, "no field in the file"));
    impl_->prepared = prepareLayout(impl_->layout, path, options, layout.fieldNames.front(), 0.0);
    for (const LevelPlan& L : impl_->prepared.plan.levels) impl_->boxBlocks.push_back(L.block);
}

WabbitChomboParts::~WabbitChomboParts() = default;

void WabbitChomboParts::setNorm(double norm) {
    for (auto& [key, text] : impl_->prepared.file.notes)
        if (key == "wavamr_norm") text = std::string(normName(NormKind::Max)) + " " + detail::number(norm);
}

std::vector<std::vector<int>> WabbitChomboParts::boxWriters(const std::vector<int>& blockWriter) const {
    const Impl& m = *impl_;
    const int D = m.layout.dim;
    std::map<std::array<int, 3>, int> atCorner;  // fine lower corner -> block
    for (std::size_t b = 0; b < m.layout.blocks.size(); ++b) {
        std::array<int, 3> c = m.layout.blocks[b].lower;
        for (int a = D; a < 3; ++a) c[std::size_t(a)] = 0;
        atCorner[c] = int(b);
    }
    std::vector<std::vector<int>> owner;
    for (const LevelPlan& L : m.prepared.plan.levels) {
        std::vector<int> w(L.boxes.size(), 0);
        for (std::size_t n = 0; n < L.boxes.size(); ++n) {
            int b = L.block[n];
            if (b < 0) {
                std::array<int, 3> c{0, 0, 0};
                for (int a = 0; a < D; ++a) c[std::size_t(a)] = L.boxes[n].lo[std::size_t(a)] * L.stride;
                const auto it = atCorner.find(c);
                if (it == atCorner.end()) throw std::logic_error("internal error: no block at a refined tile's corner");
                b = it->second;
            }
            w[n] = blockWriter[std::size_t(b)];
        }
        owner.push_back(std::move(w));
    }
    return owner;
}

const ChomboFile& WabbitChomboParts::file() const { return impl_->prepared.file; }
const ChomboExportFigures& WabbitChomboParts::figures() const { return impl_->prepared.figures; }
const std::vector<std::vector<int>>& WabbitChomboParts::boxBlocks() const { return impl_->boxBlocks; }

std::vector<std::size_t> WabbitChomboParts::blocksRead(const std::vector<std::vector<int>>& owner, int writer) const {
    const Impl& m = *impl_;
    const std::size_t nb = m.layout.blocks.size();
    std::unique_ptr<std::atomic<std::uint8_t>[]> touched(new std::atomic<std::uint8_t>[nb]);
    for (std::size_t b = 0; b < nb; ++b) touched[b].store(0, std::memory_order_relaxed);
    const std::vector<double> none;
    const BoxValues dry(m.layout, m.prepared.plan, m.node, none, nullptr, touched.get());
    const int D = m.layout.dim;
    for (std::size_t l = 0; l < m.prepared.plan.levels.size(); ++l) {
        const LevelPlan& L = m.prepared.plan.levels[l];
        std::vector<std::size_t> mine;
        for (std::size_t n = 0; n < L.boxes.size(); ++n)
            if (owner[l][n] == writer) mine.push_back(n);
        parallelFor(0, std::int64_t(mine.size()), [&](std::int64_t q) {
            const std::size_t n = mine[std::size_t(q)];
            std::vector<double> out(std::size_t(chomboBoxValues(L.boxes[n], D, m.node)));
            dry.fill(l, n, out.data());
        });
    }
    std::vector<std::size_t> read;
    for (std::size_t b = 0; b < nb; ++b)
        if (touched[b].load(std::memory_order_relaxed)) read.push_back(b);
    return read;
}

void WabbitChomboParts::setValues(const std::vector<double>& values, const std::vector<int>& slot) {
    impl_->values = std::make_unique<BoxValues>(impl_->layout, impl_->prepared.plan, impl_->node, values, &slot, nullptr);
}

void WabbitChomboParts::fill(std::size_t level, std::size_t first, std::size_t end, double* out) const {
    if (!impl_->values) throw std::logic_error("WabbitChomboParts::fill before setValues");
    fillBoxes(*impl_->values, impl_->prepared.plan, impl_->layout.dim, impl_->node, level, first, end, out);
}

std::int64_t WabbitChomboParts::workBytes(std::size_t blocksHeld) const {
    const Impl& m = *impl_;
    const WabbitData& d = m.layout;
    std::int64_t boxes = 0;
    for (const auto& b : m.boxBlocks) boxes += std::int64_t(b.size());
    // The layout's copy and block hash, the plan and the file's boxes (as
    // wabbitChomboWorkBytes), the dry run's flags, the held blocks' values,
    // a block array with its halo per thread.
    const std::int64_t perThread = 8 * std::int64_t(d.bs[0] + 1 + 2 * kHalo) * (d.bs[1] + 1 + 2 * kHalo) * (d.dim > 2 ? d.bs[2] + 1 + 2 * kHalo : 1);
    return std::int64_t(sizeof(WabbitBlock) + 24 + 1 + 4) * std::int64_t(d.blocks.size()) + boxes * (2 * std::int64_t(sizeof(IndexBox)) + 8) +
           8 * std::int64_t(blocksHeld) * d.nodesPerBlock() + perThread * std::int64_t(tbb::this_task_arena::max_concurrency());
}

// ---- VTK HyperTreeGrid ---------------------------------------------------------

namespace {

/// Morton rank of (x, y, z) among the cells of a cube of side 2^bits: the
/// child index (x + 2y + 4z) of each level, coarsest first, which is the
/// breadth-first order of a HyperTreeGrid's vertices within one depth.
std::uint64_t morton(int x, int y, int z, int bits, int D) {
    std::uint64_t m = 0;
    for (int b = bits - 1; b >= 0; --b) {
        m = (m << D) | std::uint64_t((x >> b) & 1);
        if (D > 1) m |= std::uint64_t((y >> b) & 1) << 1;
        if (D > 2) m |= std::uint64_t((z >> b) & 1) << 2;
    }
    return m;
}

int log2Exact(int n) {
    int b = 0;
    while ((1 << b) < n) ++b;
    return (1 << b) == n ? b : -1;
}

/// The trees' structure, in file order: per tree its depth, per tree and depth
/// the pieces (a box and the aligned cube of it inside the tree), and the
/// descriptor bits.
struct HtgPlan {
    Plan plan;
    int D = 3;
    std::array<int, 3> roots{1, 1, 1};  ///< root cells per axis
    /// per level: tile index (x, y, z) -> box
    std::vector<std::map<std::array<int, 3>, int>> tiles;
    std::vector<std::uint8_t> bits;      ///< packed, most significant bit first (vtkBitArray)
    std::int64_t bitCount = 0;
    std::vector<std::int64_t> perDepth;  ///< vertices per depth, tree after tree
    std::vector<std::uint32_t> depth;    ///< per tree
    std::int64_t vertices = 0, leaves = 0;
    int maxDepth = 0;
};

/// A box's cube inside one tree at one depth.
struct Piece {
    int level = 0;       ///< index into plan.levels
    int box = 0;
    std::array<int, 3> lo{0, 0, 0};  ///< cell index of the cube's first cell (level's cells)
    int side = 1;        ///< cells a side (a power of two)
};

/// The pieces of tree @p r at depth @p d, in breadth-first order.
void piecesOf(const HtgPlan& h, const std::array<int, 3>& r, int d, std::vector<Piece>& out) {
    out.clear();
    if (d >= int(h.plan.levels.size())) return;
    const int D = h.D, n = 1 << d;
    const auto& tiles = h.tiles[std::size_t(d)];
    if (tiles.empty()) return;
    std::array<int, 3> lo{0, 0, 0};
    for (int a = 0; a < D; ++a) lo[std::size_t(a)] = r[std::size_t(a)] * n;
    const int tileSide = h.plan.levels[std::size_t(d)].tileSide;
    if (n <= tileSide) {
        std::array<int, 3> t{0, 0, 0};
        for (int a = 0; a < D; ++a) t[std::size_t(a)] = lo[std::size_t(a)] / tileSide;
        const auto it = tiles.find(t);
        if (it != tiles.end()) out.push_back({d, it->second, lo, n});
        return;
    }
    const int per = n / tileSide, bitsPer = log2Exact(per);
    const std::int64_t count = std::int64_t(1) << (bitsPer * D);
    // Morton order of the tile slots: decode each rank.
    for (std::int64_t m = 0; m < count; ++m) {
        std::array<int, 3> t{0, 0, 0};
        for (int b = 0; b < bitsPer; ++b)
            for (int a = 0; a < D; ++a) t[std::size_t(a)] |= int((m >> (b * D + a)) & 1) << b;
        std::array<int, 3> key{0, 0, 0};
        for (int a = 0; a < D; ++a) key[std::size_t(a)] = lo[std::size_t(a)] / tileSide + t[std::size_t(a)];
        const auto it = tiles.find(key);
        if (it == tiles.end()) continue;
        std::array<int, 3> plo{0, 0, 0};
        for (int a = 0; a < D; ++a) plo[std::size_t(a)] = key[std::size_t(a)] * tileSide;
        out.push_back({d, it->second, plo, tileSide});
    }
}

std::string makeHtgPlan(const WabbitData& d, HtgPlan& h) {
    if (std::string why = makePlan(d, h.plan); !why.empty()) return why;
    for (int a = 1; a < d.dim; ++a)
        if (d.bs[std::size_t(a)] != d.bs[0]) return "blocks that are not cubes of cells";
    for (int a = 0; a < d.dim; ++a)
        if (log2Exact(d.bs[std::size_t(a)]) < 0)
            return "block size " + std::to_string(d.bs[std::size_t(a)]) + " is not a power of two (a block's cells are then not one run of the HyperTreeGrid's order)";
    h.D = d.dim;
    const GridHierarchy& g = h.plan.grid;
    const std::array<int, 3> rc = croppedCellDims(g, h.plan.R, h.plan.R);
    for (int a = 0; a < 3; ++a) h.roots[std::size_t(a)] = a < h.D ? rc[std::size_t(a)] : 1;
    h.tiles.resize(h.plan.levels.size());
    for (std::size_t b = 0; b < h.plan.levels.size(); ++b) {
        LevelPlan& L = h.plan.levels[b];
        for (std::size_t n = 0; n < L.boxes.size(); ++n) {
            std::array<int, 3> t{0, 0, 0};
            for (int a = 0; a < h.D; ++a) {
                if (L.boxes[n].lo[std::size_t(a)] % L.tileSide != 0) return "a box off its tile";
                t[std::size_t(a)] = L.boxes[n].lo[std::size_t(a)] / L.tileSide;
            }
            h.tiles[b][t] = int(n);
        }
    }
    // Structure: per tree, the vertices of each depth and the descriptor bits.
    std::vector<Piece> pieces;
    for (int k = 0; k < h.roots[2]; ++k)
        for (int j = 0; j < h.roots[1]; ++j)
            for (int i = 0; i < h.roots[0]; ++i) {
                const std::array<int, 3> r = {i, j, k};
                std::vector<std::int64_t> counts;
                for (int dd = 0;; ++dd) {
                    piecesOf(h, r, dd, pieces);
                    std::int64_t c = 0;
                    for (const Piece& p : pieces) c += std::int64_t(p.side) * (h.D > 1 ? p.side : 1) * (h.D > 2 ? p.side : 1);
                    if (c == 0) break;
                    counts.push_back(c);
                }
                if (counts.empty()) return "a root cell without cells";
                for (std::size_t dd = 0; dd < counts.size(); ++dd) {
                    if (dd + 1 < counts.size()) {
                        // Descriptor bits of this depth: refined (a tile) or leaf (a block).
                        piecesOf(h, r, int(dd), pieces);
                        std::int64_t refined = 0;
                        for (const Piece& p : pieces) {
                            const bool split = h.plan.levels[std::size_t(p.level)].block[std::size_t(p.box)] < 0;
                            const std::int64_t c = std::int64_t(p.side) * (h.D > 1 ? p.side : 1) * (h.D > 2 ? p.side : 1);
                            for (std::int64_t q = 0; q < c; ++q) {
                                if (std::size_t(h.bitCount >> 3) >= h.bits.size()) h.bits.push_back(0);
                                if (split) h.bits[std::size_t(h.bitCount >> 3)] |= std::uint8_t(0x80u >> (h.bitCount & 7));
                                ++h.bitCount;
                            }
                            refined += split ? c : 0;
                        }
                        if (refined << h.D != counts[dd + 1]) return "the refined cells of depth " + std::to_string(dd) + " do not match the next depth";
                    }
                    h.perDepth.push_back(counts[dd]);
                    h.vertices += counts[dd];
                }
                h.depth.push_back(std::uint32_t(counts.size()));
                h.maxDepth = std::max(h.maxDepth, int(counts.size()));
            }
    for (const LevelPlan& L : h.plan.levels)
        for (std::size_t n = 0; n < L.boxes.size(); ++n)
            if (L.block[n] >= 0) h.leaves += L.boxes[n].cells();
    return "";
}

/// Writes @p v's raw bytes.
template <class T>
void put(CheckedFile& out, const std::vector<T>& v) {
    const std::uint64_t n = v.size() * sizeof(T);
    out.write(&n, sizeof n);
    out.write(v.data(), std::size_t(n));
}

}  // namespace

std::string wabbitHtgUnsupported(const WabbitData& d) {
    HtgPlan h;
    return makeHtgPlan(d, h);
}

std::int64_t wabbitHtgWorkBytes(const WabbitData& d) {
    HtgPlan h;
    if (const std::string why = makeHtgPlan(d, h); !why.empty()) throw InputError(fileMessage(d.path, "HyperTreeGrid straight from the blocks: " + why));
    std::int64_t boxes = 0, widest = 0;
    for (const LevelPlan& L : h.plan.levels) {
        boxes += std::int64_t(L.boxes.size());
        widest = std::max(widest, std::int64_t(L.boxes.size()));
    }
    const std::int64_t blockValues = std::int64_t(d.bs[0]) * (d.dim > 1 ? d.bs[1] : 1) * (d.dim > 2 ? d.bs[2] : 1);
    // The block hash; the boxes in the plan and the tile maps (~80 a box);
    // bits and counts; a batch of 256 boxes' values twice (filled, reordered);
    // a block array with its halo per thread.
    const std::int64_t perThread = 8 * std::int64_t(d.bs[0] + 1 + 2 * kHalo) * (d.bs[1] + 1 + 2 * kHalo) * (d.dim > 2 ? d.bs[2] + 1 + 2 * kHalo : 1);
    return 24 * std::int64_t(d.blocks.size()) + boxes * (std::int64_t(sizeof(IndexBox)) + 84) + std::int64_t(h.bits.size()) +
           12 * std::int64_t(h.depth.size()) + 8 * std::int64_t(h.perDepth.size()) + 2 * std::min<std::int64_t>(256, widest) * 8 * blockValues +
           perThread * std::int64_t(tbb::this_task_arena::max_concurrency()) + (std::int64_t(8) << 20);
}

HtgExportFigures exportWabbitHtg(const WabbitData& d, const std::string& path, const HtgExportOptions& options, int component) {
    checkOutputPath(path);
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    const detail::Reporter report(options.progress);
    report(0);
    HtgPlan h;
    if (const std::string why = makeHtgPlan(d, h); !why.empty()) throw InputError(fileMessage(path, "HyperTreeGrid straight from the blocks: " + why));
    const GridHierarchy& g = h.plan.grid;
    const int D = h.D, R = h.plan.R;
    report(5);
    std::vector<double> coords[3];
    for (int a = 0; a < 3; ++a) {
        const int n = a < D ? h.roots[std::size_t(a)] + 1 : 1;
        for (int i = 0; i < n; ++i) coords[a].push_back(h.plan.spacing[std::size_t(a)] * double(i) * (a < D ? g.stride(a, R) : 0));
    }
    std::vector<std::int64_t> treeIds(h.depth.size());
    for (std::size_t t = 0; t < treeIds.size(); ++t) treeIds[t] = std::int64_t(t);
    std::vector<std::uint8_t> bits = h.bits;
    bits.resize(std::size_t((h.bitCount + 7) / 8));

    // Offsets of the appended arrays: each is a UInt64 byte count and the bytes.
    const std::uint64_t sizes[8] = {8 * coords[0].size(), 8 * coords[1].size(), 8 * coords[2].size(), bits.size(),
                                    8 * h.perDepth.size(), 8 * treeIds.size(), 4 * h.depth.size(), 8 * std::uint64_t(h.vertices)};
    std::uint64_t offset[8];
    std::uint64_t at = 0;
    for (int q = 0; q < 8; ++q) {
        offset[q] = at;
        at += 8 + sizes[q];
    }
    const std::string name = detail::xmlEscape(d.fieldNames[std::size_t(component)]);
    auto array = [&](const char* type, const char* nm, std::uint64_t tuples, int q) {
        return std::string("      <DataArray type=\"") + type + "\" Name=\"" + nm + "\" NumberOfTuples=\"" + std::to_string(tuples) +
               "\" format=\"appended\" offset=\"" + std::to_string(offset[q]) + "\"/>\n";
    };
    std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"HyperTreeGrid\" version=\"2.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    xml += "  <HyperTreeGrid BranchFactor=\"2\" TransposedRootIndexing=\"0\" Dimensions=\"" + std::to_string(coords[0].size()) + " " +
           std::to_string(coords[1].size()) + " " + std::to_string(coords[2].size()) + "\">\n    <Grid>\n";
    xml += array("Float64", "XCoordinates", coords[0].size(), 0) + array("Float64", "YCoordinates", coords[1].size(), 1) +
           array("Float64", "ZCoordinates", coords[2].size(), 2);
    xml += "    </Grid>\n    <Trees>\n";
    xml += array("Bit", "Descriptors", std::uint64_t(h.bitCount), 3) + array("Int64", "NumberOfVerticesPerDepth", h.perDepth.size(), 4) +
           array("Int64", "TreeIds", treeIds.size(), 5) + array("UInt32", "DepthPerTree", h.depth.size(), 6);
    xml += "    </Trees>\n    <CellData>\n" + array("Float64", name.c_str(), std::uint64_t(h.vertices), 7) + "    </CellData>\n";
    xml += "  </HyperTreeGrid>\n  <AppendedData encoding=\"raw\">\n   _";

    AtomicOutput tmp(path);
    {
        CheckedFile out(tmp.tempPath(), path);
        out.write(xml);
        put(out, coords[0]);
        put(out, coords[1]);
        put(out, coords[2]);
        put(out, bits);
        put(out, h.perDepth);
        put(out, treeIds);
        put(out, h.depth);
        const std::uint64_t valueBytes = sizes[7];
        out.write(&valueBytes, sizeof valueBytes);
        // The values: tree after tree, depth after depth, the pieces' cells in
        // breadth-first (Morton) order; boxes filled in parallel batches.
        const BoxValues values(d, h.plan, component, false);
        std::vector<Piece> pieces, batch;
        std::int64_t written = 0;
        std::size_t tree = 0;
        for (int k = 0; k < h.roots[2]; ++k)
            for (int j = 0; j < h.roots[1]; ++j)
                for (int i = 0; i < h.roots[0]; ++i, ++tree) {
                    for (int dd = 0; dd < int(h.depth[tree]); ++dd) {
                        piecesOf(h, {i, j, k}, dd, pieces);
                        for (std::size_t first = 0; first < pieces.size(); first += 256) {
                            const std::size_t end = std::min(pieces.size(), first + 256);
                            std::vector<std::vector<double>> cells(end - first);
                            parallelFor(std::int64_t(first), std::int64_t(end), [&](std::int64_t n) {
                                const Piece& p = pieces[std::size_t(n)];
                                const LevelPlan& L = h.plan.levels[std::size_t(p.level)];
                                const IndexBox& box = L.boxes[std::size_t(p.box)];
                                std::vector<double> full(std::size_t(box.cells()));
                                values.fill(std::size_t(p.level), std::size_t(p.box), full.data());
                                const int side = p.side, bitsSide = log2Exact(side);
                                const int ex = box.hi[0] - box.lo[0] + 1, ey = box.hi[1] - box.lo[1] + 1;
                                std::vector<double>& o = cells[std::size_t(n) - first];
                                o.assign(std::size_t(side) * (D > 1 ? side : 1) * (D > 2 ? side : 1), 0.0);
                                for (int z = 0; z < (D > 2 ? side : 1); ++z)
                                    for (int y = 0; y < (D > 1 ? side : 1); ++y)
                                        for (int x = 0; x < side; ++x) {
                                            const int bx = p.lo[0] + x - box.lo[0], by = p.lo[1] + y - box.lo[1], bz = p.lo[2] + z - box.lo[2];
                                            o[std::size_t(morton(x, y, z, bitsSide, D))] =
                                                full[std::size_t(bx + std::int64_t(ex) * (by + std::int64_t(ey) * bz))];
                                        }
                            });
                            for (const auto& o : cells) {
                                out.write(o.data(), o.size() * sizeof(double));
                                written += std::int64_t(o.size());
                            }
                        }
                    }
                    if ((tree & 63) == 0) report(5 + 95.0 * double(written) / double(std::max<std::int64_t>(1, h.vertices)));
                }
        if (written != h.vertices) throw RuntimeError(fileMessage(path, "internal error: " + std::to_string(written) + " values for " +
                                                                            std::to_string(h.vertices) + " vertices"));
        out.write(std::string("\n  </AppendedData>\n</VTKFile>\n"));
        out.close();
    }
    tmp.commit();
    HtgExportFigures fig;
    fig.rootCells = h.roots;
    fig.trees = std::int64_t(h.depth.size());
    fig.leaves = h.leaves;
    fig.vertices = h.vertices;
    fig.depth = h.maxDepth;
    fig.bytes = fileBytes(path);
    report(100);
    return fig;
}

}  // namespace wavamr
