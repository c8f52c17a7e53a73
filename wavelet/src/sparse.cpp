#include "wavamr/wavelet/sparse.h"

#include <algorithm>

#include "sparse_util.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr {

using namespace sparse_detail;

namespace {

/// Levels of the points (1 byte each), in parallel.
std::vector<std::uint8_t> levelsOf(const GridHierarchy& g, const std::vector<std::uint64_t>& points) {
    std::vector<std::uint8_t> lv(points.size());
    parallelForRange(0, std::int64_t(points.size()), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t) {
            int x, y, z;
            g.unlinear(std::int64_t(points[std::size_t(t)]), x, y, z);
            lv[std::size_t(t)] = std::uint8_t(pointLevelOf(g, x, y, z));
        }
    }, 1 << 14);
    return lv;
}

void sortUnique(std::vector<std::uint64_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

std::vector<std::uint64_t> closeUnderStencils(const GridHierarchy& g, std::vector<std::uint64_t> points) {
    const int J = g.maxLevel();
    if (J == 0 || points.empty()) return {};
    const int order = g.order();

    // Input bucketed by level (level 0 dropped).
    std::vector<std::vector<std::uint64_t>> bucket(std::size_t(J + 1));
    {
        const std::vector<std::uint8_t> lv = levelsOf(g, points);
        std::vector<std::size_t> n(std::size_t(J + 1), 0);
        for (std::uint8_t l : lv) ++n[l];
        for (int j = 1; j <= J; ++j) bucket[std::size_t(j)].reserve(n[std::size_t(j)]);
        for (std::size_t t = 0; t < points.size(); ++t)
            if (lv[t]) bucket[lv[t]].push_back(points[t]);
        std::vector<std::uint64_t>().swap(points);
    }
    std::vector<KeySet> added(std::size_t(J + 1));
    std::vector<std::vector<std::uint64_t>> done(std::size_t(J + 1));

    // Fine to coarse: a level-j point's stencil lies on coarser levels, so one
    // descending pass closes the set (as closeMarks in threshold.cpp).
    for (int j = J; j >= 1; --j) {
        std::vector<std::uint64_t> set = std::move(bucket[std::size_t(j)]);
        {
            std::vector<std::uint64_t> more = added[std::size_t(j)].takeSorted();
            set.insert(set.end(), more.begin(), more.end());
        }
        sortUnique(set);
        if (j > 1) {
            const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
            const int sj[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
            const int sc[3] = {g.stride(0, j - 1), g.stride(1, j - 1), g.stride(2, j - 1)};
            const int nc[3] = {g.count(0, j - 1), g.count(1, j - 1), g.count(2, j - 1)};
            const bool per[3] = {g.axis(0).periodic, g.axis(1).periodic, g.axis(2).periodic};
            // Chunks generate their stencil points, deduplicated per chunk and
            // routed by level; batches bound the buffers held at once.
            const std::int64_t chunk = 1024, batch = 64;
            const std::int64_t nChunks = (std::int64_t(set.size()) + chunk - 1) / chunk;
            for (std::int64_t c0 = 0; c0 < nChunks; c0 += batch) {
                const std::int64_t c1 = std::min(nChunks, c0 + batch);
                std::vector<std::vector<std::vector<std::uint64_t>>> out(std::size_t(c1 - c0));
                parallelFor(c0, c1, [&](std::int64_t ci) {
                    auto& byLevel = out[std::size_t(ci - c0)];
                    byLevel.assign(std::size_t(j), {});
                    const std::size_t b = std::size_t(ci * chunk), e = std::min(set.size(), std::size_t((ci + 1) * chunk));
                    for (std::size_t t = b; t < e; ++t) {
                        int c[3];
                        g.unlinear(std::int64_t(set[t]), c[0], c[1], c[2]);
                        int list[3][6], lvl[3][6], len[3];
                        for (int a = 0; a < 3; ++a) {
                            if (!(r[a] && axisIndexLevel(g, a, c[a]) == j)) {
                                list[a][0] = c[a];
                                lvl[a][0] = axisIndexLevel(g, a, c[a]);
                                len[a] = 1;
                                continue;
                            }
                            const Stencil st = predictionStencil(order, nc[a], c[a] / sj[a] / 2, per[a]);
                            len[a] = st.size;
                            for (int q = 0; q < st.size; ++q) {
                                int i = st.start + q;
                                if (per[a]) i = ((i % nc[a]) + nc[a]) % nc[a];
                                list[a][q] = i * sc[a];
                                lvl[a][q] = axisIndexLevel(g, a, i * sc[a]);
                            }
                        }
                        for (int qz = 0; qz < len[2]; ++qz)
                            for (int qy = 0; qy < len[1]; ++qy)
                                for (int qx = 0; qx < len[0]; ++qx) {
                                    const int l = std::max({lvl[0][qx], lvl[1][qy], lvl[2][qz]});
                                    if (l == 0) continue;
                                    byLevel[std::size_t(l)].push_back(std::uint64_t(g.linear(list[0][qx], list[1][qy], list[2][qz])));
                                }
                    }
                    for (auto& v : byLevel) sortUnique(v);
                });
                for (auto& byLevel : out)
                    for (int l = 1; l < j; ++l)
                        for (std::uint64_t k : byLevel[std::size_t(l)]) added[std::size_t(l)].insert(k);
            }
        }
        done[std::size_t(j)] = std::move(set);
    }
    std::size_t total = 0;
    for (const auto& d : done) total += d.size();
    std::vector<std::uint64_t> result;
    result.reserve(total);
    for (auto& d : done) {
        result.insert(result.end(), d.begin(), d.end());
        std::vector<std::uint64_t>().swap(d);
    }
    std::sort(result.begin(), result.end());
    return result;
}

std::vector<std::uint64_t> sortToFieldOrder(const GridHierarchy& g, std::vector<std::uint64_t> points,
                                            std::vector<std::int64_t>& groupOffset) {
    const int J = g.maxLevel();
    const int groups = (J + 1) * 8;
    sortUnique(points);
    std::vector<std::uint8_t> group(points.size());
    parallelForRange(0, std::int64_t(points.size()), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t) {
            int c[3];
            g.unlinear(std::int64_t(points[std::size_t(t)]), c[0], c[1], c[2]);
            const int lv[3] = {axisIndexLevel(g, 0, c[0]), axisIndexLevel(g, 1, c[1]), axisIndexLevel(g, 2, c[2])};
            const int l = std::max({lv[0], lv[1], lv[2]});
            int f = 0;
            if (l > 0)
                for (int a = 0; a < 3; ++a)
                    if (lv[a] == l) f |= 1 << a;
            group[std::size_t(t)] = std::uint8_t(l * 8 + f);
        }
    }, 1 << 14);
    groupOffset.assign(std::size_t(groups + 1), 0);
    for (std::uint8_t gi : group)
        if (gi >= 8) ++groupOffset[std::size_t(gi) + 1];
    for (int gi = 0; gi < groups; ++gi) groupOffset[std::size_t(gi + 1)] += groupOffset[std::size_t(gi)];
    std::vector<std::uint64_t> out(std::size_t(groupOffset.back()));
    std::vector<std::int64_t> at(groupOffset.begin(), groupOffset.end() - 1);
    for (std::size_t t = 0; t < points.size(); ++t)
        if (group[t] >= 8) out[std::size_t(at[group[t]]++)] = points[t];
    return out;
}

}  // namespace wavamr
