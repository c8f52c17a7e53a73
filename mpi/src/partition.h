#pragma once
// The partition of a WABBIT file's blocks (or an AMR tree's leaves) among MPI ranks: blocks in Morton
// (Z-curve) order of their lower corner on the fine index space, which is the
// depth-first order of the tree's leaves, cut into P contiguous runs of equal
// work (work of a block: its cells; all blocks of a file have the same count,
// so the runs differ by at most one block).

#include <algorithm>
#include <array>
#include <atomic>
#include <memory>
#include <unordered_map>
#include <cstdint>
#include <numeric>
#include <vector>

#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/parallel.h"

namespace wavamr::mpi {

/// Interleaves the bits of a fine index (21 bits an axis, x lowest).
inline std::uint64_t mortonKey(const std::array<int, 3>& c) {
    std::uint64_t key = 0;
    for (int bit = 0; bit < 21; ++bit)
        for (int a = 0; a < 3; ++a) key |= std::uint64_t((std::uint32_t(c[std::size_t(a)]) >> bit) & 1u) << (3 * bit + a);
    return key;
}

/// The block indices of @p layout in space-filling-curve order (ties, which
/// cannot happen in a valid tree, broken by file order).
inline std::vector<std::size_t> curveOrder(const WabbitData& layout) {
    std::vector<std::size_t> order(layout.blocks.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::vector<std::uint64_t> key(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) key[k] = mortonKey(layout.blocks[k].lower);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    return order;
}

/// The indices of the leaves of @p tree that survive cropping (croppedLeaves:
/// the others make no cells, so they are no work) in Morton order of their
/// lower corners (the tree's depth-first order; ties, impossible in a tree,
/// by index).
inline std::vector<std::size_t> leafCurveOrder(const AmrTree& tree) {
    const std::vector<std::int64_t> kept = croppedLeaves(tree);
    std::vector<std::size_t> order(kept.begin(), kept.end());
    std::vector<std::uint64_t> key(std::size_t(tree.leafCount()), 0);
    for (std::size_t t : order) key[t] = mortonKey(tree.leafLower(std::int64_t(t)));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    return order;
}

/// The tree of the leaves @p pick (ascending indices) of @p tree, holes
/// elsewhere: still sorted by level, then corner, as amrNodes needs.
inline AmrTree leafSubset(const AmrTree& tree, const std::vector<std::size_t>& pick) {
    AmrTree sub;
    sub.grid = tree.grid;
    sub.levelOffset.assign(tree.levelOffset.size(), 0);
    sub.corner.reserve(pick.size());
    std::size_t q = 0;
    for (std::size_t j = 0; j + 1 < tree.levelOffset.size(); ++j) {
        sub.levelOffset[j] = std::int64_t(sub.corner.size());
        while (q < pick.size() && std::int64_t(pick[q]) < tree.levelOffset[j + 1]) sub.corner.push_back(tree.corner[pick[q++]]);
    }
    sub.levelOffset.back() = std::int64_t(sub.corner.size());
    return sub;
}

/// @p mine (ascending leaf indices of @p tree) and every leaf that touches
/// one of them across a face, edge or corner (closed boxes meet; periodic
/// axes wrap), ascending: the context a conforming mesh of @p mine needs
/// (ConformingOptions::leaves: a leaf's faces are split by the corners of the
/// leaves around it). Each pair of touching leaves is found from the finer
/// one, by probing the at most 3 cells per axis of each coarser-or-equal
/// level that touch it in a hash of the leaves. O(leaves * levels) time,
/// memory O(leaves): the whole tree, which every rank holds for a wavelet file.
inline std::vector<std::size_t> withNeighbours(const AmrTree& tree, const std::vector<std::size_t>& mine) {
    const GridHierarchy& g = tree.grid;
    const int J = g.maxLevel(), D = 3;
    const std::int64_t n = tree.leafCount();
    std::vector<std::unordered_map<std::uint64_t, std::int64_t>> at(std::size_t(J + 1));
    for (int j = 0; j <= J; ++j) {
        at[std::size_t(j)].reserve(std::size_t(tree.levelLeafCount(j)));
        for (std::int64_t t = tree.levelOffset[std::size_t(j)]; t < tree.levelOffset[std::size_t(j + 1)]; ++t)
            at[std::size_t(j)].emplace(tree.corner[std::size_t(t)], t);
    }
    std::vector<std::uint8_t> own(std::size_t(n), 0);
    for (std::size_t t : mine) own[t] = 1;
    std::unique_ptr<std::atomic<std::uint8_t>[]> keep(new std::atomic<std::uint8_t>[std::size_t(n)]);
    for (std::int64_t t = 0; t < n; ++t) keep[std::size_t(t)].store(own[std::size_t(t)], std::memory_order_relaxed);
    parallelFor(0, n, [&](std::int64_t t) {
        const int lt = tree.leafLevel(t);
        const std::array<int, 3> lo = tree.leafLower(t);
        for (int j = 0; j <= lt; ++j) {
            if (at[std::size_t(j)].empty()) continue;
            // Per axis, the lower corners of the level-j cells whose closed box meets t's.
            std::array<std::array<int, 3>, 3> c{};
            std::array<int, 3> count{1, 1, 1};
            bool any = true;
            for (int a = 0; a < D; ++a) {
                const AxisLayout& ax = g.axis(a);
                const int E = cellExtent(g, a, j), e = cellExtent(g, a, lt);
                count[std::size_t(a)] = 0;
                if (E == 0) {
                    c[std::size_t(a)][0] = 0;
                    count[std::size_t(a)] = 1;
                    continue;
                }
                const int first = (lo[std::size_t(a)] / E) * E - (lo[std::size_t(a)] % E == 0 ? E : 0);
                for (int x = first; x <= lo[std::size_t(a)] + e && count[std::size_t(a)] < 3; x += E) {
                    int y = x;
                    if (ax.periodic) y = ((y % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
                    else if (y < 0 || y >= ax.paddedSize - 1) continue;
                    bool dup = false;
                    for (int q = 0; q < count[std::size_t(a)]; ++q) dup |= c[std::size_t(a)][std::size_t(q)] == y;
                    if (!dup) c[std::size_t(a)][std::size_t(count[std::size_t(a)]++)] = y;
                }
                any &= count[std::size_t(a)] > 0;
            }
            if (!any) continue;
            for (int z = 0; z < count[2]; ++z)
                for (int y = 0; y < count[1]; ++y)
                    for (int x = 0; x < count[0]; ++x) {
                        const auto it = at[std::size_t(j)].find(g.linear(c[0][std::size_t(x)], c[1][std::size_t(y)], c[2][std::size_t(z)]));
                        if (it == at[std::size_t(j)].end() || it->second == t) continue;
                        const std::int64_t u = it->second;
                        if (own[std::size_t(u)]) keep[std::size_t(t)].store(1, std::memory_order_relaxed);
                        if (own[std::size_t(t)]) keep[std::size_t(u)].store(1, std::memory_order_relaxed);
                    }
        }
    });
    std::vector<std::size_t> out;
    for (std::int64_t t = 0; t < n; ++t)
        if (keep[std::size_t(t)].load(std::memory_order_relaxed)) out.push_back(std::size_t(t));
    return out;
}

/// Rank @p rank's share of @p order among @p ranks, as ascending file indices
/// (the order readWabbitBlocks reads them in). Runs of equal work: block k of the
/// curve goes to the rank r with r * N <= k * P < (r + 1) * N.
inline std::vector<std::size_t> shareOf(const std::vector<std::size_t>& order, int rank, int ranks) {
    const std::int64_t n = std::int64_t(order.size());
    const std::int64_t lo = n * rank / ranks, hi = n * (rank + 1) / ranks;
    std::vector<std::size_t> pick(order.begin() + lo, order.begin() + hi);
    std::sort(pick.begin(), pick.end());
    return pick;
}

}  // namespace wavamr::mpi
