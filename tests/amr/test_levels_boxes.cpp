// TreeLevels (levels.h) and block levels for Chombo (boxes.h), checked against
// brute-force computations from the leaves.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <tbb/global_control.h>

#include "amr_test_util.h"
#include "wavamr/amr/boxes.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"

using namespace wavamr;
using namespace amrtest;

namespace {

using Cell = std::array<int, 3>;

/// Brute force: per level >= first, the cells that are an ancestor-or-self of
/// some leaf (leaves coarser than first count as all their level-first
/// descendants), with whether the cell is a leaf.
std::map<int, std::map<Cell, bool>> bruteLevels(const AmrTree& t, int first) {
    const GridHierarchy& g = t.grid;
    std::map<int, std::map<Cell, bool>> out;
    for (std::int64_t i = 0; i < t.leafCount(); ++i) {
        const int l = t.leafLevel(i);
        const Cell lo = t.leafLower(i);
        if (l < first) {
            int n[3], s[3];
            for (int a = 0; a < 3; ++a) {
                s[a] = g.stride(a, first);
                n[a] = g.axis(a).size <= 1 ? 1 : cellExtent(g, a, l) / s[a];
            }
            for (int z = 0; z < n[2]; ++z)
                for (int y = 0; y < n[1]; ++y)
                    for (int x = 0; x < n[0]; ++x)
                        out[first][{lo[0] / s[0] + x, lo[1] / s[1] + y, lo[2] / s[2] + z}] = true;
            continue;
        }
        for (int j = first; j <= l; ++j) {
            Cell c;
            for (int a = 0; a < 3; ++a) c[std::size_t(a)] = lo[std::size_t(a)] / (g.axis(a).size <= 1 ? 1 : g.stride(a, j));
            out[j][c] = j == l;
        }
    }
    return out;
}

void expectLevelsMatch(const AmrTree& t, int first) {
    const TreeLevels tl = treeLevels(t, first);
    const auto brute = bruteLevels(t, first);
    ASSERT_EQ(tl.first, first);
    ASSERT_EQ(int(tl.levels.size()), t.grid.maxLevel() - first + 1);
    for (int j = first; j <= t.grid.maxLevel(); ++j) {
        const LevelCells& L = tl.at(j);
        std::map<Cell, bool> got;
        for (std::int64_t n = 0; n < L.count(); ++n) got[L.cell(n)] = L.leaf[std::size_t(n)];
        const auto it = brute.find(j);
        const std::map<Cell, bool> want = it == brute.end() ? std::map<Cell, bool>() : it->second;
        EXPECT_EQ(got, want) << "level " << j;
        for (std::int64_t n = 0; n < L.count(); ++n) EXPECT_EQ(L.find(L.keys[std::size_t(n)]), n);
    }
}

std::int64_t boxCellsAt(const std::vector<IndexBox>& boxes, const Cell& c) {
    std::int64_t n = 0;
    for (const IndexBox& b : boxes) n += b.contains(c);
    return n;
}

/// Every property levelBoxes promises, checked cell by cell.
void expectValidBlocks(const AmrTree& t, const std::vector<LevelBoxes>& blocks, int buffer) {
    const GridHierarchy& g = t.grid;
    const int R = isotropicLevel(g);
    const auto brute = bruteLevels(t, R);
    std::array<bool, 3> used{};
    for (int a = 0; a < 3; ++a) used[std::size_t(a)] = g.axis(a).size > 1;
    ASSERT_FALSE(blocks.empty());
    // Level 0: the domain, cropped to whole root cells covering the input.
    const std::array<int, 3> d0 = croppedCellDims(g, R, R);
    EXPECT_EQ(blocks[0].domain, (IndexBox{{0, 0, 0}, {d0[0] - 1, d0[1] - 1, d0[2] - 1}}));
    std::int64_t cells0 = 0;
    for (const IndexBox& b : blocks[0].boxes) cells0 += b.cells();
    EXPECT_EQ(cells0, blocks[0].domain.cells());
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const LevelBoxes& B = blocks[b];
        EXPECT_EQ(B.treeLevel, R + int(b));
        // Boxes inside the domain, disjoint, aligned to whole parent cells.
        std::int64_t sum = 0;
        for (std::size_t i = 0; i < B.boxes.size(); ++i) {
            const IndexBox& x = B.boxes[i];
            sum += x.cells();
            for (int a = 0; a < 3; ++a) {
                EXPECT_GE(x.lo[std::size_t(a)], B.domain.lo[std::size_t(a)]);
                EXPECT_LE(x.hi[std::size_t(a)], B.domain.hi[std::size_t(a)]);
                if (b > 0 && used[std::size_t(a)]) {
                    EXPECT_EQ(x.lo[std::size_t(a)] % 2, 0);
                    EXPECT_EQ(x.hi[std::size_t(a)] % 2, 1);
                }
            }
            for (std::size_t k = i + 1; k < B.boxes.size(); ++k) {
                bool overlap = true;
                for (std::size_t a = 0; a < 3; ++a) overlap &= x.lo[a] <= B.boxes[k].hi[a] && B.boxes[k].lo[a] <= x.hi[a];
                EXPECT_FALSE(overlap);
            }
        }
        EXPECT_EQ(sum, B.boxCells);
        // Every cell of the tree on this level inside the domain is covered.
        std::int64_t inDomain = 0;
        const auto it = brute.find(B.treeLevel);
        if (it != brute.end())
            for (const auto& kv : it->second) {
                if (!B.domain.contains(kv.first)) continue;
                ++inDomain;
                EXPECT_EQ(boxCellsAt(B.boxes, kv.first), 1) << "level " << b;
            }
        EXPECT_EQ(B.treeCells, inDomain);
        EXPECT_LE(B.treeCells, B.boxCells);
        // Proper nesting, cell by cell: each fine cell's parent grown by the
        // buffer (inside the domain) is covered by the coarser level.
        if (b > 0)
            for (const IndexBox& f : B.boxes)
                for (int z = f.lo[2]; z <= f.hi[2]; ++z)
                    for (int y = f.lo[1]; y <= f.hi[1]; ++y)
                        for (int x = f.lo[0]; x <= f.hi[0]; ++x) {
                            const Cell p{used[0] ? x / 2 : x, used[1] ? y / 2 : y, used[2] ? z / 2 : z};
                            for (int dz = -buffer; dz <= buffer; ++dz)
                                for (int dy = -buffer; dy <= buffer; ++dy)
                                    for (int dx = -buffer; dx <= buffer; ++dx) {
                                        const Cell q{p[0] + (used[0] ? dx : 0), p[1] + (used[1] ? dy : 0), p[2] + (used[2] ? dz : 0)};
                                        if (!blocks[b - 1].domain.contains(q)) continue;
                                        ASSERT_EQ(boxCellsAt(blocks[b - 1].boxes, q), 1) << "level " << b << " not nested";
                                    }
                        }
        if (b > 0) {
            EXPECT_TRUE(properlyNested(B.boxes, blocks[b - 1].boxes, blocks[b - 1].domain, used, buffer));
        }
    }
    // As many block levels as the tree has levels with cells in the domain.
    int top = R;
    for (const auto& kv : brute)
        for (const auto& c : kv.second)
            if (blocks.size() && croppedCellDims(g, R, kv.first)[0] > c.first[0] && croppedCellDims(g, R, kv.first)[1] > c.first[1] &&
                croppedCellDims(g, R, kv.first)[2] > c.first[2])
                top = std::max(top, kv.first);
    EXPECT_EQ(int(blocks.size()), top - R + 1);
}

}  // namespace

