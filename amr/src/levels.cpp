#include "wavamr/amr/levels.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <tbb/parallel_sort.h>

#include "wavamr/error.h"
#include "wavamr/parallel.h"

namespace wavamr {

std::array<int, 3> LevelCells::cell(std::int64_t n) const {
    std::uint64_t k = keys[std::size_t(n)];
    std::array<int, 3> c{};
    c[0] = int(k % std::uint64_t(dims[0]));
    k /= std::uint64_t(dims[0]);
    c[1] = int(k % std::uint64_t(dims[1]));
    c[2] = int(k / std::uint64_t(dims[1]));
    return c;
}

std::int64_t LevelCells::find(std::uint64_t k) const {
    const auto it = std::lower_bound(keys.begin(), keys.end(), k);
    return it != keys.end() && *it == k ? std::int64_t(it - keys.begin()) : -1;
}

std::int64_t TreeLevels::leafCount() const {
    std::int64_t n = 0;
    for (const LevelCells& L : levels)
        for (std::uint8_t f : L.leaf) n += f;
    return n;
}

namespace {

/// Checks what refineTo and the level split rely on: offsets, order, alignment, range.
void checkLeaves(const AmrTree& tree, const std::string& format) {
    const GridHierarchy& g = tree.grid;
    const int J = g.maxLevel();
    auto fail = [&](const std::string& what) { throw InputError(format + ": inconsistent AMR tree: " + what); };
    if (tree.levelOffset.size() != std::size_t(J + 2)) fail("it has " + std::to_string(tree.levelOffset.size()) + " level offsets for " + std::to_string(J + 1) + " levels");
    if (tree.levelOffset.front() != 0 || tree.levelOffset.back() != tree.leafCount()) fail("its level offsets do not span its leaves");
    for (int j = 0; j <= J; ++j)
        if (tree.levelOffset[std::size_t(j + 1)] < tree.levelOffset[std::size_t(j)]) fail("its level offsets decrease");
    if (tree.leafCount() == 0) fail("it has no leaves");
    const std::uint64_t total = std::uint64_t(g.paddedCount());
    std::vector<std::uint8_t> bad(std::size_t(J + 1), 0);
    for (int j = 0; j <= J; ++j) {
        const std::int64_t b = tree.levelOffset[std::size_t(j)], e = tree.levelOffset[std::size_t(j + 1)];
        std::atomic<int> flag{0};  // 1 unsorted, 2 off the grid
        parallelForRange(b, e, [&](std::int64_t lo, std::int64_t hi) {
            for (std::int64_t t = lo; t < hi; ++t) {
                const std::uint64_t c = tree.corner[std::size_t(t)];
                if (c >= total) { flag = 2; return; }
                if (t > b && tree.corner[std::size_t(t - 1)] >= c) { flag = 1; return; }
                int p[3];
                g.unlinear(std::int64_t(c), p[0], p[1], p[2]);
                for (int a = 0; a < 3; ++a) {
                    const AxisLayout& ax = g.axis(a);
                    if (ax.size <= 1) continue;
                    const int s = g.stride(a, j);
                    const int limit = ax.periodic ? ax.paddedSize - 1 : ax.paddedSize - 1 - s;
                    if (p[a] % s != 0 || p[a] > limit) { flag = 2; return; }
                }
            }
        }, 4096);
        if (flag == 1) fail("the leaves of level " + std::to_string(j) + " are not sorted and unique");
        if (flag == 2) fail("a leaf of level " + std::to_string(j) + " is not a cell of its level's grid");
    }
}

}  // namespace

TreeLevels treeLevels(const AmrTree& input, int first, const std::string& format) {
    const GridHierarchy& g = input.grid;
    const int J = g.maxLevel();
    if (first < 0 || first > J) throw InputError(format + ": level " + std::to_string(first) + " is not in 0.." + std::to_string(J));
    auto fail = [&](const std::string& what) { throw InputError(format + ": inconsistent AMR tree: " + what); };
    checkLeaves(input, format);
    AmrTree refined;
    const bool coarse = input.levelOffset[std::size_t(first)] > 0;
    if (coarse) refined = refineTo(input, first);
    const AmrTree& tree = coarse ? refined : input;
    if (coarse) checkLeaves(tree, format);  // overlapping coarse leaves show up as duplicates here

    TreeLevels out;
    out.first = first;
    out.levels.resize(std::size_t(J - first + 1));
    std::vector<std::uint64_t> split;  // parents of the cells of the level below, on the current level
    for (int j = J; j >= first; --j) {
        LevelCells& L = out.levels[std::size_t(j - first)];
        L.level = j;
        int s[3];
        for (int a = 0; a < 3; ++a) {
            L.dims[std::size_t(a)] = cellCount(g, a, j);
            s[a] = g.axis(a).size <= 1 ? 1 : g.stride(a, j);
        }
        // Leaves of level j as cell keys: the fine order (z, y, x) is the key order.
        const std::int64_t b = tree.levelOffset[std::size_t(j)], e = tree.levelOffset[std::size_t(j + 1)];
        std::vector<std::uint64_t> leaves(std::size_t(e - b));
        parallelFor(b, e, [&](std::int64_t t) {
            int p[3];
            g.unlinear(std::int64_t(tree.corner[std::size_t(t)]), p[0], p[1], p[2]);
            leaves[std::size_t(t - b)] = L.key(p[0] / s[0], p[1] / s[1], p[2] / s[2]);
        }, 4096);
        // Merge leaves and split cells; a key in both is a contradiction.
        L.keys.resize(leaves.size() + split.size());
        L.leaf.resize(L.keys.size());
        std::size_t i = 0, k = 0, n = 0;
        while (i < leaves.size() || k < split.size()) {
            if (k == split.size() || (i < leaves.size() && leaves[i] < split[k])) {
                L.keys[n] = leaves[i++];
                L.leaf[n++] = 1;
            } else if (i == leaves.size() || split[k] < leaves[i]) {
                L.keys[n] = split[k++];
                L.leaf[n++] = 0;
            } else {
                const std::uint64_t key = split[k];
                const std::uint64_t c[3] = {key % std::uint64_t(L.dims[0]), key / std::uint64_t(L.dims[0]) % std::uint64_t(L.dims[1]),
                                            key / std::uint64_t(L.dims[0]) / std::uint64_t(L.dims[1])};
                fail("cell (" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + ") of level " +
                     std::to_string(j) + " is both a leaf and split into finer leaves");
            }
        }
        if (j == first) break;
        // Parents on level j-1 of every cell of level j; each must have all its children.
        int r[3], children = 1;
        for (int a = 0; a < 3; ++a) {
            r[a] = g.axis(a).size > 1 && g.refines(a, j) ? 1 : 0;
            children <<= r[a];
        }
        LevelCells parent;
        for (int a = 0; a < 3; ++a) parent.dims[std::size_t(a)] = cellCount(g, a, j - 1);
        split.resize(L.keys.size());
        parallelFor(0, L.count(), [&](std::int64_t t) {
            const std::array<int, 3> c = L.cell(t);
            split[std::size_t(t)] = parent.key(c[0] >> r[0], c[1] >> r[1], c[2] >> r[2]);
        }, 4096);
        tbb::parallel_sort(split.begin(), split.end());
        split.erase(std::unique(split.begin(), split.end()), split.end());
        if (std::int64_t(split.size()) * children != L.count())
            fail("on level " + std::to_string(j) + ", " + std::to_string(L.count()) + " cells are not the " + std::to_string(children) +
                 " children of each of " + std::to_string(split.size()) + " split cells (some leaves are missing or overlap)");
    }
    if (out.at(first).count() != levelCellCount(g, first))
        fail("level " + std::to_string(first) + " has " + std::to_string(out.at(first).count()) + " of its " +
             std::to_string(levelCellCount(g, first)) + " cells: the leaves do not tile the grid");
    return out;
}

std::array<int, 3> croppedCellDims(const GridHierarchy& g, int rootLevel, int level) {
    std::array<int, 3> n{1, 1, 1};
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1) continue;
        const int s = g.stride(a, rootLevel);
        const int roots = ax.periodic ? ax.paddedSize / s : (ax.size - 1 + s - 1) / s;
        n[std::size_t(a)] = roots << (level - rootLevel);
    }
    return n;
}

bool cubicCells(const GridHierarchy& g, const std::array<double, 3>& spacing) {
    double ref = 0;
    for (int a = 0; a < 3; ++a) {
        if (g.axis(a).size <= 1) continue;
        if (ref == 0) ref = spacing[std::size_t(a)];
        else if (std::abs(spacing[std::size_t(a)] - ref) > 1e-9 * std::abs(ref)) return false;
    }
    return true;
}

bool sameGrid(const GridHierarchy& a, const GridHierarchy& b) {
    if (a.order() != b.order() || a.maxLevel() != b.maxLevel()) return false;
    for (int k = 0; k < 3; ++k) {
        const AxisLayout &x = a.axis(k), &y = b.axis(k);
        if (x.size != y.size || x.paddedSize != y.paddedSize || x.levels != y.levels || x.periodic != y.periodic) return false;
    }
    return true;
}

}  // namespace wavamr
