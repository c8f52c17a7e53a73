// Delaunay meshes of the AMR nodes (CGAL): conforming, no flat cells, the
// nodes' values, deterministic.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "tetra_test_util.h"
#include "wavamr/error.h"
#include "wavamr/tetra/delaunay.h"

using namespace wavamr;
using namespace tetratest;

namespace {
/// (cell, node) pairs with the node strictly inside the cell's circumsphere,
/// by the exact integer in-sphere determinant (integer coordinates).
std::int64_t circumsphereViolations(const CellMesh& m) {
    using I = long long;
    const std::int64_t n = m.nodeCount();
    std::vector<std::array<I, 3>> p(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) p[std::size_t(i)][std::size_t(a)] = std::llround(m.points[std::size_t(3 * i + a)]);
    auto det3 = [](I a, I b, I c, I d, I e, I f, I g, I h, I k) { return a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g); };
    std::int64_t bad = 0;
    for (std::int64_t t = 0; t < m.cellCount(); ++t) {
        std::array<I, 3> v[4];
        for (int k = 0; k < 4; ++k) v[k] = p[std::size_t(connAt(m, 4 * t + k))];
        for (std::int64_t i = 0; i < n; ++i) {
            const auto& e = p[std::size_t(i)];
            I r[4][4];
            for (int k = 0; k < 4; ++k) {
                for (int a = 0; a < 3; ++a) r[k][a] = v[k][std::size_t(a)] - e[std::size_t(a)];
                r[k][3] = r[k][0] * r[k][0] + r[k][1] * r[k][1] + r[k][2] * r[k][2];
            }
            // 4x4 determinant by expansion along the last column
            I d = 0;
            for (int k = 0; k < 4; ++k) {
                I minor[9];
                int at = 0;
                for (int row = 0; row < 4; ++row)
                    if (row != k)
                        for (int col = 0; col < 3; ++col) minor[at++] = r[row][col];
                const I m3 = det3(minor[0], minor[1], minor[2], minor[3], minor[4], minor[5], minor[6], minor[7], minor[8]);
                d += ((k + 3) % 2 ? -1 : 1) * r[k][3] * m3;
            }
            // For a positively oriented cell, d < 0 means e is strictly inside.
            if (d < 0) ++bad;
        }
    }
    return bad;
}

void expectDelaunayConforming(const WaveletField& f) {
    const Pipeline p = pipeline(f);
    DelaunayStats st;
    const CellMesh m = buildDelaunayMesh(p.nodes, p.values, f, {}, &st);
    EXPECT_EQ(st.flatDropped, 0);
    EXPECT_EQ(st.cells, m.cellCount());
    EXPECT_EQ(m.nodeCount(), p.nodes.count());
    EXPECT_EQ(m.values, p.values);
    const MeshCheck c = checkMesh(m);
    std::string why;
    EXPECT_TRUE(isConforming(m, &why)) << why;
    EXPECT_EQ(c.usedPoints, c.points);
    EXPECT_GT(c.minDihedralDeg, 0.0);
    // Empty spheres, exactly: no node strictly inside any cell's circumsphere
    // (co-spherical nodes lie on it, which is allowed).
    EXPECT_EQ(circumsphereViolations(m), 0);
}
}  // namespace

TEST(Delaunay, ConformingOnAdaptiveTrees) {
    if (!delaunayAvailable()) GTEST_SKIP() << "built without CGAL";
    const GridHierarchy g9({9, 9, 9}, {false, false, false}, 2);
    expectDelaunayConforming(amrtest::fieldWithKept(g9, {{2, 2, 2}}));
    expectDelaunayConforming(amrtest::fieldWithKept(g9, {{3, 3, 3}, {1, 1, 1}}));
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const GridHierarchy g({17, 17, 17}, {false, false, false}, 4);
        expectDelaunayConforming(amrtest::randomField(g, 0.01, seed));
    }
    const GridHierarchy gp({12, 10, 20}, {false, false, false}, 2);
    expectDelaunayConforming(amrtest::randomField(gp, 0.02, 4));
    const GridHierarchy gper({16, 12, 17}, {true, true, false}, 2);
    expectDelaunayConforming(amrtest::randomField(gper, 0.01, 5));
}

TEST(Delaunay, TwoDimensionalGridsGiveTriangles) {
    if (!delaunayAvailable()) GTEST_SKIP() << "built without CGAL";
    const GridHierarchy g({33, 20, 1}, {false, false, false}, 2);
    const WaveletField f = amrtest::randomField(g, 0.03, 3);
    const Pipeline p = pipeline(f);
    const CellMesh m = buildDelaunayMesh(p.nodes, p.values, f);
    EXPECT_EQ(m.cellType, CellType::Triangle);
    std::string why;
    EXPECT_TRUE(isConforming(m, &why)) << why;
}

TEST(Delaunay, SameMeshWhateverTheThreadCount) {
    if (!delaunayAvailable()) GTEST_SKIP() << "built without CGAL";
    const GridHierarchy g({17, 17, 17}, {false, false, false}, 4);
    const WaveletField f = amrtest::randomField(g, 0.01, 9);
    const Pipeline p = pipeline(f);
    CellMesh a, b;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        a = buildDelaunayMesh(p.nodes, p.values, f);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        b = buildDelaunayMesh(p.nodes, p.values, f);
    }
    EXPECT_EQ(a.conn32, b.conn32);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.cellLevel, b.cellLevel);
}

// The backend is there exactly when the build asked for it; without it the
// call says why.
TEST(Delaunay, AvailabilityMatchesTheBuildOption) {
    EXPECT_EQ(delaunayAvailable(), bool(WAVAMR_EXPECT_CGAL));
    if (delaunayAvailable()) return;
    const GridHierarchy g({9, 9, 9}, {false, false, false}, 2);
    const WaveletField f = amrtest::fieldWithKept(g, {{2, 2, 2}});
    const Pipeline p = pipeline(f);
    EXPECT_THROW(buildDelaunayMesh(p.nodes, p.values, f), RuntimeError);
}
