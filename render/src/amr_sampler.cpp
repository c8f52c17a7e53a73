#include "wavamr/render/amr_sampler.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "wavamr/error.h"
#include "wavamr/wavelet/evaluate.h"

namespace wavamr {

namespace {
constexpr int kEmptyLevels = 3;  ///< levels of empty blocks above the macro cells
constexpr double kNudge = 1e-6;  ///< fine cells: how far past a face span() looks for the next leaf
/// floor(u / stride) for u >= 0 (clamped coordinates), inverse = 1 / stride a
/// power of two: the product is exact, truncation is the floor, no libm call.
inline std::int64_t cellOf(double u, double inverse) {
    const double q = u * inverse;
    return q > 0 ? std::int64_t(q) : 0;
}
}  // namespace

AmrSampler::AmrSampler(const AmrTree& tree, const AmrNodes& nodes, const std::vector<double>& values,
                       const WaveletField& field, const AmrSamplerOptions& opt)
    : grid_(tree.grid), J_(tree.grid.maxLevel()) {
    static std::atomic<std::uint64_t> samplers{0};
    id_ = ++samplers;
    const GridHierarchy& g = grid_;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size < 2)
            throw InputError("the AMR ray caster needs a 3-D field with at least 2 points per axis (got " +
                             std::to_string(g.axis(a).size) + " along axis " + std::to_string(a) + ")");
    if (std::int64_t(values.size()) != nodes.count())
        throw InputError("AMR sampler: " + std::to_string(values.size()) + " node values for " +
                         std::to_string(nodes.count()) + " nodes");
    auto progress = [&](double pct) {
        if (opt.progress) opt.progress(pct);
    };
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        periodic_[std::size_t(a)] = ax.periodic;
        extent_[std::size_t(a)] = ax.periodic ? ax.paddedSize : ax.paddedSize - 1;
        origin_[std::size_t(a)] = field.origin[std::size_t(a)];
        spacing_[std::size_t(a)] = field.spacing[std::size_t(a)];
        inverseSpacing_[std::size_t(a)] = 1.0 / field.spacing[std::size_t(a)];
        bounds_.lo[a] = field.origin[std::size_t(a)];
        bounds_.hi[a] = field.origin[std::size_t(a)] + field.spacing[std::size_t(a)] * (ax.size - 1);
    }
    stride_.resize(std::size_t(J_ + 1));
    cells_.resize(std::size_t(J_ + 1));
    refines_.resize(std::size_t(J_ + 1));
    levelStep_.resize(std::size_t(J_ + 1));
    inverseStride_.resize(std::size_t(J_ + 1));
    for (int j = 0; j <= J_; ++j) {
        double step = INFINITY;
        for (int a = 0; a < 3; ++a) {
            stride_[std::size_t(j)][std::size_t(a)] = g.stride(a, j);
            cells_[std::size_t(j)][std::size_t(a)] = extent_[std::size_t(a)] / g.stride(a, j);
            refines_[std::size_t(j)][std::size_t(a)] = g.refines(a, j);
            inverseStride_[std::size_t(j)][std::size_t(a)] = 1.0 / g.stride(a, j);  // a power of two: exact
            step = std::min(step, g.stride(a, j) * spacing_[std::size_t(a)]);
        }
        levelStep_[std::size_t(j)] = step;
    }
    auto cellLinear = [&](int j, std::int64_t cx, std::int64_t cy, std::int64_t cz) {
        const auto& n = cells_[std::size_t(j)];
        return std::uint64_t(cx + n[0] * (cy + std::int64_t(n[1]) * cz));
    };

    // Leaves, and per level the cells that are leaves / have finer leaves.
    levelOffset_ = tree.levelOffset;
    const std::int64_t nleaves = tree.leafCount();
    leaves_.resize(std::size_t(nleaves));
    leafCells_.resize(std::size_t(J_ + 1));
    for (int j = 0; j <= J_; ++j) {
        const std::int64_t off = levelOffset_[std::size_t(j)], n = levelOffset_[std::size_t(j + 1)] - off;
        // The tree sorts a level's leaves by linear corner index (z, y, x
        // lexicographic), which orders their cell indices the same way: the
        // keys come sorted and a cell's rank is its leaf's place in the level.
        std::vector<std::uint64_t> cellKeys(static_cast<std::size_t>(n));
        parallelForRange(0, n, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
                const std::int64_t t = off + i;
                int x, y, z;
                g.unlinear(std::int64_t(tree.corner[std::size_t(t)]), x, y, z);
                Leaf& L = leaves_[std::size_t(t)];
                L.lo[0] = x;
                L.lo[1] = y;
                L.lo[2] = z;
                L.level = std::uint8_t(j);
                L.hanging = 0;
                L.firstTerm = 0;
                L.termCount = 0;
                const auto& s = stride_[std::size_t(j)];
                cellKeys[std::size_t(i)] = cellLinear(j, x / s[0], y / s[1], z / s[2]);
            }
        }, 4096);
        if (std::adjacent_find(cellKeys.begin(), cellKeys.end(), std::greater_equal<std::uint64_t>()) != cellKeys.end())
            throw InputError("AMR sampler: the leaves of level " + std::to_string(j) + " are not sorted and unique");
        leafCells_[std::size_t(j)] = KeyIndex(std::move(cellKeys));
    }
    // Split cells, finest first: the parents of the next level's leaves and
    // of its split cells.
    split_.resize(std::size_t(J_ + 1));
    for (int j = J_ - 1; j >= 0; --j) {
        const auto& sc = stride_[std::size_t(j)];
        const auto& sf = stride_[std::size_t(j + 1)];
        const auto& nf = cells_[std::size_t(j + 1)];
        const std::vector<std::uint64_t>& fineLeaves = leafCells_[std::size_t(j + 1)].keys();
        const std::vector<std::uint64_t>& fineSplit = split_[std::size_t(j + 1)].keys();
        const std::int64_t na = std::int64_t(fineLeaves.size()), nb = std::int64_t(fineSplit.size());
        split_[std::size_t(j)] = KeyIndex(collectKeys(na + nb, [&](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
            for (std::int64_t i = b; i < e; ++i) {
                std::uint64_t k = i < na ? fineLeaves[std::size_t(i)] : fineSplit[std::size_t(i - na)];
                const std::int64_t cx = std::int64_t(k % std::uint64_t(nf[0]));
                k /= std::uint64_t(nf[0]);
                const std::int64_t cy = std::int64_t(k % std::uint64_t(nf[1])), cz = std::int64_t(k / std::uint64_t(nf[1]));
                const std::uint64_t parent = cellLinear(j, cx * sf[0] / sc[0], cy * sf[1] / sc[1], cz * sf[2] / sc[2]);
                if (out.empty() || out.back() != parent) out.push_back(parent);  // siblings are often adjacent
            }
        }));
    }
    // The top table (see the header): leaves of levels <= topLevel_ fill the cells they cover.
    {
        const std::int64_t budget = std::max<std::int64_t>(4096, 2 * nleaves);
        topLevel_ = 0;
        auto cellsOf = [&](int j) { return std::int64_t(cells_[std::size_t(j)][0]) * cells_[std::size_t(j)][1] * cells_[std::size_t(j)][2]; };
        while (topLevel_ < J_ && cellsOf(topLevel_ + 1) <= budget) ++topLevel_;
        if (nleaves < std::numeric_limits<std::int32_t>::max()) {
            top_.assign(std::size_t(cellsOf(topLevel_)), -1);
            const auto& st = stride_[std::size_t(topLevel_)];
            const auto& nt = cells_[std::size_t(topLevel_)];
            parallelFor(0, levelOffset_[std::size_t(topLevel_ + 1)], [&](std::int64_t t) {
                const Leaf& L = leaves_[std::size_t(t)];
                const auto& s = stride_[L.level];
                int c0[3], c1[3];
                for (int a = 0; a < 3; ++a) {
                    c0[a] = L.lo[a] / st[std::size_t(a)];
                    c1[a] = (L.lo[a] + s[std::size_t(a)]) / st[std::size_t(a)];
                }
                for (int z = c0[2]; z < c1[2]; ++z)
                    for (int y = c0[1]; y < c1[1]; ++y)
                        for (int x = c0[0]; x < c1[0]; ++x)
                            top_[std::size_t(x + std::int64_t(nt[0]) * (y + std::int64_t(nt[1]) * z))] = std::int32_t(t);
            }, 256);
        }
    }
    // Macro cells: filled after the bounds (below); the level here.
    {
        const std::int64_t budget = std::max<std::int64_t>(512, nleaves / 8);
        macroLevel_ = 0;
        auto cellsOf = [&](int j) { return std::int64_t(cells_[std::size_t(j)][0]) * cells_[std::size_t(j)][1] * cells_[std::size_t(j)][2]; };
        while (macroLevel_ < J_ && cellsOf(macroLevel_ + 1) <= budget) ++macroLevel_;
    }
    progress(15);

    // The node registry: every corner of every (uncropped) leaf, periodic
    // coordinates wrapped, keyed by the padded fine index.
    // One corner at a time: each corner's keys mostly ascend with the leaves.
    nodeIndex_ = KeyIndex(collectKeys(nleaves, [&](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
        out.reserve(std::size_t(8 * (e - b)));
        for (int c = 0; c < 8; ++c)
            for (std::int64_t t = b; t < e; ++t) {
                const Leaf& L = leaves_[std::size_t(t)];
                const auto& s = stride_[L.level];
                int p[3];
                for (int a = 0; a < 3; ++a) {
                    p[a] = L.lo[a] + (((c >> a) & 1) ? s[std::size_t(a)] : 0);
                    if (periodic_[std::size_t(a)] && p[a] == extent_[std::size_t(a)]) p[a] = 0;
                }
                out.push_back(std::uint64_t(g.linear(p[0], p[1], p[2])));
            }
    }));
    const std::vector<std::uint64_t>& keys = nodeIndex_.keys();
    progress(25);

    // Values: the AMR node's where the point is one (a periodic 0 plane may be
    // a node only as its duplicate at paddedSize), else the field's.
    const std::int64_t nnodes = std::int64_t(keys.size());
    nodeValue_.assign(std::size_t(nnodes), 0.0);
    std::vector<std::uint8_t> missing(std::size_t(nnodes), 0);
    const std::array<int, 3> ndims = nodes.dims();
    parallelFor(0, nnodes, [&](std::int64_t n) {
        int p[3];
        g.unlinear(std::int64_t(keys[std::size_t(n)]), p[0], p[1], p[2]);
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside &= p[a] < ndims[std::size_t(a)];
        if (inside) {
            int alt[3], wrapAxes[3], nw = 0;
            for (int a = 0; a < 3; ++a)
                if (periodic_[std::size_t(a)] && p[a] == 0) wrapAxes[nw++] = a;
            for (int m = 0; m < (1 << nw); ++m) {
                for (int a = 0; a < 3; ++a) alt[a] = p[a];
                for (int q = 0; q < nw; ++q)
                    if ((m >> q) & 1) alt[wrapAxes[q]] = extent_[std::size_t(wrapAxes[q])];
                const std::int64_t i = nodes.find(nodes.key(alt[0], alt[1], alt[2]));
                if (i >= 0) {
                    nodeValue_[std::size_t(n)] = values[std::size_t(i)];
                    return;
                }
            }
        }
        missing[std::size_t(n)] = 1;
    }, 1 << 12);
    std::vector<std::int64_t> extra;
    for (std::int64_t n = 0; n < nnodes; ++n)
        if (missing[std::size_t(n)]) extra.push_back(n);
    extraNodes_ = std::int64_t(extra.size());
    if (!extra.empty()) {
        // The inverse transform up to the finest level whose grid is no
        // larger than a few times what the sampler holds: J-1 on inputs whose
        // nodes fill a good part of the grid, coarser on sparse ones, where a
        // dense level J-1 would follow the fine grid. Every level gives the
        // same values, to round-off.
        EvaluateOptions eo;
        const std::int64_t budget = 8 * (nnodes + nleaves);
        eo.coarseLevel = std::max(J_ - 1, 0);
        while (eo.coarseLevel > 0 && g.levelCount(eo.coarseLevel) > budget) --eo.coarseLevel;
        const FieldEvaluator evaluator(field, eo);
        parallelFor(0, std::int64_t(extra.size()), [&](std::int64_t i) {
            const std::int64_t n = extra[std::size_t(i)];
            int p[3];
            g.unlinear(std::int64_t(keys[std::size_t(n)]), p[0], p[1], p[2]);
            nodeValue_[std::size_t(n)] = evaluator.at(p[0], p[1], p[2]);
        }, 64);
    }
    progress(60);

    // Hierarchical surpluses: value less the mean of the parents.
    surplus_.assign(std::size_t(nnodes), 0.0);
    std::atomic<bool> orphan{false};
    parallelFor(0, nnodes, [&](std::int64_t n) {
        int p[3];
        g.unlinear(std::int64_t(keys[std::size_t(n)]), p[0], p[1], p[2]);
        const int l = g.pointLevel(p[0], p[1], p[2]);
        if (l == 0) {
            surplus_[std::size_t(n)] = nodeValue_[std::size_t(n)];
            return;
        }
        const int fam = g.family(p[0], p[1], p[2]);
        int odd[3], k = 0;
        for (int a = 0; a < 3; ++a)
            if ((fam >> a) & 1) odd[k++] = a;
        double sum = 0;
        for (int m = 0; m < (1 << k); ++m) {
            std::int64_t q[3] = {p[0], p[1], p[2]};
            for (int i = 0; i < k; ++i) {
                const int a = odd[i];
                q[a] += ((m >> i) & 1) ? stride_[std::size_t(l)][std::size_t(a)] : -stride_[std::size_t(l)][std::size_t(a)];
            }
            const std::int64_t r = nodeIndex(q[0], q[1], q[2]);
            if (r < 0) {
                orphan = true;
                return;
            }
            sum += nodeValue_[std::size_t(r)];
        }
        surplus_[std::size_t(n)] = nodeValue_[std::size_t(n)] - sum / double(1 << k);
    }, 1 << 12);
    if (orphan) throw RuntimeError("AMR sampler: a node's parent is not a leaf corner (the tree does not tile the grid)");
    progress(80);

    // Leaf corner values; hanging nodes exist on a leaf's boundary exactly
    // when a same-level neighbour across a face or an edge has finer leaves.
    std::atomic<std::int64_t> hanging{0};
    parallelForRange(0, nleaves, [&](std::int64_t b, std::int64_t e) {
        std::int64_t h = 0;
        for (std::int64_t t = b; t < e; ++t) {
            Leaf& L = leaves_[std::size_t(t)];
            const int j = L.level;
            const auto& s = stride_[std::size_t(j)];
            for (int c = 0; c < 8; ++c)
                L.v[c] = nodeValue_[std::size_t(nodeIndex(L.lo[0] + ((c & 1) ? s[0] : 0), L.lo[1] + ((c & 2) ? s[1] : 0),
                                                          L.lo[2] + ((c & 4) ? s[2] : 0)))];
            if (!opt.conforming || j == J_) continue;
            const auto& n = cells_[std::size_t(j)];
            const std::int64_t cell[3] = {L.lo[0] / s[0], L.lo[1] / s[1], L.lo[2] / s[2]};
            bool found = false;
            for (int dz = -1; dz <= 1 && !found; ++dz)
                for (int dy = -1; dy <= 1 && !found; ++dy)
                    for (int dx = -1; dx <= 1 && !found; ++dx) {
                        const int d[3] = {dx, dy, dz};
                        const int nz = (dx != 0) + (dy != 0) + (dz != 0);
                        if (nz == 0 || nz == 3) continue;  // itself, or a corner neighbour (shares no hanging node)
                        std::int64_t q[3];
                        bool ok = true;
                        for (int a = 0; a < 3; ++a) {
                            q[a] = cell[a] + d[a];
                            if (q[a] < 0 || q[a] >= n[std::size_t(a)]) {
                                if (!periodic_[std::size_t(a)]) ok = false;
                                q[a] = (q[a] + n[std::size_t(a)]) % n[std::size_t(a)];
                            }
                        }
                        if (!ok) continue;
                        if (split_[std::size_t(j)].contains(cellLinear(j, q[0], q[1], q[2]))) found = true;
                    }
            if (found) {
                L.hanging = 1;
                ++h;
            }
        }
        hanging += h;
    }, 2048);
    hangingLeaves_ = hanging;
    progress(85);

    // Per leaf: the hanging nodes' hats (two passes: count, then fill at the
    // prefix offsets, so the order is the leaves' whatever the threads) and
    // the bounds of the interpolant: a convex combination of the corner and
    // hanging-node values (every finer grid point's value is a node's or the
    // mean of its parents').
    std::vector<std::int64_t> termCount(std::size_t(nleaves), 0);
    parallelFor(0, nleaves, [&](std::int64_t t) {
        const Leaf& L = leaves_[std::size_t(t)];
        if (!L.hanging) return;
        std::int64_t c = 0;
        forEachHangingNode(L, [&](const std::int64_t*, int, std::int64_t) { ++c; });
        termCount[std::size_t(t)] = c;
    }, 256);
    std::int64_t totalTerms = 0;
    for (std::int64_t t = 0; t < nleaves; ++t) {
        Leaf& L = leaves_[std::size_t(t)];
        L.firstTerm = totalTerms;
        L.termCount = std::int32_t(termCount[std::size_t(t)]);
        totalTerms += termCount[std::size_t(t)];
    }
    std::vector<std::int64_t>().swap(termCount);
    terms_.resize(std::size_t(totalTerms));
    parallelFor(0, nleaves, [&](std::int64_t t) {
        Leaf& L = leaves_[std::size_t(t)];
        double mn = L.v[0], mx = L.v[0];
        for (int c = 1; c < 8; ++c) {
            mn = std::min(mn, L.v[c]);
            mx = std::max(mx, L.v[c]);
        }
        std::int64_t k = L.firstTerm;
        if (L.hanging)
            forEachHangingNode(L, [&](const std::int64_t* p, int level, std::int64_t r) {
                HangingTerm& h = terms_[std::size_t(k++)];
                for (int a = 0; a < 3; ++a) h.centre[a] = std::int32_t(p[a]);
                h.level = level;
                h.surplus = surplus_[std::size_t(r)];
                mn = std::min(mn, nodeValue_[std::size_t(r)]);
                mx = std::max(mx, nodeValue_[std::size_t(r)]);
            });
        L.minValue = mn;
        L.maxValue = mx;
    }, 256);
    {
        // Leaves in index order (deterministic): a leaf of level <= macroLevel_
        // fills the macro cells it covers, a finer one its macro cell.
        const auto& sm = stride_[std::size_t(macroLevel_)];
        const auto& nm = cells_[std::size_t(macroLevel_)];
        const std::size_t count = std::size_t(nm[0]) * std::size_t(nm[1]) * std::size_t(nm[2]);
        macroLeafLevel_.assign(count, std::int8_t(-2));  // -2: no leaf yet
        macroBounds_.assign(count, {INFINITY, -INFINITY});
        for (std::int64_t t = 0; t < nleaves; ++t) {
            const Leaf& L = leaves_[std::size_t(t)];
            const auto& s = stride_[L.level];
            int c0[3], c1[3];
            for (int a = 0; a < 3; ++a) {
                c0[a] = L.lo[a] / sm[std::size_t(a)];
                c1[a] = std::max(c0[a] + 1, (L.lo[a] + s[std::size_t(a)]) / sm[std::size_t(a)]);
            }
            for (int z = c0[2]; z < c1[2]; ++z)
                for (int y = c0[1]; y < c1[1]; ++y)
                    for (int x = c0[0]; x < c1[0]; ++x) {
                        const std::size_t m = std::size_t(x + std::int64_t(nm[0]) * (y + std::int64_t(nm[1]) * z));
                        std::int8_t& lev = macroLeafLevel_[m];
                        lev = lev == -2 ? std::int8_t(L.level) : lev == std::int8_t(L.level) ? lev : std::int8_t(-1);
                        macroBounds_[m][0] = std::min(macroBounds_[m][0], L.minValue);
                        macroBounds_[m][1] = std::max(macroBounds_[m][1], L.maxValue);
                    }
        }
        // Coarser blocks over the macro cells (up to kEmptyLevels levels up):
        // the bounds of the macro cells they hold, so that march() crosses
        // large empty regions at once.
        const std::size_t levels = std::size_t(std::min(kEmptyLevels, macroLevel_));
        coarseBounds_.assign(levels, {});
        for (std::size_t q = 0; q < levels; ++q) {
            const int j = macroLevel_ - 1 - int(q);
            const auto& sj = stride_[std::size_t(j)];
            const auto& nj = cells_[std::size_t(j)];
            auto& cb = coarseBounds_[q];
            cb.assign(std::size_t(nj[0]) * std::size_t(nj[1]) * std::size_t(nj[2]), {INFINITY, -INFINITY});
            for (int z = 0; z < nm[2]; ++z)
                for (int y = 0; y < nm[1]; ++y)
                    for (int x = 0; x < nm[0]; ++x) {
                        const auto& b = macroBounds_[std::size_t(x + std::int64_t(nm[0]) * (y + std::int64_t(nm[1]) * z))];
                        const std::int64_t cx = std::int64_t(x) * sm[0] / sj[0], cy = std::int64_t(y) * sm[1] / sj[1],
                                           cz = std::int64_t(z) * sm[2] / sj[2];
                        auto& c = cb[std::size_t(cx + std::int64_t(nj[0]) * (cy + std::int64_t(nj[1]) * cz))];
                        c[0] = std::min(c[0], b[0]);
                        c[1] = std::max(c[1], b[1]);
                    }
        }
    }
    // From here on the registries are only looked up.
    nodeIndex_.dropKeys();
    for (KeyIndex& k : leafCells_) k.dropKeys();
    for (KeyIndex& k : split_) k.dropKeys();
    progress(100);
}

