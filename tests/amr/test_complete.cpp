#include <gtest/gtest.h>

#include "amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/nodes.h"

using namespace wavamr;
using namespace amrtest;

namespace {
std::vector<std::int64_t> perLevel(const AmrTree& t) {
    std::vector<std::int64_t> v;
    for (int j = 0; j <= t.grid.maxLevel(); ++j) v.push_back(t.levelLeafCount(j));
    return v;
}
}  // namespace

// 9x9, order 2: one root cell [0,8]^2, levels 0..3 (strides 8, 4, 2, 1).
// Kept: A (4,4) level 1 splits the root; B (2,2) level 2 splits [0,4]^2;
// C (4,6) level 2 lies on the edge x=4 and splits both [0,4]x[4,8] and
// [4,8]x[4,8]; D (1,1) level 3 splits [0,2]^2. Worked out on paper:
// leaves L1: 1 ([4,8]x[0,4]), L2: 12-1 = 11, L3: 4 -> 16 cells;
// nodes {0,2,4}^2 (9) + {0,2,4}x{6,8} (6) + {6,8}x{4,6,8} (6) + {0,1,2}^2 less
// the 4 already there (5) + (8,0) (1) = 27; kept 4 coarse + 4 details = 8, so
// 19 white circles.
TEST(Complete, HandMade2DCountsMatchThePaperRule) {
    const GridHierarchy g({9, 9, 1}, {false, false, false}, 2);
    ASSERT_EQ(g.maxLevel(), 3);
    ASSERT_EQ(g.pointLevel(4, 6, 0), 2);
    const WaveletField f = fieldWithKept(g, {{4, 4, 0}, {2, 2, 0}, {4, 6, 0}, {1, 1, 0}});
    ASSERT_EQ(f.keptCount(), 8);
    const AmrTree t = completeByBisection(f);
    EXPECT_EQ(t.leafCount(), 16);
    EXPECT_EQ(perLevel(t), (std::vector<std::int64_t>{0, 1, 11, 4}));
    const AmrNodes n = amrNodes(t);
    EXPECT_EQ(n.count(), 27);
    EXPECT_EQ(n.distinctCount(), 27);
    std::string why;
    EXPECT_TRUE(isComplete(t, f, &why)) << why;
    // The level-1 leaf is the one no kept point touches.
    EXPECT_EQ(t.leafLower(t.levelOffset[1]), (std::array<int, 3>{4, 0, 0}));
    // Every kept point is a node.
    for (auto p : {std::array<int, 3>{4, 4, 0}, {2, 2, 0}, {4, 6, 0}, {1, 1, 0}, {0, 0, 0}, {8, 8, 0}})
        EXPECT_GE(n.find(n.key(p[0], p[1], p[2])), 0);
    // (6,4) is a hanging node on the edge of the level-1 leaf; (6,2) is no node.
    EXPECT_GE(n.find(n.key(6, 4, 0)), 0);
    EXPECT_LT(n.find(n.key(6, 2, 0)), 0);
}

// 9^3, order 2. Kept: (4,4,4) level 1 splits the root into 8; (4,4,2) level 2
// lies on the edge x=y=4 in the lower half and splits the 4 level-1 cells
// around that edge (32 children); (1,1,1) level 3 splits [0,2]^3. Leaves: L1 4,
// L2 31, L3 8 = 43. Nodes: {0..8 step 2}^2 x {0,2,4} (75) + {0,4,8}^2 x {8} (9)
// + {0,1,2}^3 less {0,2}^3 (19) = 103.
TEST(Complete, HandMade3DCountsMatchThePaperRule) {
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    const WaveletField f = fieldWithKept(g, {{4, 4, 4}, {4, 4, 2}, {1, 1, 1}});
    const AmrTree t = completeByBisection(f);
    EXPECT_EQ(t.leafCount(), 43);
    EXPECT_EQ(perLevel(t), (std::vector<std::int64_t>{0, 4, 31, 8}));
    EXPECT_EQ(amrNodes(t).count(), 103);
    std::string why;
    EXPECT_TRUE(isComplete(t, f, &why)) << why;
}

