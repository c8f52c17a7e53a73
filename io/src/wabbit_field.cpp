// The wavelet field of WABBIT blocks without a dense grid (wabbit.h: wabbitField).
//
// The dense oracle (wabbitFieldDense) lays every block on the fine grid, coarse
// blocks first and prolongated (so finer blocks overwrite them), transforms the
// whole grid and keeps every block node plus the points the stencils need. Its
// result depends only on V, the value that lay-out gives each fine point, at the
// kept points and at the level-0 points:
//   detail(p) = V(p) - P_l(V)(p),   P_l the tensor prediction from level l-1,
// summed as the transform's separable subdivision does (x, then y, then z, each
// stencil from its first point), so the same doubles come out.
//
// Here V is looked up in the blocks themselves: the value of the finest block
// that has p as a node (among equal levels the one stored last, and within one
// block the last copy of a periodic seam node), as the dense lay-out's write
// order gives. A point that is no block's node (a stencil point next to a hole of
// a pruned tree, or across an ungraded level jump) takes the covering block's
// prolongation (the same block-local subdivision as the dense lay-out), or 0
// where no block covers it, and joins the kept set, as the dense closure does.
//
// Work: blocks are visited in parallel; each builds a small array of its own
// nodes with a halo of its neighbours' values (hash lookups of blocks by level
// and position), so a block costs its nodes plus the halo, never the fine grid.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <unordered_set>

#include "wabbit_detail.h"
#include "wabbit_source.h"
#include "wavamr/error.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr {

namespace {

using detail::AxisTerms;
using detail::BlockSource;
using detail::NodeRef;
using detail::predict;
using detail::stencilOf;

/// Sort key of a detail in WaveletField order: level, family, linear index.
std::uint64_t fieldKey(const GridHierarchy& g, const std::array<int, 3>& p) {
    const std::uint64_t lv = std::uint64_t(g.pointLevel(p[0], p[1], p[2]));
    const std::uint64_t fam = std::uint64_t(g.family(p[0], p[1], p[2]));
    return (lv << 59) | (fam << 56) | std::uint64_t(g.linear(p[0], p[1], p[2]));
}

struct Detail {
    std::uint64_t key;
    double value;
    bool operator<(const Detail& o) const { return key < o.key; }
};

}  // namespace