std::int64_t AmrSampler::nodeIndex(std::int64_t x, std::int64_t y, std::int64_t z) const {
    std::int64_t p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
        const std::int64_t e = extent_[std::size_t(a)];
        if (periodic_[std::size_t(a)]) p[a] = ((p[a] % e) + e) % e;
        else if (p[a] < 0 || p[a] > e) return -1;
    }
    return nodeIndex_.find(std::uint64_t(grid_.linear(int(p[0]), int(p[1]), int(p[2]))));
}

std::uint64_t AmrSampler::cellKey(const double u[3], int j) const {
    const auto& n = cells_[std::size_t(j)];
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a)
        c[a] = std::clamp<std::int64_t>(cellOf(u[a], inverseStride_[std::size_t(j)][std::size_t(a)]), 0, n[std::size_t(a)] - 1);
    return std::uint64_t(c[0] + n[0] * (c[1] + std::int64_t(n[1]) * c[2]));
}

std::int64_t AmrSampler::topLeaf(const double u[3]) const {
    if (top_.empty()) return -2;
    return top_[std::size_t(cellKey(u, topLevel_))];
}

std::int64_t AmrSampler::locate(const double u[3], SampleCounters* counters) const {
    if (counters) ++counters->termsVisited;
    const std::int64_t t = topLeaf(u);
    if (t >= 0) return t;
    const int j0 = t == -1 ? topLevel_ + 1 : 0;  // split in the top table: a finer leaf
    for (int j = j0;; ++j) {
        const std::uint64_t k = cellKey(u, j);
        if (j == J_ || !split_[std::size_t(j)].contains(k)) return levelOffset_[std::size_t(j)] + leafCells_[std::size_t(j)].find(k);
    }
}

