#include "wavamr/amr/complete.h"

#include <algorithm>
#include <tbb/parallel_sort.h>
#include <unordered_map>
#include <unordered_set>

#include "wavamr/error.h"

namespace wavamr {
namespace {

/// Cell index arithmetic on one level: linear cell ids (x fastest).
struct LevelIndexing {
    int n[3];   ///< cells per axis
    int s[3];   ///< stride of the level's grid per axis (fine cells)
    LevelIndexing(const GridHierarchy& g, int l) {
        for (int a = 0; a < 3; ++a) {
            n[a] = cellCount(g, a, l);
            s[a] = g.stride(a, l);
        }
    }
    std::uint64_t id(int x, int y, int z) const {
        return std::uint64_t(x) + std::uint64_t(n[0]) * (std::uint64_t(y) + std::uint64_t(n[1]) * std::uint64_t(z));
    }
    void unid(std::uint64_t c, int& x, int& y, int& z) const {
        x = int(c % std::uint64_t(n[0]));
        c /= std::uint64_t(n[0]);
        y = int(c % std::uint64_t(n[1]));
        z = int(c / std::uint64_t(n[1]));
    }
};

/// Level-l cells (per axis candidates) whose closure holds fine point p.
/// @return number of candidates per axis in cnt, indices in idx.
void cellsAround(const GridHierarchy& g, const LevelIndexing& lc, const int p[3], int idx[3][2], int cnt[3]) {
    for (int a = 0; a < 3; ++a) {
        cnt[a] = 0;
        if (g.axis(a).size <= 1) {
            idx[a][cnt[a]++] = 0;
            continue;
        }
        const int s = lc.s[a], n = lc.n[a];
        if (p[a] % s != 0) {  // strictly inside one interval
            idx[a][cnt[a]++] = p[a] / s;
            continue;
        }
        const int q = p[a] / s;  // on a grid line: the cells on both sides
        if (g.axis(a).periodic) {
            idx[a][cnt[a]++] = (q - 1 + n) % n;
            if (n > 1) idx[a][cnt[a]++] = q % n;
        } else {
            if (q - 1 >= 0) idx[a][cnt[a]++] = q - 1;
            if (q < n) idx[a][cnt[a]++] = q;
        }
    }
}

void sortUnique(std::vector<std::uint64_t>& v) {
    tbb::parallel_sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

/// Concatenates per-chunk vectors in chunk order.
std::vector<std::uint64_t> concat(std::vector<std::vector<std::uint64_t>>& parts) {
    std::size_t total = 0;
    for (const auto& p : parts) total += p.size();
    std::vector<std::uint64_t> out;
    out.reserve(total);
    for (auto& p : parts) {
        out.insert(out.end(), p.begin(), p.end());
        std::vector<std::uint64_t>().swap(p);
    }
    return out;
}

}  // namespace

AmrTree completeByBisection(const WaveletField& field, const CompleteOptions& options) {
    const GridHierarchy& g = field.grid;
    const int J = g.maxLevel();
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    report(0.0);

    // split[l]: sorted ids of the level-l cells to bisect, l = 0 .. J-1.
    std::vector<std::vector<std::uint64_t>> split(std::size_t(std::max(J, 0)));
    for (int l = J - 1; l >= 0; --l) {
        const LevelIndexing lc(g, l);
        // (a) cells whose closure holds a kept point of level l+1.
        const std::int64_t b = field.groupOffset[std::size_t((l + 1) * 8)];
        const std::int64_t e = field.groupOffset[std::size_t((l + 1) * 8 + 8)];
        const std::int64_t chunk = 1 << 14;
        const std::int64_t nChunks = (e - b + chunk - 1) / chunk;
        std::vector<std::vector<std::uint64_t>> parts(std::size_t(nChunks + 1));
        parallelFor(0, nChunks, [&](std::int64_t c) {
            auto& out = parts[std::size_t(c)];
            const std::int64_t end = std::min(e, b + (c + 1) * chunk);
            for (std::int64_t t = b + c * chunk; t < end; ++t) {
                int p[3];
                g.unlinear(std::int64_t(field.index[std::size_t(t)]), p[0], p[1], p[2]);
                int idx[3][2], cnt[3];
                cellsAround(g, lc, p, idx, cnt);
                for (int qz = 0; qz < cnt[2]; ++qz)
                    for (int qy = 0; qy < cnt[1]; ++qy)
                        for (int qx = 0; qx < cnt[0]; ++qx) out.push_back(lc.id(idx[0][qx], idx[1][qy], idx[2][qz]));
            }
        });
        // (b) parents of the split cells of level l+1 (ancestors are split).
        if (l + 1 <= J - 1) {
            const LevelIndexing fc(g, l + 1);
            const bool r[3] = {g.refines(0, l + 1), g.refines(1, l + 1), g.refines(2, l + 1)};
            auto& out = parts.back();
            out.reserve(split[std::size_t(l + 1)].size());
            std::uint64_t last = ~std::uint64_t(0);
            for (std::uint64_t c : split[std::size_t(l + 1)]) {
                int x, y, z;
                fc.unid(c, x, y, z);
                const std::uint64_t pid = lc.id(r[0] ? x / 2 : x, r[1] ? y / 2 : y, r[2] ? z / 2 : z);
                if (pid != last) out.push_back(pid);
                last = pid;
            }
        }
        split[std::size_t(l)] = concat(parts);
        sortUnique(split[std::size_t(l)]);
        report(40.0 * (J - l) / std::max(J, 1));
    }

    // Leaves: unsplit roots, then per level the unsplit children of split cells.
    AmrTree tree;
    tree.grid = g;
    tree.levelOffset.assign(std::size_t(J + 2), 0);
    std::vector<std::uint64_t>& corner = tree.corner;
    {
        const LevelIndexing lc(g, 0);
        const std::uint64_t total = std::uint64_t(levelCellCount(g, 0));
        const std::vector<std::uint64_t> none;
        const std::vector<std::uint64_t>& s0 = J > 0 ? split[0] : none;
        std::size_t k = 0;
        for (std::uint64_t c = 0; c < total; ++c) {
            if (k < s0.size() && s0[k] == c) {
                ++k;
                continue;
            }
            int x, y, z;
            lc.unid(c, x, y, z);
            corner.push_back(std::uint64_t(g.linear(x * lc.s[0], y * lc.s[1], z * lc.s[2])));
        }
        tree.levelOffset[1] = tree.leafCount();
    }
    for (int l = 1; l <= J; ++l) {
        const LevelIndexing pc(g, l - 1), lc(g, l);
        const bool r[3] = {g.refines(0, l), g.refines(1, l), g.refines(2, l)};
        const std::vector<std::uint64_t>& parents = split[std::size_t(l - 1)];
        int nk[3];
        for (int a = 0; a < 3; ++a) nk[a] = r[a] ? 2 : 1;
        const int perParent = nk[0] * nk[1] * nk[2];
        std::vector<std::uint64_t> children(parents.size() * std::size_t(perParent));
        parallelFor(0, std::int64_t(parents.size()), [&](std::int64_t t) {
            int x, y, z;
            pc.unid(parents[std::size_t(t)], x, y, z);
            std::size_t at = std::size_t(t) * std::size_t(perParent);
            for (int dz = 0; dz < nk[2]; ++dz)
                for (int dy = 0; dy < nk[1]; ++dy)
                    for (int dx = 0; dx < nk[0]; ++dx)
                        children[at++] = lc.id(r[0] ? 2 * x + dx : x, r[1] ? 2 * y + dy : y, r[2] ? 2 * z + dz : z);
        }, 1024);
        tbb::parallel_sort(children.begin(), children.end());
        const std::vector<std::uint64_t> none;
        const std::vector<std::uint64_t>& sl = l < J ? split[std::size_t(l)] : none;
        std::vector<std::uint64_t> leaves;
        leaves.reserve(children.size() - std::min(children.size(), sl.size()));
        std::set_difference(children.begin(), children.end(), sl.begin(), sl.end(), std::back_inserter(leaves));
        std::vector<std::uint64_t>().swap(children);
        const std::size_t base = corner.size();
        corner.resize(base + leaves.size());
        parallelFor(0, std::int64_t(leaves.size()), [&](std::int64_t t) {
            int x, y, z;
            lc.unid(leaves[std::size_t(t)], x, y, z);
            corner[base + std::size_t(t)] = std::uint64_t(g.linear(x * lc.s[0], y * lc.s[1], z * lc.s[2]));
        }, 4096);
        tree.levelOffset[std::size_t(l + 1)] = tree.leafCount();
        if (l - 1 >= 0) std::vector<std::uint64_t>().swap(split[std::size_t(l - 1)]);
        report(40.0 + 60.0 * l / J);
    }
    report(100.0);
    return tree;
}

// ---------------------------------------------------------------------------
// Validator. Written from the definitions, not from the algorithm above: leaves
// are looked up in a hash set of (level, lower corner), ancestors are walked
// by rounding corners down to coarser grids.

namespace {

std::uint64_t cellKey(int level, std::uint64_t cornerIndex) { return (cornerIndex << 6) | std::uint64_t(level); }

/// Lower corner of the level-l cell holding (in its half-open span) fine point p.
std::uint64_t enclosing(const GridHierarchy& g, int l, const int p[3]) {
    int c[3];
    for (int a = 0; a < 3; ++a) {
        const int s = g.axis(a).size <= 1 ? 1 : g.stride(a, l);
        int q = p[a] / s;
        if (!g.axis(a).periodic && g.axis(a).size > 1) q = std::min(q, cellCount(g, a, l) - 1);
        c[a] = q * s;
    }
    return std::uint64_t(g.linear(c[0], c[1], c[2]));
}

}  // namespace

bool isComplete(const AmrTree& tree, const WaveletField& field, std::string* why) {
    auto fail = [&](const std::string& w) {
        if (why) *why = w;
        return false;
    };
    const GridHierarchy& g = tree.grid;
    const int J = g.maxLevel();
    if (!sameGrid(g, field.grid)) return fail("the tree's grid is not the field's");
    if (tree.levelOffset.size() != std::size_t(J + 2) || tree.levelOffset.front() != 0 ||
        tree.levelOffset.back() != tree.leafCount())
        return fail("level offsets do not cover the leaves");

    // (1) Leaves on their grid, sorted, unique; volume adds up; no nesting.
    std::unordered_set<std::uint64_t> leaves;
    leaves.reserve(std::size_t(tree.leafCount()) * 2);
    unsigned __int128 volume = 0;
    for (int l = 0; l <= J; ++l) {
        if (tree.levelOffset[std::size_t(l + 1)] < tree.levelOffset[std::size_t(l)]) return fail("level offsets decrease");
        unsigned __int128 cellVolume = 1;
        for (int a = 0; a < 3; ++a)
            if (g.axis(a).size > 1) cellVolume *= unsigned(cellExtent(g, a, l));
        for (std::int64_t t = tree.levelOffset[std::size_t(l)]; t < tree.levelOffset[std::size_t(l + 1)]; ++t) {
            if (tree.corner[std::size_t(t)] >= std::uint64_t(g.paddedCount())) return fail("leaf corner out of range");
            if (t > tree.levelOffset[std::size_t(l)] && tree.corner[std::size_t(t)] <= tree.corner[std::size_t(t - 1)])
                return fail("leaves of level " + std::to_string(l) + " not sorted or repeated");
            const std::array<int, 3> lo = tree.leafLower(t);
            for (int a = 0; a < 3; ++a) {
                if (g.axis(a).size <= 1) continue;
                const int s = g.stride(a, l);
                if (lo[a] % s != 0 || lo[a] / s >= cellCount(g, a, l))
                    return fail("leaf " + std::to_string(t) + " is not a level-" + std::to_string(l) + " cell");
            }
            leaves.insert(cellKey(l, tree.corner[std::size_t(t)]));
            volume += cellVolume;
        }
    }
    unsigned __int128 domain = 1;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) domain *= unsigned(g.axis(a).periodic ? g.axis(a).paddedSize : g.axis(a).paddedSize - 1);
    if (volume != domain) return fail("the leaves do not tile the domain (volumes differ)");
    // Distinct cells of a hierarchy nest or have disjoint interiors: with the
    // right total volume, no leaf inside another means an exact tiling.
    for (std::int64_t t = 0; t < tree.leafCount(); ++t) {
        const int l = tree.leafLevel(t);
        const std::array<int, 3> lo = tree.leafLower(t);
        const int p[3] = {lo[0], lo[1], lo[2]};
        for (int m = 0; m < l; ++m)
            if (leaves.count(cellKey(m, enclosing(g, m, p))))
                return fail("leaf " + std::to_string(t) + " lies inside a coarser leaf");
    }

