#include "wavamr/amr/nodes.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <memory>

#include "wavamr/parallel.h"

namespace wavamr {

bool croppedLeafBox(const AmrTree& tree, std::int64_t t, CellBox& box) {
    const GridHierarchy& g = tree.grid;
    const int l = tree.leafLevel(t);
    const std::array<int, 3> lo = tree.leafLower(t);
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        box.lo[a] = lo[a];
        box.hi[a] = lo[a] + cellExtent(g, a, l);
        if (ax.size <= 1 || ax.periodic) continue;
        const int last = ax.size - 1;
        if (box.lo[a] >= last) return false;
        box.hi[a] = std::min(box.hi[a], last);
    }
    return true;
}

std::vector<std::int64_t> croppedLeaves(const AmrTree& tree) {
    const std::int64_t n = tree.leafCount();
    if (!tree.grid.padded()) {
        std::vector<std::int64_t> all(static_cast<std::size_t>(n));
        for (std::int64_t t = 0; t < n; ++t) all[std::size_t(t)] = t;
        return all;
    }
    const std::int64_t chunk = 1 << 16;
    const std::int64_t nChunks = (n + chunk - 1) / chunk;
    std::vector<std::vector<std::int64_t>> parts(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t c) {
        CellBox box;
        for (std::int64_t t = c * chunk; t < std::min(n, (c + 1) * chunk); ++t)
            if (croppedLeafBox(tree, t, box)) parts[std::size_t(c)].push_back(t);
    });
    std::vector<std::int64_t> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

std::array<int, 3> AmrNodes::coord(std::int64_t n) const {
    std::uint64_t k = key_[std::size_t(n)];
    std::array<int, 3> c{};
    c[0] = int(k % std::uint64_t(dims_[0]));
    k /= std::uint64_t(dims_[0]);
    c[1] = int(k % std::uint64_t(dims_[1]));
    c[2] = int(k / std::uint64_t(dims_[1]));
    return c;
}

std::int64_t AmrNodes::find(std::uint64_t k) const {
    const std::uint64_t w = k >> 6;
    if (w >= bits_.size() || !((bits_[w] >> (k & 63)) & 1)) return -1;
    return indexOf(k);
}

AmrNodes amrNodes(const AmrTree& tree) {
    const GridHierarchy& g = tree.grid;
    AmrNodes nodes;
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        nodes.dims_[a] = ax.size <= 1 ? 1 : ax.periodic ? ax.paddedSize + 1 : ax.size;
    }
    const std::uint64_t total = std::uint64_t(nodes.dims_[0]) * std::uint64_t(nodes.dims_[1]) * std::uint64_t(nodes.dims_[2]);
    const std::size_t words = std::size_t((total + 63) / 64);
    std::unique_ptr<std::atomic<std::uint64_t>[]> bits(new std::atomic<std::uint64_t>[words]);
    parallelForRange(0, std::int64_t(words), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t w = b; w < e; ++w) bits[w].store(0, std::memory_order_relaxed);
    }, 1 << 14);

    // Mark the 2^d corners of every cropped leaf.
    int used[3], d = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) used[d++] = a;
    parallelForRange(0, tree.leafCount(), [&](std::int64_t b, std::int64_t e) {
        CellBox box;
        for (std::int64_t t = b; t < e; ++t) {
            if (!croppedLeafBox(tree, t, box)) continue;
            for (int c = 0; c < (1 << d); ++c) {
                int p[3] = {box.lo[0], box.lo[1], box.lo[2]};
                for (int q = 0; q < d; ++q)
                    if ((c >> q) & 1) p[used[q]] = box.hi[used[q]];
                const std::uint64_t k = nodes.key(p[0], p[1], p[2]);
                bits[k >> 6].fetch_or(std::uint64_t(1) << (k & 63), std::memory_order_relaxed);
            }
        }
    }, 4096);

    nodes.bits_.resize(words);
    nodes.rank_.resize(words);
    for (std::size_t w = 0; w < words; ++w) nodes.bits_[w] = bits[w].load(std::memory_order_relaxed);
    bits.reset();
    std::uint64_t acc = 0;
    for (std::size_t w = 0; w < words; ++w) {
        nodes.rank_[w] = acc;
        acc += std::uint64_t(__builtin_popcountll(nodes.bits_[w]));
    }
    nodes.key_.resize(std::size_t(acc));
    parallelForRange(0, std::int64_t(words), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t w = b; w < e; ++w) {
            std::uint64_t m = nodes.bits_[std::size_t(w)];
            std::size_t at = std::size_t(nodes.rank_[std::size_t(w)]);
            while (m) {
                const int bit = __builtin_ctzll(m);
                nodes.key_[at++] = std::uint64_t(w) * 64 + std::uint64_t(bit);
                m &= m - 1;
            }
        }
    }, 1 << 12);

    // Distinct grid points: nodes on a periodic axis' upper plane (index
    // paddedSize) are the same points as their wrapped images. The image is
    // not always a node itself (a hanging node across the seam), so count the
    // unique images that are not.
    bool anyPeriodic = false;
    for (int a = 0; a < 3; ++a) anyPeriodic |= g.axis(a).periodic && g.axis(a).size > 1;
    std::int64_t onSeam = 0;
    std::vector<std::uint64_t> images;
    if (anyPeriodic)
        for (std::int64_t n = 0; n < nodes.count(); ++n) {
            std::array<int, 3> c = nodes.coord(n);
            bool seam = false;
            for (int a = 0; a < 3; ++a)
                if (g.axis(a).periodic && g.axis(a).size > 1 && c[a] == g.axis(a).paddedSize) {
                    c[a] = 0;
                    seam = true;
                }
            if (!seam) continue;
            ++onSeam;
            const std::uint64_t k = nodes.key(c[0], c[1], c[2]);
            if (nodes.find(k) < 0) images.push_back(k);
        }
    std::sort(images.begin(), images.end());
    images.erase(std::unique(images.begin(), images.end()), images.end());
    nodes.distinct_ = nodes.count() - onSeam + std::int64_t(images.size());
    return nodes;
}

std::vector<std::uint8_t> nodeLevels(const AmrNodes& nodes, const GridHierarchy& g) {
    std::vector<std::uint8_t> lv(std::size_t(nodes.count()));
    parallelFor(0, nodes.count(), [&](std::int64_t n) {
        std::array<int, 3> c = nodes.coord(n);
        for (int a = 0; a < 3; ++a)
            if (g.axis(a).periodic && c[a] == g.axis(a).paddedSize) c[a] = 0;
        lv[std::size_t(n)] = std::uint8_t(g.pointLevel(c[0], c[1], c[2]));
    }, 4096);
    return lv;
}

}  // namespace wavamr