template <class Emit>
void AmrSampler::forEachHangingNode(const Leaf& L, Emit&& emit) const {
    // Level by level, the grid points on the leaf's boundary that are nodes of
    // that level. A level with none ends the search: a boundary node's parents
    // include one of the level below on the same face or edge (they are nodes).
    const int j = L.level;
    const auto& s = stride_[std::size_t(j)];
    for (int jj = j + 1; jj <= J_; ++jj) {
        const auto& sj = stride_[std::size_t(jj)];
        const auto& ref = refines_[std::size_t(jj)];
        const int n[3] = {s[0] / sj[0], s[1] / sj[1], s[2] / sj[2]};
        bool found = false;
        for (int mz = 0; mz <= n[2]; ++mz)
            for (int my = 0; my <= n[1]; ++my) {
                const bool face = mz == 0 || mz == n[2] || my == 0 || my == n[1];
                const int dx = face ? 1 : n[0];
                for (int mx = 0; mx <= n[0]; mx += dx) {
                    const int m[3] = {mx, my, mz};
                    std::int64_t p[3];
                    bool odd = false;
                    for (int a = 0; a < 3; ++a) {
                        p[a] = L.lo[a] + std::int64_t(m[a]) * sj[std::size_t(a)];
                        odd |= ref[std::size_t(a)] && ((p[a] / sj[std::size_t(a)]) & 1);
                    }
                    if (!odd) continue;
                    const std::int64_t r = nodeIndex(p[0], p[1], p[2]);
                    if (r < 0) continue;
                    found = true;
                    emit(p, jj, r);
                }
            }
        if (!found) break;
    }
}