    // Kept points: coarse points (level 0) and details.
    auto forEachKept = [&](auto&& f) {
        for (int j = 1; j <= J; ++j)
            for (std::int64_t t = field.groupOffset[std::size_t(j * 8)]; t < field.groupOffset[std::size_t(j * 8 + 8)]; ++t) {
                int p[3];
                g.unlinear(std::int64_t(field.index[std::size_t(t)]), p[0], p[1], p[2]);
                if (!f(j, p)) return false;
            }
        return true;
    };

    // (2) No leaf coarser than a kept point holds it in its closure. The
    // level-m cells whose closure holds p: per axis the interval containing p,
    // and the one before it when p is on a level-m grid line.
    std::string bad;
    auto closureCells = [&](int m, const int p[3], auto&& f) {
        int cand[3][2], cnt[3];
        for (int a = 0; a < 3; ++a) {
            cnt[a] = 0;
            if (g.axis(a).size <= 1) {
                cand[a][cnt[a]++] = 0;
                continue;
            }
            const int s = g.stride(a, m), n = cellCount(g, a, m);
            const int q = p[a] / s;
            const bool onLine = p[a] % s == 0;
            if (g.axis(a).periodic) {
                cand[a][cnt[a]++] = (q % n) * s;
                if (onLine && n > 1) cand[a][cnt[a]++] = ((q - 1 + n) % n) * s;
            } else {
                if (q < n) cand[a][cnt[a]++] = q * s;
                if (onLine && q >= 1) cand[a][cnt[a]++] = (q - 1) * s;
            }
        }
        for (int z = 0; z < cnt[2]; ++z)
            for (int y = 0; y < cnt[1]; ++y)
                for (int x = 0; x < cnt[0]; ++x)
                    if (!f(std::uint64_t(g.linear(cand[0][x], cand[1][y], cand[2][z])))) return false;
        return true;
    };
    const bool keptOk = forEachKept([&](int j, const int p[3]) {
        for (int m = 0; m < j; ++m) {
            const bool ok = closureCells(m, p, [&](std::uint64_t c) { return leaves.count(cellKey(m, c)) == 0; });
            if (!ok) {
                bad = "kept point (" + std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2]) +
                      ") of level " + std::to_string(j) + " lies in a leaf of level " + std::to_string(m);
                return false;
            }
        }
        return true;
    });
    if (!keptOk) return fail(bad);

    // (3) Minimal: every split cell holds a kept point of a finer level. Mark,
    // for each kept point of level j, the cells of levels < j around it as
    // justified; every ancestor of a leaf must be justified.
    std::unordered_set<std::uint64_t> justified;
    forEachKept([&](int j, const int p[3]) {
        for (int m = 0; m < j; ++m)
            closureCells(m, p, [&](std::uint64_t c) {
                justified.insert(cellKey(m, c));
                return true;
            });
        return true;
    });
    for (std::int64_t t = 0; t < tree.leafCount(); ++t) {
        const int l = tree.leafLevel(t);
        const std::array<int, 3> lo = tree.leafLower(t);
        const int p[3] = {lo[0], lo[1], lo[2]};
        for (int m = 0; m < l; ++m)
            if (!justified.count(cellKey(m, enclosing(g, m, p))))
                return fail("leaf " + std::to_string(t) + " of level " + std::to_string(l) +
                            " has a level-" + std::to_string(m) + " ancestor with no kept point of a finer level: not minimal");
    }
    return true;
}

}  // namespace wavamr
