// The conforming tetrahedralisation: no cracks (face matching and an
// independent brute-force T-junction search), no inverted cell, the domain's
// volume, exact values at added points, thread-count independence; and the
// six-tetra split's cracks on the same trees, for contrast.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "tetra_test_util.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using namespace tetratest;

namespace {

/// Checks everything a conforming mesh promises on a (small) field and returns the stats.
ConformingStats expectConforming(const WaveletField& f, bool bruteForce = true, bool expectCracksInSixTetra = true) {
    const Pipeline p = pipeline(f);
    ConformingStats st;
    const CellMesh m = conforming(p, f, &st);
    const MeshCheck c = checkMesh(m);
    std::string why;
    EXPECT_TRUE(isConforming(m, &why)) << why;
    EXPECT_EQ(c.unmatchedInteriorFaces, 0);
    EXPECT_EQ(c.inverted, 0);
    EXPECT_EQ(c.overusedFaces, 0);
    EXPECT_EQ(c.foldedFaces, 0);
    EXPECT_NEAR(c.volume, c.domainVolume, 1e-9 * c.domainVolume);
    EXPECT_EQ(c.usedPoints, c.points);
    EXPECT_EQ(st.cells, m.cellCount());
    EXPECT_EQ(st.leaves, std::int64_t(croppedLeaves(p.tree).size()));
    EXPECT_EQ(st.fiveSplit + st.cornerCone + st.centreCone, st.leaves);
    EXPECT_EQ(m.nodeCount(), p.nodes.count() + st.extraPoints);
    // Node values are the nodes' exact values, untouched.
    for (std::int64_t n = 0; n < p.nodes.count(); ++n) EXPECT_EQ(m.values[std::size_t(n)], p.values[std::size_t(n)]);
    // Added points carry the thresholded field there: trilinear of decode().
    if (st.extraPoints > 0) {
        const std::vector<double> dec = decode(f);
        for (std::int64_t n = p.nodes.count(); n < m.nodeCount(); ++n) {
            const double x = m.points[std::size_t(3 * n)], y = m.points[std::size_t(3 * n + 1)], z = m.points[std::size_t(3 * n + 2)];
            EXPECT_NEAR(m.values[std::size_t(n)], trilinearOfDecode(f, dec, x, y, z), 1e-9) << x << " " << y << " " << z;
        }
    }
    if (bruteForce) {
        EXPECT_EQ(tJunctions(m), 0);
    }
    const CellMesh six = sixTetra(p, f);
    const MeshCheck cs = checkMesh(six);
    EXPECT_EQ(cs.inverted, 0);
    EXPECT_NEAR(cs.volume, cs.domainVolume, 1e-9 * cs.domainVolume);
    if (expectCracksInSixTetra) {
        EXPECT_GT(cs.unmatchedInteriorFaces, 0);
        EXPECT_FALSE(isConforming(six));
        if (bruteForce) {
            EXPECT_GT(tJunctions(six), 0);
        }
    }
    return st;
}

}  // namespace

// 9^3, order 2: one root [0,8]^3 with strides 8, 4, 2, 1. (2,2,2) is a level-2
// point inside [0,4]^3: that level-1 cell is split, next to seven coarse ones.
TEST(Conforming, OneRefinedCellNextToCoarseOnes) {
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    const WaveletField f = amrtest::fieldWithKept(g, {{2, 2, 2}});
    const ConformingStats st = expectConforming(f);
    EXPECT_EQ(st.leaves, 15);
    // The eight fine leaves and the level-1 leaf far from them have no hanging node.
    EXPECT_GE(st.fiveSplit, 9);
    EXPECT_EQ(st.hangingLeaves, 6);
    EXPECT_EQ(st.extraPoints, 0);
}

// Level jumps of two: (3,3,3) (level 3) splits [2,4]^3 at level 2, whose
// faces x=4, y=4, z=4 touch level-1 leaves; (1,1,1) refines a corner too.
TEST(Conforming, DeeperLevelJumps) {
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    expectConforming(amrtest::fieldWithKept(g, {{3, 3, 3}}));
    expectConforming(amrtest::fieldWithKept(g, {{3, 3, 3}, {1, 1, 1}, {7, 1, 5}}));
    // A kept point on a face and one on an edge: both sides refined.
    expectConforming(amrtest::fieldWithKept(g, {{4, 3, 3}, {5, 4, 4}}));
    // 33^3 (strides 32..1): a level-5 point next to a level-1 region (jump of 4).
    const GridHierarchy g5({33, 33, 33}, {false, false, false}, 2);
    ASSERT_EQ(g5.maxLevel(), 5);
    expectConforming(amrtest::fieldWithKept(g5, {{15, 15, 15}}), false);
    expectConforming(amrtest::fieldWithKept(g5, {{15, 15, 15}, {17, 9, 31}, {1, 31, 16}}), false);
}

// Every single kept point of a small grid, one at a time: all configurations
// of one refinement path, on faces, edges and corners of the coarse cells.
TEST(Conforming, EverySingleKeptPoint) {
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    for (int z = 0; z <= 8; ++z)
        for (int y = 0; y <= 8; ++y)
            for (int x = 0; x <= 8; ++x) {
                if (g.pointLevel(x, y, z) == 0) continue;
                SCOPED_TRACE(testing::Message() << x << "," << y << "," << z);
                expectConforming(amrtest::fieldWithKept(g, {{x, y, z}}), (x + y + z) % 7 == 0, false);
            }
}

