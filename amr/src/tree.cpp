#include "wavamr/amr/tree.h"

#include <algorithm>
#include <tbb/parallel_sort.h>

#include "wavamr/error.h"
#include "wavamr/parallel.h"

namespace wavamr {

int AmrTree::leafLevel(std::int64_t t) const {
    // levelOffset is non-decreasing; the level is the last j with levelOffset[j] <= t.
    const auto it = std::upper_bound(levelOffset.begin(), levelOffset.end(), t);
    return int(it - levelOffset.begin()) - 1;
}

std::array<int, 3> AmrTree::leafLower(std::int64_t t) const {
    std::array<int, 3> c{};
    grid.unlinear(std::int64_t(corner[std::size_t(t)]), c[0], c[1], c[2]);
    return c;
}

int cellCount(const GridHierarchy& g, int a, int j) {
    const AxisLayout& ax = g.axis(a);
    if (ax.size <= 1) return 1;
    return ax.periodic ? g.count(a, j) : g.count(a, j) - 1;
}

int cellExtent(const GridHierarchy& g, int a, int j) { return g.axis(a).size <= 1 ? 0 : g.stride(a, j); }

std::int64_t levelCellCount(const GridHierarchy& g, int j) {
    return std::int64_t(cellCount(g, 0, j)) * cellCount(g, 1, j) * cellCount(g, 2, j);
}

int isotropicLevel(const GridHierarchy& g) {
    int minLevels = g.maxLevel();
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) minLevels = std::min(minLevels, g.axis(a).levels);
    return g.maxLevel() - minLevels;
}

AmrTree uniformTree(const GridHierarchy& g, int level) {
    if (level < 0 || level > g.maxLevel())
        throw InputError("level " + std::to_string(level) + " is not in 0.." + std::to_string(g.maxLevel()));
    AmrTree t;
    t.grid = g;
    const int n[3] = {cellCount(g, 0, level), cellCount(g, 1, level), cellCount(g, 2, level)};
    const int s[3] = {g.stride(0, level), g.stride(1, level), g.stride(2, level)};
    t.corner.resize(std::size_t(levelCellCount(g, level)));
    parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
        const int y = int(row % n[1]), z = int(row / n[1]);
        for (int x = 0; x < n[0]; ++x)
            t.corner[std::size_t(row * n[0] + x)] = std::uint64_t(g.linear(x * s[0], y * s[1], z * s[2]));
    }, 16);
    t.levelOffset.assign(std::size_t(g.maxLevel() + 2), 0);
    for (int j = level + 1; j <= g.maxLevel() + 1; ++j) t.levelOffset[std::size_t(j)] = t.leafCount();
    return t;
}

AmrTree refineTo(const AmrTree& tree, int level) {
    const GridHierarchy& g = tree.grid;
    const int J = g.maxLevel();
    if (level < 0 || level > J)
        throw InputError("level " + std::to_string(level) + " is not in 0.." + std::to_string(J));
    AmrTree out;
    out.grid = g;
    out.levelOffset.assign(std::size_t(J + 2), 0);
    // Leaves coarser than `level` become their level-`level` descendants.
    std::vector<std::uint64_t> fine;
    for (std::int64_t t = 0; t < tree.levelOffset[std::size_t(std::min(level, J + 1))]; ++t) {
        const int l = tree.leafLevel(t);
        const std::array<int, 3> lo = tree.leafLower(t);
        int n[3], s[3];
        for (int a = 0; a < 3; ++a) {
            s[a] = g.stride(a, level);
            n[a] = g.axis(a).size <= 1 ? 1 : cellExtent(g, a, l) / s[a];
        }
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x)
                    fine.push_back(std::uint64_t(g.linear(lo[0] + x * s[0], lo[1] + y * s[1], lo[2] + z * s[2])));
    }
    const std::int64_t first = tree.levelOffset[std::size_t(level)];
    const std::int64_t sameEnd = tree.levelOffset[std::size_t(level + 1)];
    fine.insert(fine.end(), tree.corner.begin() + first, tree.corner.begin() + sameEnd);
    tbb::parallel_sort(fine.begin(), fine.end());
    out.corner = std::move(fine);
    for (int j = level + 1; j <= J + 1; ++j) out.levelOffset[std::size_t(j)] = out.leafCount();
    out.corner.insert(out.corner.end(), tree.corner.begin() + sameEnd, tree.corner.end());
    for (int j = level + 1; j <= J; ++j)
        out.levelOffset[std::size_t(j + 1)] = out.levelOffset[std::size_t(j)] + tree.levelLeafCount(j);
    return out;
}

}  // namespace wavamr