std::int64_t AmrSampler::locateCached(const double u[3], SampleCounters* counters) const {
    struct Cache {
        std::uint64_t owner = 0;
        std::int64_t leaf = -1;
        double lo[3], hi[3];
    };
    thread_local Cache cache;
    if (cache.owner == id_) {
        bool in = true;
        for (int a = 0; a < 3; ++a)
            in &= u[a] >= cache.lo[a] &&
                  (u[a] < cache.hi[a] || (u[a] == cache.hi[a] && cache.hi[a] == double(extent_[std::size_t(a)])));
        if (in) return cache.leaf;
    }
    const std::int64_t t = locate(u, counters);
    const Leaf& L = leaves_[std::size_t(t)];
    const auto& s = stride_[L.level];
    cache.owner = id_;
    cache.leaf = t;
    for (int a = 0; a < 3; ++a) {
        cache.lo[a] = L.lo[a];
        cache.hi[a] = double(L.lo[a]) + s[std::size_t(a)];
    }
    return t;
}

namespace {
/// The trilinear interpolant of a leaf's corner values @p v (x fastest) at
/// local coordinates @p t in [0, 1]^3.
inline double leafTrilinear(const double* v, const double t[3]) {
    const double c00 = v[0] + t[0] * (v[1] - v[0]);
    const double c10 = v[2] + t[0] * (v[3] - v[2]);
    const double c01 = v[4] + t[0] * (v[5] - v[4]);
    const double c11 = v[6] + t[0] * (v[7] - v[6]);
    const double c0 = c00 + t[1] * (c10 - c00);
    const double c1 = c01 + t[1] * (c11 - c01);
    return c0 + t[2] * (c1 - c0);
}
}  // namespace

