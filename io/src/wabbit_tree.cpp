// WABBIT blocks as a wavelet field and as AMR leaves (see wabbit.h).
#include <tbb/parallel_sort.h>

#include <algorithm>

#include "wavamr/error.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr {

namespace {

/// wavamr level of a block of WABBIT level L on @p grid; checks that the
/// block's cells are cells of that level on every used axis.
int blockLevel(const WabbitData& d, const GridHierarchy& g, const WabbitBlock& b) {
    const int j = g.maxLevel() - (d.maxLevel - b.level);
    for (int a = 0; a < d.dim; ++a)
        if (j < 0 || g.stride(a, j) != b.stride)
            throw InputError(fileMessage(d.path, "blocks of level " + std::to_string(b.level) + " cannot be laid on the wavelet grid (block size " +
                                                     std::to_string(d.bs[std::size_t(a)]) + " along " + std::string(1, "xyz"[a]) + ")"));
    return j;
}

template <class F>
void forBlockNodes(const WabbitData& d, const WabbitBlock& b, F f) {
    const int nx = d.bs[0] + 1, ny = d.dim > 1 ? d.bs[1] + 1 : 1, nz = d.dim > 2 ? d.bs[2] + 1 : 1;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x)
                f(x + nx * (y + std::int64_t(ny) * z), b.lower[0] + x * b.stride, b.lower[1] + y * b.stride, b.lower[2] + z * b.stride);
}

}  // namespace

GridHierarchy wabbitGrid(const WabbitData& d) {
    const GridHierarchy g(d.finePoints(), d.periodic, 4);
    if (g.padded())
        throw InputError(fileMessage(d.path, "blocks of " + std::to_string(d.bs[0]) + " cells need padding on wavamr's grid (" +
                                                 g.describe() + "); such block sizes are not supported"));
    for (const WabbitBlock& b : d.blocks) blockLevel(d, g, b);
    return g;
}

WaveletField wabbitFieldDense(const WabbitData& d, int component) {
    const GridHierarchy g = wabbitGrid(d);
    const Volume vol = wabbitToVolume(d, component);
    EncodeOptions opt;
    opt.order = 4;
    opt.periodic = d.periodic;
    std::vector<std::uint8_t> keep(std::size_t(g.paddedCount()), 0);
    for (const WabbitBlock& b : d.blocks) {
        blockLevel(d, g, b);
        forBlockNodes(d, b, [&](std::int64_t, int x, int y, int z) {
            for (int a = 0; a < 3; ++a) {
                int* c = a == 0 ? &x : a == 1 ? &y : &z;
                if (d.periodic[std::size_t(a)] && *c >= g.axis(a).paddedSize) *c -= g.axis(a).paddedSize;
            }
            keep[std::size_t(g.linear(x, y, z))] = 1;
        });
    }
    return encodeWithMask(vol, std::move(keep), opt);
}

AmrTree wabbitTree(const WabbitData& d, const GridHierarchy& g) {
    // Leaves counted per level, written in place, each level's run sorted:
    // 8 bytes a leaf, nothing else of that size.
    AmrTree t;
    t.grid = g;
    const int cz = d.dim > 2 ? d.bs[2] : 1, cy = d.dim > 1 ? d.bs[1] : 1, cx = d.bs[0];
    const std::int64_t perBlock = std::int64_t(cx) * cy * cz;
    t.levelOffset.assign(std::size_t(g.maxLevel() + 2), 0);
    std::vector<int> level(d.blocks.size());
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
        level[k] = blockLevel(d, g, d.blocks[k]);
        t.levelOffset[std::size_t(level[k] + 1)] += perBlock;
    }
    for (std::size_t k = 1; k < t.levelOffset.size(); ++k) t.levelOffset[k] += t.levelOffset[k - 1];
    t.corner.resize(std::size_t(t.levelOffset.back()));
    std::vector<std::int64_t> at(t.levelOffset.begin(), t.levelOffset.end() - 1);
    std::vector<std::int64_t> start(d.blocks.size());
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
        start[k] = at[std::size_t(level[k])];
        at[std::size_t(level[k])] += perBlock;
    }
    parallelFor(0, std::int64_t(d.blocks.size()), [&](std::int64_t k) {
        const WabbitBlock& b = d.blocks[std::size_t(k)];
        std::uint64_t* out = t.corner.data() + start[std::size_t(k)];
        for (int z = 0; z < cz; ++z)
            for (int y = 0; y < cy; ++y)
                for (int x = 0; x < cx; ++x)
                    *out++ = std::uint64_t(g.linear(b.lower[0] + x * b.stride, b.lower[1] + y * b.stride, b.lower[2] + z * b.stride));
    }, 16);
    for (int j = 0; j <= g.maxLevel(); ++j)
        tbb::parallel_sort(t.corner.begin() + t.levelOffset[std::size_t(j)], t.corner.begin() + t.levelOffset[std::size_t(j + 1)]);
    return t;
}

std::int64_t wabbitTreeWorkBytes(const WabbitData& d) {
    const std::int64_t perBlock = std::int64_t(d.bs[0]) * (d.dim > 1 ? d.bs[1] : 1) * (d.dim > 2 ? d.bs[2] : 1);
    return std::int64_t(d.blocks.size()) * (perBlock * 8 + 12);
}

std::vector<double> wabbitNodeValues(const WabbitData& d, const AmrNodes& nodes, int component) {
    std::vector<double> v(std::size_t(nodes.count()), 0.0);
    std::vector<std::size_t> order(d.blocks.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d.blocks[a].level < d.blocks[b].level; });
    const std::vector<double>& data = d.values[std::size_t(component)];
    for (std::size_t k : order)
        forBlockNodes(d, d.blocks[k], [&](std::int64_t i, int x, int y, int z) {
            const std::int64_t n = nodes.find(nodes.key(x, y, z));
            if (n >= 0) v[std::size_t(n)] = data[std::size_t(std::int64_t(k) * d.nodesPerBlock() + i)];
        });
    return v;
}

}  // namespace wavamr