TEST(Conforming, RandomTrees) {
    for (unsigned seed = 1; seed <= 12; ++seed) {
        SCOPED_TRACE(seed);
        const GridHierarchy g({17, 17, 17}, {false, false, false}, seed % 2 ? 2 : 4);
        expectConforming(amrtest::randomField(g, 0.004 + 0.002 * (seed % 4), seed), seed <= 3);
    }
}

// Axes with different level counts refine at different levels (cells with 2
// or 4 children, faces split along one axis only).
TEST(Conforming, AnisotropicGrids) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
        SCOPED_TRACE(seed);
        const GridHierarchy g({33, 9, 5}, {false, false, false}, 2);
        ASSERT_NE(g.axis(0).levels, g.axis(2).levels);
        expectConforming(amrtest::randomField(g, 0.02, seed), seed <= 2);
    }
    // Only x refines at the finest levels: leaves finer across an x-face only.
    const GridHierarchy g({33, 5, 5}, {false, false, false}, 2);
    expectConforming(amrtest::fieldWithKept(g, {{1, 0, 0}, {17, 2, 2}, {30, 4, 1}}));
}

// Bounded axes padded past the input (12 -> 13, 10 -> 11, 20 -> 25): leaves
// crossing the last index are clipped; clip planes carry their own nodes.
TEST(Conforming, PaddedGrids) {
    for (unsigned seed = 1; seed <= 8; ++seed) {
        SCOPED_TRACE(seed);
        const GridHierarchy g({12, 10, 20}, {false, false, false}, seed % 2 ? 2 : 4);
        ASSERT_TRUE(g.padded());
        expectConforming(amrtest::randomField(g, 0.01 + 0.01 * (seed % 3), seed), seed <= 3);
    }
}

// Periodic axes: the seam plane is a boundary of the emitted box.
TEST(Conforming, PeriodicGrids) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
        SCOPED_TRACE(seed);
        const GridHierarchy g({16, 12, 17}, {true, true, false}, 2);
        expectConforming(amrtest::randomField(g, 0.01, seed), seed <= 2);
    }
}

// A smooth adaptive field: conforming costs at most 1.5x the six-tetra split's
// cells (the goal), with few added points.
TEST(Conforming, SmoothFieldCellBudget) {
    const int n = 33;
    std::vector<double> v(std::size_t(n * n * n));
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double r2 = (i - 12.3) * (i - 12.3) + (j - 17.1) * (j - 17.1) + (k - 15.7) * (k - 15.7);
                v[std::size_t(i + n * (j + n * k))] = std::exp(-r2 / 30.0) + 0.3 * std::exp(-((i - 25.0) * (i - 25.0) + (j - 8.0) * (j - 8.0)) / 8.0);
            }
    EncodeOptions eo;
    eo.eps = 1e-3;
    const WaveletField f = encode(v.data(), {n, n, n}, eo);
    const ConformingStats st = expectConforming(f, false);
    const Pipeline p = pipeline(f);
    const std::int64_t six = sixTetra(p, f).cellCount();
    EXPECT_LE(double(st.cells), 1.5 * double(six)) << st.cells << " vs " << six;
    EXPECT_LT(st.extraPoints, st.leaves / 10);
}

TEST(Conforming, TwoDimensionalGridsGiveConformingTriangles) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
        SCOPED_TRACE(seed);
        const GridHierarchy g({33, 20, 1}, {seed % 2 == 0, false, false}, 2);
        const WaveletField f = amrtest::randomField(g, 0.03, seed);
        const Pipeline p = pipeline(f);
        ConformingStats st;
        const CellMesh m = conforming(p, f, &st);
        EXPECT_EQ(m.cellType, CellType::Triangle);
        EXPECT_EQ(st.extraPoints, 0);
        std::string why;
        EXPECT_TRUE(isConforming(m, &why)) << why;
        MeshOptions o;
        o.cells = LeafCells::SixTetra;
        const CellMesh two = buildCellMesh(p.tree, p.nodes, p.values, f, o);
        EXPECT_GT(checkMesh(two).unmatchedInteriorFaces, 0);
    }
}

TEST(Conforming, SameMeshWhateverTheThreadCount) {
    const GridHierarchy g({12, 10, 20}, {false, false, false}, 2);
    const WaveletField f = amrtest::randomField(g, 0.02, 7);
    const Pipeline p = pipeline(f);
    CellMesh one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = conforming(p, f);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = conforming(p, f);
    }
    EXPECT_EQ(one.conn32, two.conn32);
    EXPECT_EQ(one.points, two.points);
    EXPECT_EQ(one.values, two.values);
    EXPECT_EQ(one.cellLevel, two.cellLevel);
    EXPECT_EQ(one.nodeLevel, two.nodeLevel);
}

TEST(Conforming, RejectsValuesOfTheWrongSize) {
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    const WaveletField f = amrtest::fieldWithKept(g, {{2, 2, 2}});
    const Pipeline p = pipeline(f);
    EXPECT_THROW(buildConformingMesh(p.tree, p.nodes, {1.0, 2.0}, f), InputError);
}