TEST(Levels, MatchTheLeavesAncestorsOnHandMadeAndRandomTrees) {
    // 2-D hand-made (test_complete.cpp's tree), 3-D random, periodic, anisotropic.
    const GridHierarchy g2({9, 9, 1}, {false, false, false}, 2);
    expectLevelsMatch(completeByBisection(fieldWithKept(g2, {{4, 4, 0}, {2, 2, 0}, {4, 6, 0}, {1, 1, 0}})), 0);
    const GridHierarchy g3({17, 17, 17}, {false, false, false}, 2);
    const AmrTree t3 = completeByBisection(randomField(g3, 0.01, 3));
    expectLevelsMatch(t3, 0);
    expectLevelsMatch(t3, 2);  // coarse leaves split down to level 2
    const GridHierarchy gp({16, 13, 1}, {true, false, false}, 2);
    expectLevelsMatch(completeByBisection(randomField(gp, 0.05, 4)), isotropicLevel(gp));
    const GridHierarchy ga({33, 9, 17}, {false, false, false}, 2);  // axes with 5, 3 and 4 levels
    ASSERT_GT(isotropicLevel(ga), 0);
    const AmrTree ta = completeByBisection(randomField(ga, 0.02, 5));
    expectLevelsMatch(ta, 0);
    expectLevelsMatch(ta, isotropicLevel(ga));
}

