#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tbb/global_control.h>

#include "amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using namespace amrtest;

namespace {

// Thin tanh layer plus a plume: detail at every level, a smooth background.
WaveletField smoothField(std::array<int, 3> n, std::array<bool, 3> periodic, int order, double eps) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double x = double(i) / n[0], y = double(j) / n[1], z = double(k) / std::max(1, n[2]);
                const double r2 = (x - 0.6) * (x - 0.6) + (y - 0.4) * (y - 0.4);
                v[t++] = std::tanh((z - 0.3 - 0.1 * std::sin(6.28 * x)) * 25) + 2 * std::exp(-r2 / 0.01) * z +
                         0.2 * std::cos(6.28 * y);
            }
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.periodic = periodic;
    WaveletField f = encode(v.data(), n, opt);
    f.origin = {-1.0, 2.0, 0.5};
    f.spacing = {0.5, 0.25, 2.0};
    return f;
}

struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int order;
};
const std::vector<Case> kCases = {
    {{33, 33, 33}, {false, false, false}, 4},  // exact sizes
    {{30, 27, 20}, {false, false, false}, 4},  // padded on every axis
    {{32, 24, 17}, {true, false, false}, 4},   // periodic x, padded y
    {{32, 32, 16}, {true, true, true}, 2},     // fully periodic
    {{45, 38, 1}, {false, false, false}, 4},   // 2-D, padded
    {{50, 1, 1}, {false, false, false}, 6},    // 1-D
};

}  // namespace

// nodeValues equals decode() at every node to round-off, including the nodes
// on clip planes and the periodic duplicates.
TEST(NodeValues, EqualDecodeAtEveryNode) {
    for (const Case& c : kCases) {
        const WaveletField f = smoothField(c.dims, c.periodic, c.order, 3e-3);
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        std::array<int, 3> shape{};
        const std::vector<double> ref = decode(f, -1, &shape);
        ASSERT_EQ(shape, c.dims);
        for (auto mode : {NodeValueOptions::Finest::Auto, NodeValueOptions::Finest::Dense, NodeValueOptions::Finest::PointWise}) {
        NodeValueOptions opt;
        opt.finest = mode;
        const std::vector<double> val = nodeValues(nodes, f, opt);
        double err = 0;
        for (std::int64_t n = 0; n < nodes.count(); ++n) {
            std::array<int, 3> p = nodes.coord(n);
            for (int a = 0; a < 3; ++a) {
                ASSERT_LE(p[a], f.grid.axis(a).periodic ? c.dims[a] : c.dims[a] - 1);
                if (f.grid.axis(a).periodic) p[a] %= c.dims[a];
            }
            const double r = ref[std::size_t(p[0] + std::int64_t(c.dims[0]) * (p[1] + std::int64_t(c.dims[1]) * p[2]))];
            err = std::max(err, std::abs(val[std::size_t(n)] - r));
        }
        EXPECT_LE(err, 1e-12 * std::max(1.0, f.normValue)) << f.grid.describe() << " mode " << int(mode);
        }
    }
}

// Cropping: the cropped leaves tile exactly the input's box, nodes stay
// inside it, and clip-plane nodes exist where padded leaves were cut.
TEST(Nodes, CroppedLeavesTileTheInputBox) {
    for (const Case& c : kCases) {
        const WaveletField f = smoothField(c.dims, c.periodic, c.order, 3e-3);
        const GridHierarchy& g = f.grid;
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        long double volume = 0;
        std::set<std::uint64_t> corners;
        int used[3], d = 0;
        for (int a = 0; a < 3; ++a)
            if (g.axis(a).size > 1) used[d++] = a;
        for (std::int64_t i : croppedLeaves(t)) {
            CellBox b;
            ASSERT_TRUE(croppedLeafBox(t, i, b));
            long double v = 1;
            for (int q = 0; q < d; ++q) {
                const int a = used[q];
                ASSERT_LT(b.lo[a], b.hi[a]);
                ASSERT_LE(b.hi[a], g.axis(a).periodic ? g.axis(a).paddedSize : g.axis(a).size - 1);
                v *= b.hi[a] - b.lo[a];
            }
            volume += v;
            for (int k = 0; k < (1 << d); ++k) {
                std::array<int, 3> p = b.lo;
                for (int q = 0; q < d; ++q)
                    if ((k >> q) & 1) p[used[q]] = b.hi[used[q]];
                corners.insert(nodes.key(p[0], p[1], p[2]));
            }
        }
        long double box = 1;
        for (int q = 0; q < d; ++q) box *= g.axis(used[q]).periodic ? g.axis(used[q]).size : g.axis(used[q]).size - 1;
        EXPECT_EQ(volume, box) << g.describe();
        // The node set is exactly the set of cropped corners, sorted.
        EXPECT_EQ(std::vector<std::uint64_t>(corners.begin(), corners.end()), nodes.keys()) << g.describe();
        for (std::int64_t n = 0; n < nodes.count(); n += 7) EXPECT_EQ(nodes.find(nodes.keys()[std::size_t(n)]), n);
        // Leaves dropped or clipped only where the grid is padded.
        if (!g.padded()) {
            EXPECT_EQ(std::int64_t(croppedLeaves(t).size()), t.leafCount());
        }
    }
}

