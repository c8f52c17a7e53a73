// checkMesh / isConforming on hand-made meshes whose figures are known in
// closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "wavamr/error.h"
#include "wavamr/tetra/check.h"

using namespace wavamr;

namespace {

/// Reorders each tetrahedron to positive orientation (swapping its last two vertices).
std::vector<std::array<int, 4>> oriented(const std::vector<std::array<float, 3>>& p, std::vector<std::array<int, 4>> tets) {
    for (auto& t : tets) {
        double d[3][3];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) d[k][a] = double(p[std::size_t(t[std::size_t(k + 1)])][std::size_t(a)]) - p[std::size_t(t[0])][std::size_t(a)];
        const double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) - d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                           d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
        if (det < 0) std::swap(t[2], t[3]);
    }
    return tets;
}

CellMesh tetMesh(const std::vector<std::array<float, 3>>& pts, const std::vector<std::array<int, 4>>& tetsIn, bool orient = true) {
    const std::vector<std::array<int, 4>> tets = orient ? oriented(pts, tetsIn) : tetsIn;
    CellMesh m;
    m.cellType = CellType::Tetra;
    m.nodesPerCell = 4;
    for (const auto& p : pts) m.points.insert(m.points.end(), p.begin(), p.end());
    m.values.assign(pts.size(), 0.0);
    m.nodeLevel.assign(pts.size(), 0);
    for (const auto& t : tets) m.conn32.insert(m.conn32.end(), t.begin(), t.end());
    m.cellLevel.assign(tets.size(), 0);
    return m;
}

/// Unit cube corners, bit 0 = x, bit 1 = y, bit 2 = z, shifted by @p dx along x.
std::vector<std::array<float, 3>> cube(float dx = 0) {
    std::vector<std::array<float, 3>> p;
    for (int v = 0; v < 8; ++v) p.push_back({float(v & 1) + dx, float((v >> 1) & 1), float((v >> 2) & 1)});
    return p;
}

// Five-split with central tetrahedron {0,3,5,6}, every cell positively oriented.
const std::vector<std::array<int, 4>> kFive = {{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}};

const double kDeg = 180.0 / 3.14159265358979323846;

}  // namespace

TEST(Check, RegularTetrahedronHasAspectOne) {
    const CellMesh m = tetMesh({{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}}, {{0, 1, 2, 3}});
    const MeshCheck c = checkMesh(m);
    EXPECT_EQ(c.inverted, 0);
    EXPECT_NEAR(c.volume, 8.0 / 3.0, 1e-12);
    EXPECT_NEAR(c.maxAspect, 1.0, 1e-6);
    EXPECT_NEAR(c.minDihedralDeg, std::acos(1.0 / 3.0) * kDeg, 1e-6);
    EXPECT_NEAR(c.maxDihedralDeg, std::acos(1.0 / 3.0) * kDeg, 1e-6);
    EXPECT_EQ(c.faces, 4);
    // No face lies in a plane of the bounding box: all four are "interior" cracks.
    EXPECT_EQ(c.unmatchedInteriorFaces, 4);
    EXPECT_FALSE(c.conforming);
}

TEST(Check, FiveSplitCubeIsConforming) {
    const CellMesh m = tetMesh(cube(), kFive);
    const MeshCheck c = checkMesh(m);
    EXPECT_EQ(c.cells, 5);
    EXPECT_EQ(c.inverted, 0);
    EXPECT_EQ(c.faces, 16);          // 12 on the cube's faces + 4 of the central tetrahedron
    EXPECT_EQ(c.boundaryFaces, 12);
    EXPECT_EQ(c.unmatchedInteriorFaces, 0);
    EXPECT_EQ(c.foldedFaces, 0);
    EXPECT_NEAR(c.volume, 1.0, 1e-12);
    EXPECT_NEAR(c.domainVolume, 1.0, 1e-12);
    // Corner tetrahedra: 90 degrees at the corner's edges, acos(1/sqrt 3) at the others.
    EXPECT_NEAR(c.minDihedralDeg, std::acos(1.0 / std::sqrt(3.0)) * kDeg, 1e-6);
    EXPECT_NEAR(c.maxDihedralDeg, 90.0, 1e-6);
    EXPECT_EQ(c.cellsBelowDeg, (std::array<std::int64_t, 3>{0, 0, 0}));  // 54.7 degrees at worst
    std::string why;
    EXPECT_TRUE(isConforming(m, &why)) << why;
}

