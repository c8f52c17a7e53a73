#include "wavamr/amr/nodes.h"

#include <algorithm>
#include <cstddef>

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
    std::uint64_t k = index_.keys()[std::size_t(n)];
    std::array<int, 3> c{};
    c[0] = int(k % std::uint64_t(dims_[0]));
    k /= std::uint64_t(dims_[0]);
    c[1] = int(k % std::uint64_t(dims_[1]));
    c[2] = int(k / std::uint64_t(dims_[1]));
    return c;
}

namespace {
/// Axes of size > 1, in order; returns their number.
int usedAxes(const GridHierarchy& g, int used[3]) {
    int d = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) used[d++] = a;
    return d;
}
constexpr std::int64_t kLeafChunk = 1 << 14;  ///< leaves per chunk of corner keys
}  // namespace

AmrNodes amrNodes(const AmrTree& tree) {
    const GridHierarchy& g = tree.grid;
    AmrNodes nodes;
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        nodes.dims_[a] = ax.size <= 1 ? 1 : ax.periodic ? ax.paddedSize + 1 : ax.size;
    }
    // The 2^d corners of every cropped leaf, one corner at a time: within a
    // level each corner's keys ascend with the leaves (mostly: clipping can
    // reorder some), so a chunk's keys are a few runs to merge.
    int used[3];
    const int d = usedAxes(g, used);
    std::vector<std::uint64_t> keys = collectKeys(tree.leafCount(), [&](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
        std::vector<CellBox> boxes;
        boxes.reserve(std::size_t(e - b));
        CellBox box;
        for (std::int64_t t = b; t < e; ++t)
            if (croppedLeafBox(tree, t, box)) boxes.push_back(box);
        out.reserve(boxes.size() << d);
        for (int c = 0; c < (1 << d); ++c)
            for (const CellBox& cb : boxes) {
                int p[3] = {cb.lo[0], cb.lo[1], cb.lo[2]};
                for (int q = 0; q < d; ++q)
                    if ((c >> q) & 1) p[used[q]] = cb.hi[used[q]];
                out.push_back(nodes.key(p[0], p[1], p[2]));
            }
    }, kLeafChunk);
    nodes.index_ = KeyIndex(std::move(keys));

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

std::int64_t amrNodesWorkBytes(const AmrTree& tree) {
    const GridHierarchy& g = tree.grid;
    int used[3];
    const int d = usedAxes(g, used);
    // Estimates: a leaf brings about one node (its lower corner; the upper
    // faces' corners are the next leaves', hanging nodes add a few percent);
    // a chunk of leaves holds about twice its leaves in distinct corners (its
    // slab's two faces); nodes of a level whose spacing along the first axis
    // is s share blocks of 64 keys 64 / s at a time.
    const std::int64_t leaves = tree.leafCount();
    std::int64_t nodes = 0;
    double blocks = 0;
    for (int j = 0; j <= g.maxLevel(); ++j) {
        const std::int64_t n = tree.levelLeafCount(j);
        nodes += n;
        blocks += double(n) * std::min(1.0, double(d ? cellExtent(g, used[0], j) : 64) / 64.0);
    }
    nodes += nodes / 20 + 1;
    const std::int64_t chunks = (leaves + kLeafChunk - 1) / kLeafChunk;
    const std::int64_t collect = collectKeysWorkBytes(std::min(leaves, kLeafChunk) << d, chunks, 2 * leaves);
    return std::max(collect, KeyIndex::bytesFor(nodes, std::int64_t(blocks) + 1));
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