TEST(Nodes, LevelsAreTheGridPointLevels) {
    const WaveletField f = smoothField({32, 24, 17}, {true, false, false}, 4, 1e-3);
    const AmrTree t = completeByBisection(f);
    const AmrNodes nodes = amrNodes(t);
    const std::vector<std::uint8_t> lv = nodeLevels(nodes, f.grid);
    std::vector<int> seen(std::size_t(f.grid.maxLevel() + 1), 0);
    for (std::int64_t n = 0; n < nodes.count(); ++n) {
        std::array<int, 3> p = nodes.coord(n);
        p[0] %= 32;
        EXPECT_EQ(lv[std::size_t(n)], f.grid.pointLevel(p[0], p[1], p[2]));
        seen[lv[std::size_t(n)]] = 1;
    }
    for (int j = 0; j <= f.grid.maxLevel(); ++j) EXPECT_TRUE(seen[std::size_t(j)]) << "no node of level " << j;
}

// Six-tetra and voxel meshes: every tetra positively oriented, the tetra
// volumes add up to each voxel's and to the world box; voxel corners in VTK
// numbering (bit 0 = x, bit 1 = y, bit 2 = z).
TEST(Mesh, VoxelAndSixTetraGeometry) {
    const WaveletField f = smoothField({30, 27, 20}, {false, false, false}, 4, 3e-3);
    const AmrTree t = completeByBisection(f);
    const AmrNodes nodes = amrNodes(t);
    const std::vector<double> val = nodeValues(nodes, f);
    MeshOptions vo, to;
    to.cells = LeafCells::SixTetra;
    const CellMesh vox = buildCellMesh(t, nodes, val, f, vo);
    const CellMesh tet = buildCellMesh(t, nodes, val, f, to);
    ASSERT_EQ(vox.cellType, CellType::Voxel);
    ASSERT_EQ(tet.cellType, CellType::Tetra);
    ASSERT_FALSE(vox.wideIds());
    const std::int64_t leaves = std::int64_t(croppedLeaves(t).size());
    EXPECT_EQ(vox.cellCount(), leaves);
    EXPECT_EQ(tet.cellCount(), 6 * leaves);
    EXPECT_EQ(vox.nodeCount(), nodes.count());
    auto P = [&](const CellMesh& m, std::int64_t id, int a) { return double(m.points[std::size_t(3 * id + a)]); };
    double boxVolume = 1;
    for (int a = 0; a < 3; ++a) boxVolume *= f.spacing[a] * (f.grid.axis(a).size - 1);
    double sumVox = 0, sumTet = 0;
    for (std::int64_t c = 0; c < vox.cellCount(); ++c) {
        const std::int32_t* id = &vox.conn32[std::size_t(8 * c)];
        double ext[3];
        for (int a = 0; a < 3; ++a) ext[a] = P(vox, id[7], a) - P(vox, id[0], a);
        for (int k = 0; k < 8; ++k)
            for (int a = 0; a < 3; ++a)
                ASSERT_DOUBLE_EQ(P(vox, id[k], a), P(vox, id[0], a) + (((k >> a) & 1) ? ext[a] : 0.0));
        const double v = ext[0] * ext[1] * ext[2];
        ASSERT_GT(v, 0);
        sumVox += v;
        double cellTet = 0;
        for (int q = 0; q < 6; ++q) {
            const std::int32_t* tid = &tet.conn32[std::size_t(24 * c + 4 * q)];
            double e[3][3];
            for (int r = 0; r < 3; ++r)
                for (int a = 0; a < 3; ++a) e[r][a] = P(tet, tid[r + 1], a) - P(tet, tid[0], a);
            const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                               e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
            ASSERT_GT(det, 0) << "tetra " << q << " of cell " << c;
            cellTet += det / 6;
            EXPECT_EQ(tet.cellLevel[std::size_t(6 * c + q)], vox.cellLevel[std::size_t(c)]);
        }
        EXPECT_NEAR(cellTet, v, 1e-9 * v);
        sumTet += cellTet;
    }
    EXPECT_NEAR(sumVox, boxVolume, 1e-9 * boxVolume);
    EXPECT_NEAR(sumTet, boxVolume, 1e-9 * boxVolume);
    EXPECT_EQ(predictMeshBytes(tet.nodeCount(), tet.cellCount(), tet.cellType),
              tet.bytes() + (tet.cellCount() + 1) * 4 + tet.cellCount());
}