TEST(Check, MismatchedDiagonalsAreCracks) {
    // Two unit cubes side by side, both five-split with the same parity: on
    // the shared face x=1 their diagonals cross (a crack along the face).
    std::vector<std::array<float, 3>> pts = cube();
    const std::vector<std::array<float, 3>> right = cube(1.0f);
    // right cube's corners 0,2,4,6 are the left cube's 1,3,5,7
    int id[8];
    for (int v = 0; v < 8; ++v) {
        if (!(v & 1)) id[v] = v + 1;
        else {
            id[v] = int(pts.size());
            pts.push_back(right[std::size_t(v)]);
        }
    }
    std::vector<std::array<int, 4>> tets = kFive;
    for (const auto& t : kFive) tets.push_back({id[t[0]], id[t[1]], id[t[2]], id[t[3]]});
    const CellMesh bad = tetMesh(pts, tets);
    const MeshCheck c = checkMesh(bad);
    EXPECT_EQ(c.unmatchedInteriorFaces, 4);
    EXPECT_EQ(c.inverted, 0);
    EXPECT_NEAR(c.volume, 2.0, 1e-12);
    EXPECT_FALSE(isConforming(bad));
    // The mirrored (other parity) split on the right cube matches.
    const std::vector<std::array<int, 4>> kFiveOdd = {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}};
    std::vector<std::array<int, 4>> good = kFive;
    for (const auto& t : kFiveOdd) good.push_back({id[t[0]], id[t[1]], id[t[2]], id[t[3]]});
    CellMesh ok = tetMesh(pts, good);
    const MeshCheck co = checkMesh(ok);
    EXPECT_EQ(co.inverted, 0);
    EXPECT_EQ(co.unmatchedInteriorFaces, 0);
    EXPECT_EQ(co.boundaryFaces, 20);
    std::string why;
    EXPECT_TRUE(isConforming(ok, &why)) << why;
}

TEST(Check, InvertedMissingAndDuplicated) {
    // An inverted cell.
    std::vector<std::array<int, 4>> tets = oriented(cube(), kFive);
    std::swap(tets[2][2], tets[2][3]);
    MeshCheck c = checkMesh(tetMesh(cube(), tets, false));
    EXPECT_EQ(c.inverted, 1);
    EXPECT_EQ(c.foldedFaces, 1);  // its one interior face (shared with the central cell) now faces the same way
    EXPECT_FALSE(c.conforming);
    // A missing cell: the central tetrahedron's faces are left unmatched, and the volume is short.
    tets = kFive;
    tets.pop_back();
    c = checkMesh(tetMesh(cube(), tets));
    EXPECT_EQ(c.unmatchedInteriorFaces, 1);
    EXPECT_NEAR(c.volume, 1.0 - 1.0 / 6.0, 1e-12);
    EXPECT_FALSE(c.conforming);
    // A point duplicated at the same coordinates is merged before matching.
    std::vector<std::array<float, 3>> pts = cube();
    pts.push_back(pts[3]);
    tets = kFive;
    tets[4][1] = 8;  // {7, 3, 6, 5} uses the duplicate of 3
    c = checkMesh(tetMesh(pts, tets));
    EXPECT_EQ(c.duplicatePoints, 1);
    EXPECT_EQ(c.usedPoints, 9);
    EXPECT_EQ(c.unmatchedInteriorFaces, 0);
    EXPECT_TRUE(c.conforming);
    // A cell used twice: its faces are overused.
    tets = kFive;
    tets.push_back(kFive[0]);
    c = checkMesh(tetMesh(cube(), tets));
    EXPECT_EQ(c.overusedFaces, 4);
    EXPECT_FALSE(c.conforming);
}

TEST(Check, TrianglesIn2D) {
    CellMesh m;
    m.cellType = CellType::Triangle;
    m.nodesPerCell = 3;
    m.points = {0, 0, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0, 1, 0, 0};
    m.values.assign(5, 0.0);
    // Square [0,2]x[0,1] with a hanging node (1,0) used by the lower side.
    m.conn32 = {0, 4, 2, 4, 3, 2, 4, 1, 3};
    MeshCheck c = checkMesh(m);
    EXPECT_EQ(c.dimension, 2);
    EXPECT_EQ(c.inverted, 0);
    EXPECT_NEAR(c.volume, 2.0, 1e-12);
    EXPECT_NEAR(c.domainVolume, 2.0, 1e-12);
    EXPECT_TRUE(c.conforming);
    EXPECT_NEAR(c.minDihedralDeg, 45.0, 1e-6);  // triangle angles in 2-D
    EXPECT_EQ(c.cellsBelowDeg, (std::array<std::int64_t, 3>{0, 0, 0}));
    // Same square, the hanging node ignored by the top triangle pair: (0,1,3) over it.
    m.conn32 = {0, 1, 3, 0, 3, 2, 0, 4, 1};  // the last one is flat
    c = checkMesh(m);
    EXPECT_EQ(c.inverted, 1);
    EXPECT_FALSE(c.conforming);
}

TEST(Check, RejectsOtherCellTypesAndBadIds) {
    CellMesh m;
    m.cellType = CellType::Voxel;
    m.nodesPerCell = 8;
    EXPECT_THROW(checkMesh(m), InputError);
    // Not oriented: orienting reads the vertex that is not there (ASan found the
    // helper reading past the points).
    CellMesh t = tetMesh(cube(), {{0, 1, 2, 9}}, false);
    EXPECT_THROW(checkMesh(t), InputError);
}
