#pragma once
// The partition of a WABBIT file's blocks among MPI ranks: blocks in Morton
// (Z-curve) order of their lower corner on the fine index space, which is the
// depth-first order of the tree's leaves, cut into P contiguous runs of equal
// work (work of a block: its cells; all blocks of a file have the same count,
// so the runs differ by at most one block).

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

#include "wavamr/io/wabbit.h"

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