TEST(Mesh, TwoDimensionalPixelsAndTriangles) {
    const WaveletField f = smoothField({45, 38, 1}, {false, false, false}, 4, 3e-3);
    const AmrTree t = completeByBisection(f);
    const AmrNodes nodes = amrNodes(t);
    MeshOptions to;
    to.cells = LeafCells::SixTetra;
    const CellMesh pix = buildCellMesh(t, nodes, nodeValues(nodes, f), f);
    const CellMesh tri = buildCellMesh(t, nodes, nodeValues(nodes, f), f, to);
    EXPECT_EQ(pix.cellType, CellType::Pixel);
    EXPECT_EQ(tri.cellType, CellType::Triangle);
    EXPECT_EQ(tri.cellCount(), 2 * pix.cellCount());
    double area = 0;
    for (std::int64_t c = 0; c < tri.cellCount(); ++c) {
        const std::int32_t* id = &tri.conn32[std::size_t(3 * c)];
        const double ax = tri.points[3 * id[1]] - tri.points[3 * id[0]], ay = tri.points[3 * id[1] + 1] - tri.points[3 * id[0] + 1];
        const double bx = tri.points[3 * id[2]] - tri.points[3 * id[0]], by = tri.points[3 * id[2] + 1] - tri.points[3 * id[0] + 1];
        const double cross = ax * by - ay * bx;
        ASSERT_GT(cross, 0);
        area += cross / 2;
    }
    EXPECT_NEAR(area, 44 * 0.5 * 37 * 0.25, 1e-9);
}

// Same trees, nodes, values and meshes whatever the thread count.
TEST(Mesh, DeterministicAcrossThreadCounts) {
    const WaveletField f = smoothField({32, 24, 17}, {true, false, false}, 4, 1e-3);
    auto run = [&](int threads) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        MeshOptions o;
        o.cells = LeafCells::SixTetra;
        return std::make_pair(t.corner, buildCellMesh(t, nodes, nodeValues(nodes, f), f, o));
    };
    const auto a = run(1), b = run(2);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.second.conn32, b.second.conn32);
    EXPECT_EQ(a.second.points, b.second.points);
    EXPECT_EQ(a.second.values, b.second.values);
    EXPECT_EQ(a.second.nodeLevel, b.second.nodeLevel);
}

// The paper's observation: completing adds nodes, so sigma_amr >= sigma on an
// unpadded grid (every kept point is a node), and a larger eps gives fewer.
TEST(Figures, SigmaAmrAtLeastSigmaAndFallsWithEps) {
    double last = 2.0;
    for (double eps : {1e-4, 1e-3, 1e-2, 1e-1}) {
        const WaveletField f = smoothField({33, 33, 33}, {false, false, false}, 4, eps);
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        for (std::size_t k = 0; k < f.index.size(); ++k) {
            int x, y, z;
            f.grid.unlinear(std::int64_t(f.index[k]), x, y, z);
            ASSERT_GE(nodes.find(nodes.key(x, y, z)), 0);
        }
        const double sigmaAmr = double(nodes.distinctCount()) / double(f.grid.inputCount());
        EXPECT_GE(sigmaAmr, f.sigma());
        EXPECT_LE(sigmaAmr, last);
        last = sigmaAmr;
    }
}