double AmrSampler::evaluate(const Leaf& L, const double u[3], SampleCounters* counters) const {
    const int j = L.level;
    const auto& s = stride_[std::size_t(j)];
    const auto& is = inverseStride_[std::size_t(j)];  // powers of two: the product is the quotient, bit for bit
    double t[3], uc[3];
    for (int a = 0; a < 3; ++a) {
        t[a] = std::clamp((u[a] - L.lo[a]) * is[std::size_t(a)], 0.0, 1.0);
        uc[a] = L.lo[a] + t[a] * s[std::size_t(a)];
    }
    double f = leafTrilinear(L.v, t);
    if (L.termCount == 0) return f;
    // The hats of the leaf's hanging nodes (most are 0 away from the faces).
    const HangingTerm* h = terms_.data() + L.firstTerm;
    std::int64_t terms = 0;
    double acc = 0.0;
    for (std::int32_t i = 0; i < L.termCount; ++i) {
        const double* inv = inverseStride_[std::size_t(h[i].level)].data();
        const double wx = 1.0 - std::abs(uc[0] - double(h[i].centre[0])) * inv[0];
        const double wy = 1.0 - std::abs(uc[1] - double(h[i].centre[1])) * inv[1];
        const double wz = 1.0 - std::abs(uc[2] - double(h[i].centre[2])) * inv[2];
        if (wx > 0 && wy > 0 && wz > 0) {
            acc += (wx * wy * wz) * h[i].surplus;
            ++terms;
        }
    }
    if (counters) counters->termsSummed += terms;
    return f + acc;
}

double AmrSampler::evaluateByLookup(const Leaf& L, const double u[3]) const {
    SampleCounters* counters = nullptr;
    const int j = L.level;
    const auto& s = stride_[std::size_t(j)];
    double t[3];
    for (int a = 0; a < 3; ++a) t[a] = std::clamp((u[a] - L.lo[a]) / s[std::size_t(a)], 0.0, 1.0);
    double f = leafTrilinear(L.v, t);
    if (!L.hanging) return f;

    // Hats of the hanging nodes: level by level, the level-j' grid points
    // around u that lie on the leaf's boundary and are nodes of level j'.
    std::int64_t terms = 0;
    double uc[3];
    for (int a = 0; a < 3; ++a) uc[a] = L.lo[a] + t[a] * s[std::size_t(a)];
    for (int jj = j + 1; jj <= J_; ++jj) {
        const auto& sj = stride_[std::size_t(jj)];
        const auto& ref = refines_[std::size_t(jj)];
        std::int64_t p0[3];
        double w1[3];
        bool lo0[3], hi1[3], near = false;
        for (int a = 0; a < 3; ++a) {
            const int sa = sj[std::size_t(a)], hi = L.lo[a] + s[std::size_t(a)];
            std::int64_t q = L.lo[a] + std::int64_t(std::floor((uc[a] - L.lo[a]) / sa)) * sa;
            q = std::clamp<std::int64_t>(q, L.lo[a], hi - sa);
            p0[a] = q;
            w1[a] = (uc[a] - double(q)) / sa;
            lo0[a] = q == L.lo[a];
            hi1[a] = q + sa == hi;
            near |= lo0[a] || hi1[a];
        }
        if (!near) break;  // farther than one level-j' spacing from every face: so for finer levels too
        for (int c = 0; c < 8; ++c) {
            bool boundary = false, odd = false;
            double w = 1;
            std::int64_t p[3];
            for (int a = 0; a < 3; ++a) {
                const bool up = (c >> a) & 1;
                p[a] = p0[a] + (up ? sj[std::size_t(a)] : 0);
                w *= up ? w1[a] : 1.0 - w1[a];
                boundary |= up ? hi1[a] : lo0[a];
                odd |= ref[std::size_t(a)] && ((p[a] / sj[std::size_t(a)]) & 1);
            }
            if (!boundary || !odd || w == 0.0) continue;
            const std::int64_t r = nodeIndex(p[0], p[1], p[2]);
            if (r < 0) continue;
            f += w * surplus_[std::size_t(r)];
            ++terms;
        }
    }
    if (counters) counters->termsSummed += terms;
    return f;
}

double AmrSampler::valueAtFine(const std::array<double, 3>& uin) const {
    double u[3];
    for (int a = 0; a < 3; ++a) u[a] = std::clamp(uin[std::size_t(a)], 0.0, double(extent_[std::size_t(a)]));
    return evaluate(leaves_[std::size_t(locate(u, nullptr))], u, nullptr);
}

double AmrSampler::valueAtFineByLookup(const std::array<double, 3>& uin) const {
    double u[3];
    for (int a = 0; a < 3; ++a) u[a] = std::clamp(uin[std::size_t(a)], 0.0, double(extent_[std::size_t(a)]));
    return evaluateByLookup(leaves_[std::size_t(locate(u, nullptr))], u);
}

