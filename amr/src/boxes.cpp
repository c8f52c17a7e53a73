#include "wavamr/amr/boxes.h"

#include <algorithm>

#include "wavamr/error.h"

namespace wavamr {
namespace {

IndexBox domainBox(const GridHierarchy& g, int rootLevel, int level) {
    const std::array<int, 3> n = croppedCellDims(g, rootLevel, level);
    IndexBox b;
    for (std::size_t a = 0; a < 3; ++a) {
        b.lo[a] = 0;
        b.hi[a] = n[a] - 1;
    }
    return b;
}

bool inside(const std::array<int, 3>& c, const IndexBox& b) { return b.contains(c); }

/// Cuts @p b into boxes of at most @p maxSize cells per axis (0: no cut), z, y, x order.
std::vector<IndexBox> tile(const IndexBox& b, int maxSize) {
    if (maxSize <= 0) return {b};
    std::vector<IndexBox> out;
    for (int z = b.lo[2]; z <= b.hi[2]; z += maxSize)
        for (int y = b.lo[1]; y <= b.hi[1]; y += maxSize)
            for (int x = b.lo[0]; x <= b.hi[0]; x += maxSize) {
                IndexBox t;
                t.lo = {x, y, z};
                t.hi = {std::min(x + maxSize - 1, b.hi[0]), std::min(y + maxSize - 1, b.hi[1]), std::min(z + maxSize - 1, b.hi[2])};
                out.push_back(t);
            }
    return out;
}

IndexBox coarsen(IndexBox b, const std::array<bool, 3>& used) {
    for (std::size_t a = 0; a < 3; ++a)
        if (used[a]) {
            b.lo[a] >>= 1;  // indices are non-negative: >> is floor division
            b.hi[a] >>= 1;
        }
    return b;
}

IndexBox refine(IndexBox b, const std::array<bool, 3>& used) {
    for (std::size_t a = 0; a < 3; ++a)
        if (used[a]) {
            b.lo[a] = 2 * b.lo[a];
            b.hi[a] = 2 * b.hi[a] + 1;
        }
    return b;
}

IndexBox growClip(IndexBox b, int n, const std::array<bool, 3>& used, const IndexBox& domain) {
    for (std::size_t a = 0; a < 3; ++a)
        if (used[a]) {
            b.lo[a] = std::max(b.lo[a] - n, domain.lo[a]);
            b.hi[a] = std::min(b.hi[a] + n, domain.hi[a]);
        }
    return b;
}

std::int64_t overlapCells(const IndexBox& a, const IndexBox& b) {
    std::int64_t n = 1;
    for (std::size_t k = 0; k < 3; ++k) {
        const int lo = std::max(a.lo[k], b.lo[k]), hi = std::min(a.hi[k], b.hi[k]);
        if (hi < lo) return 0;
        n *= hi - lo + 1;
    }
    return n;
}

}  // namespace

std::vector<LevelBoxes> levelBoxes(const TreeLevels& levels, const GridHierarchy& g, const BoxOptions& opt) {
    const int R = levels.first, J = g.maxLevel();
    if (R < isotropicLevel(g)) throw InputError("block levels need a root level at or finer than the isotropic level " + std::to_string(isotropicLevel(g)));
    std::array<bool, 3> used{};
    for (std::size_t a = 0; a < 3; ++a) used[a] = g.axis(int(a)).size > 1;

    // Cells of each level inside the domain; the finest level with any.
    std::vector<std::int64_t> inDomain(std::size_t(J - R + 1), 0);
    int top = R;
    for (int j = R; j <= J; ++j) {
        const LevelCells& L = levels.at(j);
        const IndexBox d = domainBox(g, R, j);
        std::int64_t n = 0;
        for (std::int64_t t = 0; t < L.count(); ++t) n += inside(L.cell(t), d);
        inDomain[std::size_t(j - R)] = n;
        if (n > 0) top = j;
    }

    std::vector<LevelBoxes> out(std::size_t(top - R + 1));
    for (int j = R; j <= top; ++j) {
        out[std::size_t(j - R)].treeLevel = j;
        out[std::size_t(j - R)].domain = domainBox(g, R, j);
        out[std::size_t(j - R)].treeCells = inDomain[std::size_t(j - R)];
    }
    ClusterOptions co;
    co.efficiency = opt.efficiency;
    co.minSize = opt.minSize;
    co.maxSize = opt.maxSize > 0 ? std::max(1, opt.maxSize / 2) : 0;
    for (int j = top; j > R; --j) {
        LevelBoxes& B = out[std::size_t(j - R)];
        const LevelCells& P = levels.at(j - 1);
        const IndexBox pd = domainBox(g, R, j - 1);
        std::vector<std::array<int, 3>> tags;
        for (std::int64_t t = 0; t < P.count(); ++t) {
            if (P.leaf[std::size_t(t)]) continue;
            const std::array<int, 3> c = P.cell(t);
            if (inside(c, pd)) tags.push_back(c);
        }
        if (j < top)  // nesting margin around the finer level's boxes
            for (const IndexBox& f : out[std::size_t(j + 1 - R)].boxes) {
                const IndexBox m = coarsen(growClip(coarsen(f, used), opt.nestingBuffer, used, B.domain), used);
                for (int z = m.lo[2]; z <= m.hi[2]; ++z)
                    for (int y = m.lo[1]; y <= m.hi[1]; ++y)
                        for (int x = m.lo[0]; x <= m.hi[0]; ++x) tags.push_back({x, y, z});
            }
        for (const IndexBox& c : clusterBoxes(std::move(tags), co)) {
            B.boxes.push_back(refine(c, used));
            B.boxCells += B.boxes.back().cells();
        }
    }
    LevelBoxes& L0 = out.front();
    L0.boxes = tile(L0.domain, opt.maxSize);
    L0.boxCells = L0.domain.cells();
    return out;
}

bool properlyNested(const std::vector<IndexBox>& fine, const std::vector<IndexBox>& coarse, const IndexBox& domain, std::array<bool, 3> refine, int buffer) {
    for (const IndexBox& f : fine) {
        const IndexBox m = growClip(coarsen(f, refine), buffer, refine, domain);
        std::int64_t covered = 0;
        for (const IndexBox& c : coarse) covered += overlapCells(m, c);
        if (covered != m.cells()) return false;
    }
    return true;
}

}  // namespace wavamr