// Periodic x (8 points, 2 levels) with bounded y (9 points, 3 levels): x does
// not refine at level 1 (anisotropic). Roots: [0,4]x[0,8] and [4,8]x[0,8] (the
// latter wraps). (0,4) level 1 lies on the seam x=0 and splits both roots
// along y only; (6,2) level 2 splits [4,8]x[0,4] into 4. Leaves L1 3, L2 4.
// Mesh nodes with the duplicate plane x=8: 14; distinct points 11 ((8,2) has
// no twin (0,2): a hanging node across the seam).
TEST(Complete, PeriodicAnisotropicHandMade) {
    const GridHierarchy g({8, 9, 1}, {true, false, false}, 2);
    ASSERT_EQ(g.axis(0).levels, 2);
    ASSERT_EQ(g.axis(1).levels, 3);
    ASSERT_FALSE(g.refines(0, 1));
    EXPECT_EQ(isotropicLevel(g), 1);
    const WaveletField f = fieldWithKept(g, {{0, 4, 0}, {6, 2, 0}});
    const AmrTree t = completeByBisection(f);
    EXPECT_EQ(perLevel(t), (std::vector<std::int64_t>{0, 3, 4, 0}));
    const AmrNodes n = amrNodes(t);
    EXPECT_EQ(n.dims(), (std::array<int, 3>{9, 9, 1}));
    EXPECT_EQ(n.count(), 14);
    EXPECT_EQ(n.distinctCount(), 11);
    EXPECT_GE(n.find(n.key(8, 2, 0)), 0);
    EXPECT_LT(n.find(n.key(0, 2, 0)), 0);
    std::string why;
    EXPECT_TRUE(isComplete(t, f, &why)) << why;
}

TEST(Complete, NoDetailsGivesTheRootCells) {
    const GridHierarchy g({17, 9, 5}, {false, false, false}, 2);
    const WaveletField f = fieldWithKept(g, {});
    const AmrTree t = completeByBisection(f);
    EXPECT_EQ(t.leafCount(), levelCellCount(g, 0));
    EXPECT_EQ(t.levelLeafCount(0), t.leafCount());
    EXPECT_TRUE(isComplete(t, f));
}

TEST(Complete, EverythingKeptGivesTheUniformFineGrid) {
    for (bool periodic : {false, true}) {
        const GridHierarchy g({16, 12, 8}, {periodic, periodic, periodic}, 2);
        const WaveletField f = randomField(g, 1.1, 3);
        const AmrTree t = completeByBisection(f);
        EXPECT_EQ(t.leafCount(), levelCellCount(g, g.maxLevel())) << g.describe();
        EXPECT_EQ(t.levelLeafCount(g.maxLevel()), t.leafCount());
        EXPECT_TRUE(isComplete(t, f));
    }
}

// Random kept sets against the brute-force completion, over dimensions,
// orders, periodic and padded axes and densities.
TEST(Complete, RandomKeptSetsMatchBruteForce) {
    struct Case {
        std::array<int, 3> dims;
        std::array<bool, 3> periodic;
        int order;
    };
    const std::vector<Case> cases = {
        {{17, 17, 1}, {false, false, false}, 2}, {{16, 9, 1}, {true, false, false}, 2},
        {{13, 1, 11}, {false, false, false}, 4}, {{9, 9, 9}, {false, false, false}, 2},
        {{16, 16, 8}, {true, true, true}, 2},    {{20, 14, 11}, {false, false, false}, 4},
        {{33, 1, 1}, {false, false, false}, 2},  {{24, 17, 9}, {true, false, false}, 4},
        {{33, 33, 17}, {false, true, false}, 2},
    };
    unsigned seed = 1;
    for (const Case& c : cases)
        for (double prob : {0.01, 0.05, 0.2}) {
            const GridHierarchy g(c.dims, c.periodic, c.order);
            const WaveletField f = randomField(g, prob, seed++);
            const AmrTree t = completeByBisection(f);
            EXPECT_EQ(leafSet(t), bruteForceLeaves(f)) << g.describe() << " p=" << prob;
            std::string why;
            EXPECT_TRUE(isComplete(t, f, &why)) << g.describe() << ": " << why;
        }
}