WaveletField wabbitField(const WabbitData& d, int component) {
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    const GridHierarchy g = wabbitGrid(d);
    const int J = g.maxLevel();
    BlockSource src(d, g, component);
    const int H = g.order();  // halo, in block cells: covers every stencil of the block's own finest level
    const std::int64_t nBlocks = std::int64_t(d.blocks.size());

    WaveletField f;
    f.grid = g;
    f.name = d.fieldNames[std::size_t(component)];
    f.sourceType = "float64";
    for (int a = 0; a < d.dim; ++a) f.spacing[std::size_t(a)] = d.domain[std::size_t(a)] / d.fineCells[std::size_t(a)];
    f.coarse.assign(std::size_t(g.levelCount(0)), 0.0);
    const int c0[3] = {g.count(0, 0), g.count(1, 0), g.count(2, 0)};
    const int s0[3] = {g.stride(0, 0), g.stride(1, 0), g.stride(2, 0)};

    // Per block: the details of the nodes it owns, or the node marked pending
    // when a stencil point is no block's node (resolved serially below).
    std::vector<std::vector<Detail>> parts(static_cast<std::size_t>(nBlocks));
    std::vector<std::vector<std::array<int, 3>>> pendingParts(static_cast<std::size_t>(nBlocks));
    std::vector<double> lo(static_cast<std::size_t>(nBlocks), 0.0), hi(static_cast<std::size_t>(nBlocks), 0.0),
        nrm(static_cast<std::size_t>(nBlocks), 0.0);
    parallelFor(0, nBlocks, [&](std::int64_t bi) {
        const WabbitBlock& b = d.blocks[std::size_t(bi)];
        const int lb = g.maxLevel() - (d.maxLevel - b.level);
        const int s = b.stride;
        int n[3], e[3], h[3];
        for (int a = 0; a < 3; ++a) {
            n[a] = src.nodes(a);
            h[a] = a < d.dim ? H : 0;
            e[a] = n[a] + 2 * h[a];
        }
        auto wrap = [&](std::array<int, 3>& p) {
            for (int a = 0; a < d.dim; ++a) {
                const AxisLayout& ax = g.axis(a);
                if (ax.periodic) p[std::size_t(a)] = ((p[std::size_t(a)] % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
                else if (p[std::size_t(a)] < 0 || p[std::size_t(a)] >= ax.paddedSize) return false;
            }
            return true;
        };
        // The block's nodes with a halo: V, or NaN where the point is no block's node.
        const double nan = std::nan("");
        std::vector<double> A(std::size_t(e[0]) * e[1] * e[2], nan);
        for (int z = 0; z < e[2]; ++z)
            for (int y = 0; y < e[1]; ++y)
                for (int x = 0; x < e[0]; ++x) {
                    const int l[3] = {x - h[0], y - h[1], z - h[2]};
                    const bool inside = l[0] > 0 && l[0] < n[0] - 1 && (d.dim < 2 || (l[1] > 0 && l[1] < n[1] - 1)) &&
                                        (d.dim < 3 || (l[2] > 0 && l[2] < n[2] - 1));
                    double& out = A[std::size_t(x + std::int64_t(e[0]) * (y + std::int64_t(e[1]) * z))];
                    if (inside) {  // no other block has an interior node
                        out = src.nodeValue({int(bi), l[0] + std::int64_t(n[0]) * (l[1] + std::int64_t(n[1]) * l[2])});
                        continue;
                    }
                    std::array<int, 3> p = {b.lower[0] + l[0] * s, b.lower[1] + l[1] * s, b.lower[2] + l[2] * s};
                    if (!wrap(p)) continue;
                    const NodeRef r = src.owner(p);
                    if (r.block >= 0) out = src.nodeValue(r);
                }
        auto local = [&](int x, int y, int z, double& v) {
            const int c[3] = {x, y, z};
            std::int64_t at = 0, mul = 1;
            for (int a = 0; a < 3; ++a) {
                const int q = detail::haloIndex(g, d.dim, b, a, n[a], h[a], e[a], c[a]);
                if (q < 0) return false;
                at += q * mul;
                mul *= e[a];
            }
            v = A[std::size_t(at)];
            return !std::isnan(v);
        };
        auto global = [&](int x, int y, int z, double& v) {
            const NodeRef r = src.owner({x, y, z});
            if (r.block < 0) return false;
            v = src.nodeValue(r);
            return true;
        };
        std::vector<Detail>& out = parts[std::size_t(bi)];
        double bl = 0, bh = 0, bn = 0;
        bool first = true;
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x) {
                    const double v = A[std::size_t((x + h[0]) + std::int64_t(e[0]) * ((y + h[1]) + std::int64_t(e[1]) * (z + h[2])))];
                    std::array<int, 3> p = {b.lower[0] + x * s, b.lower[1] + y * s, b.lower[2] + z * s};
                    wrap(p);
                    const bool face = !(x > 0 && x < n[0] - 1 && (d.dim < 2 || (y > 0 && y < n[1] - 1)) && (d.dim < 3 || (z > 0 && z < n[2] - 1)));
                    if (face) {
                        const NodeRef r = src.owner(p);
                        if (r.block != int(bi) || r.local != x + std::int64_t(n[0]) * (y + std::int64_t(n[1]) * z)) continue;
                    }
                    if (first) {
                        bl = bh = v;
                        first = false;
                    }
                    bl = std::min(bl, v);
                    bh = std::max(bh, v);
                    bn = std::max(bn, std::abs(v));
                    const int l = g.pointLevel(p[0], p[1], p[2]);
                    if (l == 0) {
                        f.coarse[std::size_t(p[0] / s0[0] + std::int64_t(c0[0]) * (p[1] / s0[1] + std::int64_t(c0[1]) * (p[2] / s0[2])))] = v;
                        continue;
                    }
                    AxisTerms t[3];
                    stencilOf(g, l, p, t);
                    double pred;
                    const bool ok = l == lb ? predict(t, local, pred) || predict(t, global, pred) : predict(t, global, pred);
                    if (!ok) {
                        pendingParts[std::size_t(bi)].push_back(p);
                        continue;
                    }
                    out.push_back({fieldKey(g, p), v - pred});
                }
        lo[std::size_t(bi)] = first ? 0 : bl;
        hi[std::size_t(bi)] = first ? 0 : bh;
        nrm[std::size_t(bi)] = bn;
    }, 1);

    // Pending nodes and the points their stencils add (serial: rare, and the
    // prolongation cache is not shared between threads).
    std::vector<Detail> extra;
    {
        std::vector<std::array<int, 3>> work;
        for (auto& pp : pendingParts) work.insert(work.end(), pp.begin(), pp.end());
        std::vector<std::vector<std::array<int, 3>>>().swap(pendingParts);
        std::unordered_set<std::uint64_t> seen;
        for (const auto& p : work) seen.insert(std::uint64_t(g.linear(p[0], p[1], p[2])));
        auto valueAt = [&](const std::array<int, 3>& p) {
            const NodeRef r = src.owner(p);
            return r.block >= 0 ? src.nodeValue(r) : src.prolongated(p);
        };
        for (std::size_t k = 0; k < work.size(); ++k) {
            const std::array<int, 3> p = work[k];
            const int l = g.pointLevel(p[0], p[1], p[2]);
            AxisTerms t[3];
            stencilOf(g, l, p, t);
            double pred = 0.0;
            predict(t, [&](int x, int y, int z, double& v) {
                const std::array<int, 3> q = {x, y, z};
                const NodeRef r = src.owner(q);
                if (r.block >= 0) {
                    v = src.nodeValue(r);
                } else {
                    v = src.prolongated(q);
                    if (g.pointLevel(x, y, z) > 0 && seen.insert(std::uint64_t(g.linear(x, y, z))).second) work.push_back(q);
                }
                return true;
            }, pred);
            extra.push_back({fieldKey(g, p), valueAt(p) - pred});
        }
        // Level-0 points of no block (holes of a pruned tree) stay 0, as in the dense lay-out.
    }

    // Join in block order, then sort into the field's order (keys are unique).
    std::size_t total = extra.size();
    for (const auto& p : parts) total += p.size();
    std::vector<Detail> all;
    all.reserve(total);
    for (auto& p : parts) {
        all.insert(all.end(), p.begin(), p.end());
        std::vector<Detail>().swap(p);
    }
    all.insert(all.end(), extra.begin(), extra.end());
    tbb::parallel_sort(all.begin(), all.end());
    const int groups = (J + 1) * 8;
    f.groupOffset.assign(std::size_t(groups + 1), 0);
    f.index.resize(all.size());
    f.value.resize(all.size());
    const std::uint64_t indexMask = (std::uint64_t(1) << 56) - 1;
    for (std::size_t k = 0; k < all.size(); ++k) {
        f.index[k] = all[k].key & indexMask;
        f.value[k] = all[k].value;
        ++f.groupOffset[std::size_t((all[k].key >> 56) + 1)];
    }
    for (std::size_t k = 1; k < f.groupOffset.size(); ++k) f.groupOffset[k] += f.groupOffset[k - 1];

    // Range and scale from the blocks' own values (and 0 where a pruned tree
    // leaves holes): the dense lay-out also saw the prolongation between a
    // coarse block's nodes, which can overshoot them slightly.
    f.eps = 0.0;
    f.norm = NormKind::Max;
    bool any = false;
    for (std::int64_t b = 0; b < nBlocks; ++b) {
        if (!any) {
            f.inputMin = lo[std::size_t(b)];
            f.inputMax = hi[std::size_t(b)];
            any = true;
        }
        f.inputMin = std::min(f.inputMin, lo[std::size_t(b)]);
        f.inputMax = std::max(f.inputMax, hi[std::size_t(b)]);
        f.normValue = std::max(f.normValue, nrm[std::size_t(b)]);
    }
    if (d.pruned) {
        f.inputMin = std::min(f.inputMin, 0.0);
        f.inputMax = std::max(f.inputMax, 0.0);
    }
    return f;
}

std::int64_t wabbitFieldWorkBytes(const WabbitData& d) {
    // Kept points are the blocks' distinct nodes (plus a few stencil points):
    // each costs a 16-byte detail in the per-block parts, the joined array and
    // the field (index + value); the parts are freed as they are joined.
    // At the peak the joined array and the field are both held: 32 bytes a
    // detail; the block hash holds 12 bytes a slot, two slots a block.
    const std::int64_t inner = std::int64_t(d.bs[0]) * (d.dim > 1 ? d.bs[1] : 1) * (d.dim > 2 ? d.bs[2] : 1);
    const std::int64_t distinct = std::int64_t(d.blocks.size()) * inner;
    return distinct * 32 + std::int64_t(d.blocks.size()) * 24;
}

}  // namespace wavamr
