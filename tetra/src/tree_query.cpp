#include "tree_query.h"

#include <algorithm>

#include "wavamr/parallel.h"

namespace wavamr::tetra_detail {

TreeQuery::TreeQuery(const AmrTree& tree, const AmrNodes& nodes) : tree_(tree), nodes_(nodes) {
    const GridHierarchy& g = tree.grid;
    const int J = g.maxLevel();
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1) {
            last_[a] = 0;
            cellLimit_[a] = 1;
        } else if (ax.periodic) {
            last_[a] = ax.paddedSize;
            cellLimit_[a] = ax.paddedSize;
        } else {
            last_[a] = ax.size - 1;
            cellLimit_[a] = ax.size - 1;
        }
    }
    ext_.resize(std::size_t(J + 1));
    for (int j = 0; j <= J; ++j)
        for (int a = 0; a < 3; ++a) ext_[std::size_t(j)][a] = cellExtent(g, a, j);
    refinesAll_.assign(std::size_t(J + 2), 0);
    for (int j = 1; j <= J; ++j) {
        bool all = true;
        for (int a = 0; a < 3; ++a)
            if (g.axis(a).size > 1 && !g.refines(a, j)) all = false;
        refinesAll_[std::size_t(j)] = all;
    }
    // Split cells where the centre test does not apply: the level-j ancestor
    // of every finer leaf.
    splitCells_.resize(std::size_t(J + 1));
    for (int j = 0; j < J; ++j) {
        if (refinesAll(j + 1)) continue;
        const std::int64_t nx = cellCount(g, 0, j), ny = cellCount(g, 1, j);
        const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
        const std::int64_t first = tree.levelOffset[std::size_t(j + 1)];
        splitCells_[std::size_t(j)] = KeyIndex(collectKeys(tree.leafCount() - first, [&](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
            for (std::int64_t i = b; i < e; ++i) {
                const std::array<int, 3> c = tree.leafLower(first + i);
                const std::uint64_t idx = std::uint64_t(c[0] / s[0] + nx * (c[1] / s[1] + ny * std::int64_t(c[2] / s[2])));
                if (out.empty() || out.back() != idx) out.push_back(idx);  // siblings are often adjacent
            }
        }));
        splitCells_[std::size_t(j)].dropKeys();  // only looked up
    }
}

bool TreeQuery::isSplit(int j, const std::array<int, 3>& lo) const {
    const GridHierarchy& g = tree_.grid;
    if (j >= g.maxLevel()) return false;
    for (int a = 0; a < 3; ++a)
        if (lo[a] < 0 || lo[a] >= cellLimit_[a]) return false;
    if (refinesAll(j + 1)) {
        // Every axis refines: the children share the cell's centre, which lies
        // inside the cell, so it is a node exactly when the cell is split. On a
        // clip plane the centre is replaced by its projection onto the plane,
        // still strictly inside the (cropped) cell.
        std::array<int, 3> t;
        for (int a = 0; a < 3; ++a) t[a] = std::min(lo[a] + ext(a, j) / 2, last_[a]);
        return isNode(t);
    }
    const std::int64_t nx = cellCount(g, 0, j), ny = cellCount(g, 1, j);
    const std::int64_t idx = lo[0] / g.stride(0, j) + nx * (lo[1] / g.stride(1, j) + ny * std::int64_t(lo[2] / g.stride(2, j)));
    return splitCells_[std::size_t(j)].contains(std::uint64_t(idx));
}

void TreeQuery::segmentNodes(std::array<int, 3> p, int a, int u0, int u1, bool scan, std::vector<int>& out) const {
    const int end = std::min(u1, last_[a]);
    if (scan) {
        for (int u = u0 + 1; u < end; ++u) {
            p[a] = u;
            if (isNode(p)) out.push_back(u);
        }
        return;
    }
    segmentRec(p, a, u0, u1, end, out);
}

void TreeQuery::segmentRec(std::array<int, 3>& p, int a, int lo, int hi, int end, std::vector<int>& out) const {
    if (hi - lo <= 1) return;
    const int m = (lo + hi) / 2;
    if (m < end) {
        p[a] = m;
        if (!isNode(p)) return;  // no node inside (lo, hi): see the file comment
        segmentRec(p, a, lo, m, end, out);
        out.push_back(m);
        segmentRec(p, a, m, hi, end, out);
    } else {
        // The upper half lies past the clip plane; m itself is the clipped end
        // or past it.
        segmentRec(p, a, lo, m, end, out);
    }
}

}  // namespace wavamr::tetra_detail