TEST(Complete, ValidatorRejectsBrokenTrees) {
    const GridHierarchy g({17, 17, 9}, {false, false, false}, 2);
    const WaveletField f = randomField(g, 0.03, 11);
    const AmrTree t = completeByBisection(f);
    ASSERT_TRUE(isComplete(t, f));
    std::string why;

    // A missing leaf: the tiling has a hole.
    AmrTree hole = t;
    hole.corner.erase(hole.corner.begin() + hole.levelOffset[2]);
    for (std::size_t j = 3; j < hole.levelOffset.size(); ++j) --hole.levelOffset[j];
    EXPECT_FALSE(isComplete(hole, f, &why));
    EXPECT_NE(why.find("tile"), std::string::npos) << why;

    // Coarsening: merge every leaf into the uniform root grid; kept points lost.
    EXPECT_FALSE(isComplete(uniformTree(g, 0), f, &why));
    EXPECT_NE(why.find("kept point"), std::string::npos) << why;

    // Over-refined: the uniform fine grid holds every kept point but is not minimal.
    EXPECT_FALSE(isComplete(uniformTree(g, g.maxLevel()), f, &why));
    EXPECT_NE(why.find("minimal"), std::string::npos) << why;

    // Another field's grid.
    const WaveletField other = randomField(GridHierarchy({17, 17, 9}, {false, false, false}, 4), 0.03, 11);
    EXPECT_FALSE(isComplete(t, other, &why));
}

TEST(Tree, RefineToKeepsTheTilingAndSplitsCoarseLeaves) {
    const GridHierarchy g({16, 33, 1}, {true, false, false}, 2);
    const WaveletField f = randomField(g, 0.02, 5);
    const AmrTree t = completeByBisection(f);
    const int iso = isotropicLevel(g);
    ASSERT_GT(iso, 0);
    const AmrTree r = refineTo(t, iso);
    for (int j = 0; j < iso; ++j) EXPECT_EQ(r.levelLeafCount(j), 0);
    for (int j = iso + 1; j <= g.maxLevel(); ++j) EXPECT_EQ(r.levelLeafCount(j), t.levelLeafCount(j));
    // Same area, every corner of t is still a node of r.
    const AmrNodes a = amrNodes(t), b = amrNodes(r);
    for (std::uint64_t k : a.keys()) EXPECT_GE(b.find(k), 0);
    std::int64_t area = 0;
    for (std::int64_t i = 0; i < r.leafCount(); ++i) {
        const int l = r.leafLevel(i);
        area += std::int64_t(cellExtent(g, 0, l)) * cellExtent(g, 1, l);
    }
    EXPECT_EQ(area, 16 * 32);
    for (std::int64_t i = 1; i < r.leafCount(); ++i)
        if (r.leafLevel(i) == r.leafLevel(i - 1)) {
            EXPECT_LT(r.corner[std::size_t(i - 1)], r.corner[std::size_t(i)]);
        }
}

TEST(Tree, IsotropicLevel) {
    EXPECT_EQ(isotropicLevel(GridHierarchy({33, 33, 33}, {false, false, false}, 2)), 0);
    // x has 5 levels, y 3 (9 points, order 2): y refines from level 5-3+1 = 3.
    const GridHierarchy g({33, 9, 1}, {false, false, false}, 2);
    EXPECT_EQ(isotropicLevel(g), g.maxLevel() - g.axis(1).levels);
    for (int j = isotropicLevel(g) + 1; j <= g.maxLevel(); ++j) EXPECT_TRUE(g.refines(0, j) && g.refines(1, j));
}
