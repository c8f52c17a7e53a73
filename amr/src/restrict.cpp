#include "wavamr/amr/restrict.h"

#include <algorithm>

#include "wavamr/amr/nodes.h"

namespace wavamr {

bool leafMeetsRegion(const AmrTree& tree, std::int64_t t, const FineRegion& r) {
    CellBox box;
    if (!croppedLeafBox(tree, t, box)) return false;
    for (int a = 0; a < 3; ++a) {
        if (tree.grid.axis(a).size <= 1) continue;
        if (!(double(box.lo[std::size_t(a)]) < r.hi[std::size_t(a)] && double(box.hi[std::size_t(a)]) > r.lo[std::size_t(a)])) return false;
    }
    return true;
}

namespace {
bool leafTouchesRegion(const AmrTree& tree, std::int64_t t, const FineRegion& r) {
    CellBox box;
    if (!croppedLeafBox(tree, t, box)) return false;
    for (int a = 0; a < 3; ++a) {
        if (tree.grid.axis(a).size <= 1) continue;
        if (!(double(box.lo[std::size_t(a)]) <= r.hi[std::size_t(a)] && double(box.hi[std::size_t(a)]) >= r.lo[std::size_t(a)])) return false;
    }
    return true;
}

template <class Keep>
AmrTree filterLeaves(const AmrTree& tree, Keep&& keep) {
    AmrTree out;
    out.grid = tree.grid;
    const int levels = int(tree.levelOffset.size()) - 1;
    out.levelOffset.assign(tree.levelOffset.size(), 0);
    for (int j = 0; j < levels; ++j) {
        for (std::int64_t t = tree.levelOffset[std::size_t(j)]; t < tree.levelOffset[std::size_t(j + 1)]; ++t)
            if (keep(t)) out.corner.push_back(tree.corner[std::size_t(t)]);
        out.levelOffset[std::size_t(j + 1)] = out.leafCount();
    }
    out.corner.shrink_to_fit();
    return out;
}
}  // namespace

AmrTree leavesInRegion(const AmrTree& tree, const FineRegion& region) {
    return filterLeaves(tree, [&](std::int64_t t) { return leafMeetsRegion(tree, t, region); });
}

AmrTree leavesTouchingRegion(const AmrTree& tree, const FineRegion& region) {
    return filterLeaves(tree, [&](std::int64_t t) { return leafTouchesRegion(tree, t, region); });
}

FineRegion regionLeafBounds(const AmrTree& part) {
    FineRegion r;
    bool any = false;
    CellBox box;
    for (std::int64_t t = 0; t < part.leafCount(); ++t) {
        if (!croppedLeafBox(part, t, box)) continue;
        for (int a = 0; a < 3; ++a) {
            const std::size_t A = std::size_t(a);
            r.lo[A] = any ? std::min(r.lo[A], double(box.lo[A])) : double(box.lo[A]);
            r.hi[A] = any ? std::max(r.hi[A], double(box.hi[A])) : double(box.hi[A]);
        }
        any = true;
    }
    return r;
}

std::int64_t leavesInRegionWorkBytes(const AmrTree& tree) {
    // The result grows by doubling: at most twice the kept leaves, bounded by all leaves.
    return 8 * tree.leafCount() + 8 * std::int64_t(tree.levelOffset.size());
}

namespace {
/// Lower corner of the level-@p l cell holding fine point (c0, c1, c2).
std::uint64_t cellAt(const GridHierarchy& g, int l, std::array<int, 3> c) {
    for (int a = 0; a < 3; ++a) {
        if (g.axis(a).size <= 1) continue;
        const int s = g.stride(a, l);
        c[std::size_t(a)] -= c[std::size_t(a)] % s;
    }
    return std::uint64_t(g.linear(c[0], c[1], c[2]));
}

std::array<int, 3> coords(const GridHierarchy& g, std::uint64_t k) {
    std::array<int, 3> c{};
    g.unlinear(std::int64_t(k), c[0], c[1], c[2]);
    return c;
}

void sortUnique(std::vector<std::uint64_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}
}  // namespace

AmrTree coarsestTiling(const AmrTree& part) {
    const GridHierarchy& g = part.grid;
    const int J = g.maxLevel();
    auto levelLeaves = [&](int j) {
        if (j + 1 >= int(part.levelOffset.size())) return std::vector<std::uint64_t>();
        return std::vector<std::uint64_t>(part.corner.begin() + part.levelOffset[std::size_t(j)],
                                          part.corner.begin() + part.levelOffset[std::size_t(j + 1)]);
    };
    // split[l]: the level-l cells that are ancestors of a kept leaf (sorted).
    std::vector<std::vector<std::uint64_t>> split(std::size_t(J + 1));
    for (int l = J - 1; l >= 0; --l) {
        std::vector<std::uint64_t>& s = split[std::size_t(l)];
        for (std::uint64_t k : split[std::size_t(l + 1)]) s.push_back(cellAt(g, l, coords(g, k)));
        for (std::uint64_t k : levelLeaves(l + 1)) s.push_back(cellAt(g, l, coords(g, k)));
        sortUnique(s);
    }
    AmrTree out;
    out.grid = g;
    out.levelOffset.assign(std::size_t(J + 2), 0);
    std::vector<std::uint64_t> cand;
    for (int l = 0; l <= J; ++l) {
        cand.clear();
        if (l == 0) {
            const int n[3] = {cellCount(g, 0, 0), cellCount(g, 1, 0), cellCount(g, 2, 0)};
            for (int z = 0; z < n[2]; ++z)
                for (int y = 0; y < n[1]; ++y)
                    for (int x = 0; x < n[0]; ++x)
                        cand.push_back(std::uint64_t(g.linear(x * g.stride(0, 0), y * g.stride(1, 0), z * g.stride(2, 0))));
        } else {
            int step[3], m[3];
            for (int a = 0; a < 3; ++a) {
                const bool r = g.axis(a).size > 1 && g.refines(a, l);
                m[a] = r ? 2 : 1;
                step[a] = r ? g.stride(a, l) : 0;
            }
            for (std::uint64_t k : split[std::size_t(l - 1)]) {
                const std::array<int, 3> c = coords(g, k);
                for (int qz = 0; qz < m[2]; ++qz)
                    for (int qy = 0; qy < m[1]; ++qy)
                        for (int qx = 0; qx < m[0]; ++qx)
                            cand.push_back(std::uint64_t(g.linear(c[0] + qx * step[0], c[1] + qy * step[1], c[2] + qz * step[2])));
            }
            std::sort(cand.begin(), cand.end());
        }
        const std::vector<std::uint64_t>& s = split[std::size_t(l)];
        for (std::uint64_t k : cand)
            if (!std::binary_search(s.begin(), s.end(), k)) out.corner.push_back(k);
        out.levelOffset[std::size_t(l + 1)] = out.leafCount();
    }
    return out;
}

std::int64_t coarsestTilingWorkBytes(const AmrTree& part) {
    const GridHierarchy& g = part.grid;
    int children = 1;
    for (int a = 0; a < 3; ++a) children *= g.axis(a).size > 1 ? 2 : 1;
    const std::int64_t leaves = part.leafCount();
    const std::int64_t ancestors = leaves / std::max(1, children - 1) + g.maxLevel() + 1;
    const std::int64_t roots = levelCellCount(g, 0);
    const std::int64_t result = leaves + std::int64_t(children - 1) * ancestors + roots;
    // ancestors and result held together, with one level's candidates sorted beside them.
    return 8 * (ancestors + result + std::max(roots, children * ancestors));
}

}  // namespace wavamr
