#include <gtest/gtest.h>

#include "wavamr/error.h"
#include "wavamr/wavelet/grid.h"

using namespace wavamr;

TEST(AxisLayout, BoundedAdmissibleSizesAreNotPadded) {
    // 257 = 4*64+1, 65 = 4*16+1, 25 = 3*8+1: already m*2^L+1 with m in range.
    EXPECT_EQ(chooseAxisLayout(257, false, 4).paddedSize, 257);
    EXPECT_EQ(chooseAxisLayout(257, false, 4).levels, 6);
    EXPECT_EQ(chooseAxisLayout(65, false, 4).paddedSize, 65);
    EXPECT_EQ(chooseAxisLayout(25, false, 4).levels, 3);
}

TEST(AxisLayout, EvenAndPrimeSizesAreEmbeddedInTheNextAdmissibleSize) {
    const AxisLayout a = chooseAxisLayout(256, false, 4);
    EXPECT_EQ(a.paddedSize, 257);
    const AxisLayout b = chooseAxisLayout(101, false, 4);  // prime
    EXPECT_GE(b.paddedSize, 101);
    const int m = (b.paddedSize - 1) >> b.levels;
    EXPECT_EQ(m << b.levels, b.paddedSize - 1);
    EXPECT_GE(m, 3);
    EXPECT_LE(b.paddedSize - 101, 101 / 7 + 1);  // at most about 1/7 extra
}

TEST(AxisLayout, PeriodicAxesAreNeverPadded) {
    EXPECT_EQ(chooseAxisLayout(256, true, 4).levels, 6);  // 256 = 4*2^6
    EXPECT_EQ(chooseAxisLayout(256, true, 4).paddedSize, 256);
    EXPECT_EQ(chooseAxisLayout(97, true, 4).levels, 0);   // odd: no level
}

TEST(GridHierarchy, AnisotropicAxesStopAtTheirCoarseSize) {
    GridHierarchy g({129, 129, 25}, {false, false, false}, 4);
    EXPECT_EQ(g.axis(0).levels, 5);
    EXPECT_EQ(g.axis(2).levels, 3);
    EXPECT_EQ(g.maxLevel(), 5);
    // z refines only at the three finest levels.
    EXPECT_FALSE(g.refines(2, 1));
    EXPECT_FALSE(g.refines(2, 2));
    EXPECT_TRUE(g.refines(2, 3));
    EXPECT_EQ(g.count(2, 0), 4);
    EXPECT_EQ(g.count(2, 2), 4);
    EXPECT_EQ(g.count(2, 5), 25);
    EXPECT_EQ(g.count(0, 0), 5);
}

TEST(GridHierarchy, LevelsAndFamiliesPartitionThePoints) {
    GridHierarchy g({17, 9, 5}, {false, false, false}, 2);
    std::vector<std::int64_t> perLevel(std::size_t(g.maxLevel() + 1), 0);
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 17; ++i) {
                const int l = g.pointLevel(i, j, k);
                ++perLevel[std::size_t(l)];
                if (l > 0) EXPECT_NE(g.family(i, j, k), 0);
            }
    for (int l = 0; l <= g.maxLevel(); ++l)
        EXPECT_EQ(perLevel[std::size_t(l)], g.levelCount(l) - (l ? g.levelCount(l - 1) : 0)) << "level " << l;
}

TEST(GridHierarchy, RejectsZeroSizeAndBadOrder) {
    EXPECT_THROW(GridHierarchy({0, 4, 4}, {false, false, false}, 4), InputError);
    EXPECT_THROW(GridHierarchy({8, 8, 8}, {false, false, false}, 3), InputError);
}