void AmrSampler::leafBoundsAtFine(const std::array<double, 3>& uin, double& lo, double& hi) const {
    double u[3];
    for (int a = 0; a < 3; ++a) u[a] = std::clamp(uin[std::size_t(a)], 0.0, double(extent_[std::size_t(a)]));
    const Leaf& L = leaves_[std::size_t(locate(u, nullptr))];
    lo = L.minValue;
    hi = L.maxValue;
}

std::int64_t AmrSampler::macroCell(const double u[3]) const {
    std::int64_t c[3];
    return macroCell(u, c);
}

std::int64_t AmrSampler::macroCell(const double u[3], std::int64_t c[3]) const {
    const auto& n = cells_[std::size_t(macroLevel_)];
    for (int a = 0; a < 3; ++a)
        c[a] = std::clamp<std::int64_t>(cellOf(u[a], inverseStride_[std::size_t(macroLevel_)][std::size_t(a)]), 0, n[std::size_t(a)] - 1);
    return c[0] + n[0] * (c[1] + std::int64_t(n[1]) * c[2]);
}

std::int64_t AmrSampler::uniformMacroCells() const {
    return std::int64_t(std::count_if(macroLeafLevel_.begin(), macroLeafLevel_.end(), [](std::int8_t l) { return l >= 0; }));
}

bool AmrSampler::boxInterval(const RayContext& ctx, double t, const std::int64_t lo[3], const int size[3], double& enter,
                             double& exit) const {
    const Vec3 p = ctx.ray.at(t);
    enter = -INFINITY;
    exit = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double wlo = origin_[std::size_t(a)] + spacing_[std::size_t(a)] * double(lo[a]);
        const double whi = origin_[std::size_t(a)] + spacing_[std::size_t(a)] * double(lo[a] + size[a]);
        const double d = ctx.ray.direction[a];
        if (d == 0) {
            if (!(p[a] > wlo && p[a] < whi)) return false;
            continue;
        }
        const double ta = (wlo - ctx.ray.origin[a]) / d, tb = (whi - ctx.ray.origin[a]) / d;
        enter = std::max(enter, std::min(ta, tb));
        exit = std::min(exit, std::max(ta, tb));
    }
    // Strictly inside, by more than round-off: every sample point there is in this box.
    const double margin = 1e-7 * levelStep_.back();
    enter += margin;
    exit -= margin;
    return enter < t && t < exit;
}

bool AmrSampler::valueRegion(const RayContext& ctx, double t, const TransferLookup& tf, ValueRegion& reg) const {
    const Vec3 p = ctx.ray.at(t);
    double u[3];
    for (int a = 0; a < 3; ++a) {
        u[a] = (p[a] - origin_[std::size_t(a)]) * inverseSpacing_[std::size_t(a)];
        if (!(u[a] > 0 && u[a] < double(extent_[std::size_t(a)]))) return false;
    }
    // An empty macro cell at once, else the leaf.
    const std::int64_t m = macroCell(u);
    const auto& mb = macroBounds_[std::size_t(m)];
    if (tf.zeroOver(mb[0], mb[1])) {
        const auto& sm = stride_[std::size_t(macroLevel_)];
        const auto& nm = cells_[std::size_t(macroLevel_)];
        const std::int64_t lo[3] = {(m % nm[0]) * sm[0], ((m / nm[0]) % nm[1]) * sm[1], (m / (std::int64_t(nm[0]) * nm[1])) * sm[2]};
        const int size[3] = {sm[0], sm[1], sm[2]};
        if (boxInterval(ctx, t, lo, size, reg.enter, reg.exit)) {
            reg.lo = mb[0];
            reg.hi = mb[1];
            return true;
        }
    }
    const Leaf& L = leaves_[std::size_t(locateCached(u, nullptr))];
    const auto& s = stride_[L.level];
    const std::int64_t lo[3] = {L.lo[0], L.lo[1], L.lo[2]};
    const int size[3] = {s[0], s[1], s[2]};
    if (!boxInterval(ctx, t, lo, size, reg.enter, reg.exit)) return false;
    reg.lo = L.minValue;
    reg.hi = L.maxValue;
    return true;
}

double AmrSampler::value(Vec3 p) const {
    std::array<double, 3> u;
    for (int a = 0; a < 3; ++a)
        u[std::size_t(a)] = (std::clamp(p[a], bounds_.lo[a], bounds_.hi[a]) - origin_[std::size_t(a)]) * inverseSpacing_[std::size_t(a)];
    return valueAtFine(u);
}

double AmrSampler::macroExit(const RayContext& ctx, const std::int64_t c[3], double t) const {
    // One level throughout: the spans of its leaves would merge; its faces are theirs.
    return cellExit(ctx, macroLevel_, c, t);
}

double AmrSampler::cellExit(const RayContext& ctx, int level, const std::int64_t c[3], double t) const {
    const auto& sm = stride_[std::size_t(level)];
    double exit = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double d = ctx.ray.direction[a];
        if (d == 0) continue;
        const double face = origin_[std::size_t(a)] + spacing_[std::size_t(a)] * double(c[a] * sm[std::size_t(a)] + (d > 0 ? sm[std::size_t(a)] : 0));
        exit = std::min(exit, (face - ctx.ray.origin[a]) / d);
    }
    const double minAdvance = kNudge * levelStep_.back();
    if (!(exit > t + minAdvance)) exit = t + minAdvance;
    return exit;
}

double AmrSampler::leafExit(const RayContext& ctx, const Leaf& L, double t) const {
    const auto& s = stride_[L.level];
    double exit = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double d = ctx.ray.direction[a];
        if (d == 0) continue;
        const double face = origin_[std::size_t(a)] + spacing_[std::size_t(a)] * (L.lo[a] + (d > 0 ? s[std::size_t(a)] : 0));
        exit = std::min(exit, (face - ctx.ray.origin[a]) / d);
    }
    const double minAdvance = kNudge * levelStep_.back();
    if (!(exit > t + minAdvance)) exit = t + minAdvance;
    return exit;
}

void AmrSampler::spanPoint(const RayContext& ctx, double t, double u[3]) const {
    const Vec3 p = ctx.ray.at(t);
    for (int a = 0; a < 3; ++a) {
        const double d = ctx.ray.direction[a];
        u[a] = (p[a] - origin_[std::size_t(a)]) * inverseSpacing_[std::size_t(a)] + (d > 0 ? kNudge : d < 0 ? -kNudge : 0.0);
        u[a] = std::clamp(u[a], 0.0, double(extent_[std::size_t(a)]));
    }
}