TEST(Levels, InconsistentTreesAreRejectedNamingTheFormat) {
    const GridHierarchy g({17, 17, 17}, {false, false, false}, 2);
    const AmrTree good = completeByBisection(randomField(g, 0.01, 7));
    ASSERT_NO_THROW(treeLevels(good, 0));
    auto expectBad = [&](AmrTree t, const char* what) {
        try {
            treeLevels(t, 0, "Chombo");
            ADD_FAILURE() << what << ": accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("Chombo: inconsistent AMR tree"), std::string::npos) << e.what();
        }
    };
    const int J = g.maxLevel();
    ASSERT_GT(good.levelLeafCount(J), 1);
    {  // a missing leaf leaves a hole
        AmrTree t = good;
        t.corner.erase(t.corner.begin() + t.levelOffset[std::size_t(J)]);
        t.levelOffset[std::size_t(J + 1)]--;
        expectBad(t, "hole");
    }
    {  // a duplicated leaf
        AmrTree t = good;
        const std::int64_t at = t.levelOffset[std::size_t(J)];
        t.corner.insert(t.corner.begin() + at, t.corner[std::size_t(at)]);
        t.levelOffset[std::size_t(J + 1)]++;
        expectBad(t, "duplicate");
    }
    int coarse = 0;
    while (good.levelLeafCount(coarse) == 0) ++coarse;
    ASSERT_LT(coarse, J);
    {  // a leaf of level J lying inside a coarser leaf (overlap)
        AmrTree t = good;
        const std::uint64_t c = t.corner[std::size_t(t.levelOffset[std::size_t(coarse)])];
        t.corner.insert(t.corner.begin() + t.levelOffset[std::size_t(J)], c);
        t.levelOffset[std::size_t(J + 1)]++;
        std::sort(t.corner.begin() + t.levelOffset[std::size_t(J)], t.corner.end());
        expectBad(t, "overlap");
    }
    {  // a corner off its level's grid
        AmrTree t = good;
        t.corner[std::size_t(t.levelOffset[std::size_t(coarse)])] += 1;
        expectBad(t, "off grid");
    }
    {  // offsets that do not match the leaves
        AmrTree t = good;
        t.levelOffset.pop_back();
        expectBad(t, "offsets");
    }
    {  // a leaf out of order
        AmrTree t = good;
        const std::int64_t a = t.levelOffset[std::size_t(J)];
        std::swap(t.corner[std::size_t(a)], t.corner[std::size_t(a + 1)]);
        expectBad(t, "order");
    }
}

TEST(Levels, CroppedDomainCoversTheInputWithWholeRootCells) {
    // 100 points, order 4: padded to 105 = 13 * 8 + 1, 3 levels; root cells of 8.
    const GridHierarchy g({100, 40, 1}, {false, true, false}, 4);
    ASSERT_EQ(g.axis(0).paddedSize, 105);
    const int R = isotropicLevel(g);
    const int S = g.stride(0, R);
    ASSERT_EQ(S, g.stride(1, R));
    const std::array<int, 3> d = croppedCellDims(g, R, R);
    EXPECT_EQ(d[0], (99 + S - 1) / S);  // the last root cell reaches past index 99
    EXPECT_GE(d[0] * S, 99);
    EXPECT_LT((d[0] - 1) * S, 99);
    EXPECT_EQ(d[1], 40 / S);  // periodic: every cell
    EXPECT_EQ(d[2], 1);
    const std::array<int, 3> d2 = croppedCellDims(g, R, R + 2);
    EXPECT_EQ(d2[0], 4 * d[0]);
    EXPECT_EQ(d2[1], 4 * d[1]);
    EXPECT_EQ(d2[2], 1);
    EXPECT_TRUE(cubicCells(g, {0.5, 0.5, 7.0}));  // the unit axis does not count
    EXPECT_FALSE(cubicCells(g, {0.5, 0.25, 0.5}));
}