Span AmrSampler::span(const RayContext& ctx, double t) const {
    double u[3];
    spanPoint(ctx, t, u);
    std::int64_t c[3];
    const std::int64_t m = macroCell(u, c);
    if (macroLeafLevel_[std::size_t(m)] >= 0) return {macroExit(ctx, c, t), levelStep_[std::size_t(macroLeafLevel_[std::size_t(m)])]};
    const Leaf& L = leaves_[std::size_t(locateCached(u, nullptr))];
    return {leafExit(ctx, L, t), levelStep_[L.level]};
}

std::int64_t AmrSampler::locateNear(const double u[3], int& level, SampleCounters* counters) const {
    if (counters) ++counters->termsVisited;
    const std::int64_t t = topLeaf(u);
    if (t >= 0) {
        level = leaves_[std::size_t(t)].level;
        return t;
    }
    const int jmin = t == -1 ? topLevel_ + 1 : 0;  // split in the top table: a finer leaf
    // The leaf's cell at level j (clamped as the descent clamps: the same cell).
    auto key = [&](int j) { return cellKey(u, j); };
    // The leaves tile the domain, so the cell of level j around u is a leaf,
    // split (the leaf is finer) or inside a coarser leaf: start at the level
    // of the previous leaf (usually the answer, one look-up) and go down or up.
    const int j0 = std::clamp(level, jmin, J_);
    std::uint64_t k = key(j0);
    std::int64_t r = leafCells_[std::size_t(j0)].find(k);
    if (r >= 0) return levelOffset_[std::size_t(j0)] + r;
    if (j0 < J_ && split_[std::size_t(j0)].contains(k)) {
        for (int j = j0 + 1;; ++j) {
            k = key(j);
            if (j == J_ || !split_[std::size_t(j)].contains(k)) {
                level = j;
                return levelOffset_[std::size_t(j)] + leafCells_[std::size_t(j)].find(k);
            }
        }
    }
    for (int j = j0 - 1; j >= jmin; --j) {
        r = leafCells_[std::size_t(j)].find(key(j));
        if (r >= 0) {
            level = j;
            return levelOffset_[std::size_t(j)] + r;
        }
    }
    return locate(u, nullptr);  // not reached on a tree that tiles the grid
}

bool AmrSampler::march(const RayContext& ctx, double t0, double t1, const TransferLookup& tf, const MarchSettings& ms,
                       RayComposite& acc, SampleCounters& counters, MarchCounters& mc) const {
    // One merged span at a time, as castRay's generic loop: the spans (their
    // ends and steps exactly span()'s, the leaf found once per span), then the
    // span's samples, each in the leaf that holds its point (the box checked,
    // else the descent: the leaf sample() would use, so the same values).
    struct Seg {
        double end;
        std::int64_t id;  ///< >= 0 a leaf; < 0 a macro cell of one level, -1 - index
    };
    thread_local std::vector<Seg> segs;
    int spanLevel = 0, sampleLevel = 0;
    auto spanAt = [&](double t, Seg& seg) {
        double u[3];
        spanPoint(ctx, t, u);
        std::int64_t c[3];
        const std::int64_t m = macroCell(u, c);
        if (ms.emptyCuts) {
            // An empty macro cell: a span of its own (merged with empty ones that follow), whatever its leaves.
            const auto& mb = macroBounds_[std::size_t(m)];
            if (tf.zeroOver(mb[0], mb[1])) {
                // The coarsest empty block above it (its faces are macro cells' faces).
                int level = macroLevel_;
                std::int64_t cc[3] = {c[0], c[1], c[2]};
                for (std::size_t q = 0; q < coarseBounds_.size(); ++q) {
                    const int j = macroLevel_ - 1 - int(q);
                    const auto& sj = stride_[std::size_t(j)];
                    const auto& sm = stride_[std::size_t(macroLevel_)];
                    const auto& nj = cells_[std::size_t(j)];
                    std::int64_t cj[3];
                    for (int a = 0; a < 3; ++a) cj[a] = c[a] * sm[std::size_t(a)] / sj[std::size_t(a)];
                    const auto& b = coarseBounds_[q][std::size_t(cj[0] + nj[0] * (cj[1] + std::int64_t(nj[1]) * cj[2]))];
                    if (!tf.zeroOver(b[0], b[1])) break;
                    level = j;
                    for (int a = 0; a < 3; ++a) cc[a] = cj[a];
                }
                seg = {cellExit(ctx, level, cc, t), -1 - m};
                return -levelStep_.back();
            }
        }
        const int lev = macroLeafLevel_[std::size_t(m)];
        if (lev >= 0) {
            seg = {macroExit(ctx, c, t), -1 - m};
            return levelStep_[std::size_t(lev)];
        }
        const std::int64_t leaf = locateNear(u, spanLevel, &counters);
        const Leaf& L = leaves_[std::size_t(leaf)];
        seg = {leafExit(ctx, L, t), leaf};
        return levelStep_[L.level];
    };
    auto inBox = [&](const double u[3], const std::int32_t lo[3], const int size[3]) {
        bool in = true;
        for (int a = 0; a < 3; ++a) {
            const double hi = double(lo[a] + size[a]);
            in &= u[a] >= double(lo[a]) && (u[a] < hi || (u[a] == hi && hi == double(extent_[std::size_t(a)])));
        }
        return in;
    };
    const Leaf* cur = nullptr;  ///< the leaf of the last sample (nullptr: an empty macro cell)
    double boxLo[3] = {0, 0, 0}, boxHi[3] = {-1, -1, -1};
    bool curEmpty = false;
    // Where the ray leaves the current box, less a margin against round-off:
    // the points of later samples before it lie in the box (it is convex and
    // holds the last sample's point), so an empty box's samples are passed
    // over without computing their points.
    const double margin = 1e-7 * levelStep_.back();
    double boxExit = -INFINITY;
    auto setBoxExit = [&]() {
        double exit = INFINITY;
        for (int a = 0; a < 3; ++a) {
            const double d = ctx.ray.direction[a];
            if (d == 0) continue;
            const double face = origin_[std::size_t(a)] + spacing_[std::size_t(a)] * (d > 0 ? boxHi[a] : boxLo[a]);
            exit = std::min(exit, (face - ctx.ray.origin[a]) / d);
        }
        boxExit = exit - margin;
    };
    Seg pending{0, 0};
    double pendingAt = NAN, pendingStep = 0;
    double t = t0;
    while (t < t1) {
        Seg s;
        double step0;
        if (pendingAt == t) {
            s = pending;
            step0 = pendingStep;
        } else {
            step0 = spanAt(t, s);
        }
        pendingAt = NAN;
        segs.clear();
        segs.push_back(s);
        double end = std::min(s.end, t1);
        while (end < t1) {  // merge the following spans of the same step
            Seg nx;
            const double st = spanAt(end, nx);
            if (st != step0) {
                pending = nx;
                pendingAt = end;
                pendingStep = st;
                break;
            }
            segs.push_back(nx);
            end = std::min(nx.end, t1);
        }
        const double step = std::abs(step0) * ms.stepFactor;  // < 0: empty macro cells, at the finest step
        if (!(end > t)) end = std::min(t1, t + step);  // guard against a span that does not advance
        ++mc.spans;
        const double len = end - t;
        const std::int64_t n = std::max<std::int64_t>(1, std::int64_t(std::ceil(len / step - 1e-9)));
        if (step0 < 0 && ms.skip) {  // empty throughout: none of its samples (at the finest step, as without skipping) would add anything
            mc.skipped += n;
            t = end;
            continue;
        }
        const double d = len / double(n);
        const double base = t + 0.5 * d;
        std::size_t si = 0;
        for (std::int64_t k = 0; k < n; ++k) {
            const double tk = base + double(k) * d;
            if (curEmpty && tk < boxExit) {
                ++mc.skipped;
                continue;
            }
            while (si + 1 < segs.size() && !(tk < segs[si].end)) ++si;
            const Vec3 p = ctx.ray.at(tk);
            double u[3];
            bool inside = true;
            for (int a = 0; a < 3; ++a) {
                u[a] = std::clamp((p[a] - origin_[std::size_t(a)]) * inverseSpacing_[std::size_t(a)], 0.0,
                                  double(extent_[std::size_t(a)]));
                inside &= u[a] >= boxLo[a] && (u[a] < boxHi[a] || (u[a] == boxHi[a] && boxHi[a] == double(extent_[std::size_t(a)])));
            }
            if (!inside) {
                // The span's region first (an empty macro cell, or its leaf), else the descent.
                const std::int64_t id = segs[si].id;
                std::int64_t leaf = -1;
                bool found = false;
                if (id < 0) {
                    const std::int64_t m = -1 - id;
                    const auto& mb = macroBounds_[std::size_t(m)];
                    if (ms.skip && tf.zeroOver(mb[0], mb[1])) {
                        const auto& sm = stride_[std::size_t(macroLevel_)];
                        const auto& nm = cells_[std::size_t(macroLevel_)];
                        const std::int32_t lo[3] = {std::int32_t((m % nm[0]) * sm[0]), std::int32_t(((m / nm[0]) % nm[1]) * sm[1]),
                                                    std::int32_t((m / (std::int64_t(nm[0]) * nm[1])) * sm[2])};
                        const int size[3] = {sm[0], sm[1], sm[2]};
                        if (inBox(u, lo, size)) {
                            found = true;
                            cur = nullptr;
                            curEmpty = true;
                            for (int a = 0; a < 3; ++a) {
                                boxLo[a] = lo[a];
                                boxHi[a] = double(lo[a]) + size[a];
                            }
                            setBoxExit();
                        }
                    }
                } else {
                    const Leaf& L = leaves_[std::size_t(id)];
                    const auto& sz = stride_[L.level];
                    const int size[3] = {sz[0], sz[1], sz[2]};
                    if (inBox(u, L.lo, size)) leaf = id;
                }
                if (!found) {
                    if (leaf < 0) leaf = locateNear(u, sampleLevel, &counters);
                    cur = &leaves_[std::size_t(leaf)];
                    sampleLevel = cur->level;
                    const auto& sz = stride_[cur->level];
                    for (int a = 0; a < 3; ++a) {
                        boxLo[a] = cur->lo[a];
                        boxHi[a] = double(cur->lo[a]) + sz[std::size_t(a)];
                    }
                    curEmpty = ms.skip && tf.zeroOver(cur->minValue, cur->maxValue);
                    if (curEmpty) setBoxExit();
                }
            }
            if (curEmpty) {
                ++mc.skipped;
                continue;
            }
            const double v = evaluate(*cur, u, &counters);
            ++counters.samples;
            if (acc.add(v, d, tf, ms.minTransmittance)) {
                ++mc.terminated;
                return true;
            }
        }
        t = end;
    }
    return true;
}

void AmrSampler::sample(const RayContext& ctx, double t0, double dt, std::int64_t first, int n, double* values,
                        SampleCounters& counters) const {
    const Leaf* L = nullptr;
    double lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
    for (int i = 0; i < n; ++i) {
        const Vec3 p = ctx.ray.at(t0 + double(first + i) * dt);
        double u[3];
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
            u[a] = std::clamp((p[a] - origin_[std::size_t(a)]) * inverseSpacing_[std::size_t(a)], 0.0,
                              double(extent_[std::size_t(a)]));
            // Half-open, as the descent: a point's leaf does not depend on the previous sample's.
            inside &= u[a] >= lo[a] && (u[a] < hi[a] || (u[a] == hi[a] && hi[a] == double(extent_[std::size_t(a)])));
        }
        if (!inside) {
            L = &leaves_[std::size_t(locateCached(u, &counters))];
            const auto& s = stride_[L->level];
            for (int a = 0; a < 3; ++a) {
                lo[a] = L->lo[a];
                hi[a] = L->lo[a] + s[std::size_t(a)];
            }
        }
        values[i] = evaluate(*L, u, &counters);
    }
    counters.samples += n;
}

std::int64_t AmrSampler::bytes() const {
    std::int64_t b = std::int64_t(leaves_.size() * sizeof(Leaf)) + std::int64_t(terms_.size() * sizeof(HangingTerm)) +
                     std::int64_t(top_.size() * sizeof(std::int32_t)) +
                     std::int64_t(macroLeafLevel_.size() * (1 + sizeof(std::array<double, 2>))) +
                     [&] {
                         std::int64_t c = 0;
                         for (const auto& v : coarseBounds_) c += std::int64_t(v.size() * sizeof(std::array<double, 2>));
                         return c;
                     }() +
                     std::int64_t((nodeValue_.size() + surplus_.size()) * 8) +
                     nodeIndex_.bytes();
    for (const auto& v : split_) b += v.bytes();
    for (const auto& v : leafCells_) b += v.bytes();
    return b;
}

}  // namespace wavamr