TEST(Boxes, CoverTheTreeNestProperlyAndAlignOnRandomTrees) {
    struct Case {
        GridHierarchy g;
        double prob;
        unsigned seed;
    };
    const std::vector<Case> cases = {
        {GridHierarchy({33, 33, 1}, {false, false, false}, 2), 0.01, 1},
        {GridHierarchy({30, 21, 1}, {false, false, false}, 4), 0.03, 2},   // padded, 2-D
        {GridHierarchy({17, 17, 17}, {false, false, false}, 2), 0.004, 3},
        {GridHierarchy({23, 16, 27}, {false, true, false}, 2), 0.003, 4},  // padded and periodic
        {GridHierarchy({33, 9, 17}, {false, false, false}, 2), 0.01, 5},   // anisotropic levels
        {GridHierarchy({129, 129, 1}, {false, false, false}, 4), 0.004, 6},  // deeper: many boxes
    };
    for (const Case& c : cases) {
        const AmrTree t = completeByBisection(randomField(c.g, c.prob, c.seed));
        const TreeLevels tl = treeLevels(t, isotropicLevel(c.g));
        for (double eff : {0.5, 0.7, 0.9}) {
            for (int buffer : {1, 2}) {
                BoxOptions opt;
                opt.efficiency = eff;
                opt.nestingBuffer = buffer;
                SCOPED_TRACE(c.g.describe() + " eff " + std::to_string(eff) + " buffer " + std::to_string(buffer));
                const auto blocks = levelBoxes(tl, c.g, opt);
                EXPECT_GE(blocks.size(), 2u);
                expectValidBlocks(t, blocks, buffer);
            }
        }
    }
}

TEST(Boxes, HigherEfficiencyTargetsGiveMoreBoxesAndTighterCovers) {
    const GridHierarchy g({65, 65, 1}, {false, false, false}, 2);
    const AmrTree t = completeByBisection(randomField(g, 0.002, 11));
    const TreeLevels tl = treeLevels(t, 0);
    BoxOptions lo, hi;
    lo.efficiency = 0.3;
    hi.efficiency = 0.95;
    const auto a = levelBoxes(tl, g, lo), b = levelBoxes(tl, g, hi);
    ASSERT_EQ(a.size(), b.size());
    std::size_t na = 0, nb = 0;
    std::int64_t ca = 0, cb = 0;
    for (std::size_t l = 1; l < a.size(); ++l) {
        na += a[l].boxes.size();
        nb += b[l].boxes.size();
        ca += a[l].boxCells;
        cb += b[l].boxCells;
        EXPECT_EQ(a[l].treeCells, b[l].treeCells);
    }
    EXPECT_LT(na, nb);
    EXPECT_GT(ca, cb);
}

TEST(Boxes, MaxSizeTilesLevelZeroAndLimitsBoxes) {
    const GridHierarchy g({65, 33, 1}, {false, false, false}, 2, 2);  // at most 2 levels: small root cells
    const AmrTree t = completeByBisection(randomField(g, 0.05, 12));
    BoxOptions opt;
    opt.maxSize = 8;
    const auto blocks = levelBoxes(treeLevels(t, 0), g, opt);
    for (const LevelBoxes& B : blocks)
        for (const IndexBox& b : B.boxes)
            for (int a = 0; a < 2; ++a) EXPECT_LE(b.hi[std::size_t(a)] - b.lo[std::size_t(a)] + 1, 8);
    const std::array<int, 3> d = croppedCellDims(g, 0, 0);
    EXPECT_EQ(blocks[0].boxes.size(), std::size_t(((d[0] + 7) / 8) * ((d[1] + 7) / 8)));  // level 0 in 8-cell tiles
    EXPECT_GT(blocks[0].boxes.size(), 1u);
    expectValidBlocks(t, blocks, 1);
}

TEST(Boxes, NestingValidatorCatchesAFineBoxOutsideItsParents) {
    const IndexBox domain{{0, 0, 0}, {15, 15, 0}};
    const std::vector<IndexBox> coarse = {{{0, 0, 0}, {7, 7, 0}}};
    const std::array<bool, 3> used{true, true, false};
    EXPECT_TRUE(properlyNested({{{2, 2, 0}, {11, 11, 0}}}, coarse, domain, used, 1));
    EXPECT_FALSE(properlyNested({{{2, 2, 0}, {15, 13, 0}}}, coarse, domain, used, 1));  // no margin past coarse cell 7
    EXPECT_TRUE(properlyNested({{{0, 0, 0}, {3, 3, 0}}}, coarse, domain, used, 1));     // margin clipped at the domain edge
}

TEST(Boxes, SameBoxesWhateverTheThreadCount) {
    const GridHierarchy g({33, 33, 33}, {false, false, false}, 2);
    const AmrTree t = completeByBisection(randomField(g, 0.001, 13));
    std::vector<LevelBoxes> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = levelBoxes(treeLevels(t, 0), g);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = levelBoxes(treeLevels(t, 0), g);
    }
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t l = 0; l < one.size(); ++l) EXPECT_EQ(one[l].boxes, two[l].boxes);
}
