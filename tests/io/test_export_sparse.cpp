// The Chombo, OpenVDB and HyperTreeGrid exporters evaluate only the values they
// write (one sparse inverse over the listed fine points). Checked here:
// (1) the files are byte-identical (VDB: the same grids; its files carry a
//     random UUID) to the old path, which decoded the whole fine grid
//     (DenseExportOracle), over orders 2/4/6, bounded, periodic and padded
//     axes, 2-D and 3-D;
// (2) a 2049^3 field with a cluster of details exports to all three with a few
//     MB of work, and the written values agree with Eq. (1) summation;
// (3) the work-bytes functions are close to the measured peak.
#include <gtest/gtest.h>

#include <malloc.h>
#include <random>

#include "export_test_util.h"
#include "sparse_field_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/io/chombo_export.h"
#include "wavamr/io/detail/dense_oracle.h"
#include "wavamr/io/htg.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/wavelet/evaluate.h"

using namespace wavamr;
using namespace exporttest;

namespace {

struct Geo {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int order;
};

/// Cases over orders, periodic and padded axes, 2-D and 3-D.
std::vector<Geo> oracleCases() {
    return {Geo{{40, 33, 38}, {false, false, false}, 4},  // padded x, z
            Geo{{37, 29, 31}, {false, false, false}, 2},  // padded everywhere
            Geo{{37, 29, 31}, {false, false, false}, 6},
            Geo{{48, 33, 33}, {true, false, false}, 4},   // periodic x
            Geo{{32, 32, 32}, {true, true, true}, 6},     // periodic everywhere
            Geo{{50, 1, 41}, {false, false, false}, 4},   // 2-D in the x-z plane
            Geo{{48, 41, 1}, {true, false, false}, 2}};   // 2-D, periodic x
}

Case makeOracleCase(const Geo& geo) { return makeCase(geo.dims, 1e-3, {0.05, 0.05, 0.05}, {-1, 0.5, 2}, geo.periodic, geo.order); }

}  // namespace

TEST(SparseExports, ChomboFilesAreByteIdenticalToTheDenseDecode) {
    const fs::path dir = tempDir("sparse_chombo");
    for (const Geo& geo : oracleCases()) {
        const Case c = makeOracleCase(geo);
        SCOPED_TRACE(c.field.grid.describe());
        for (bool node : {false, true}) {
            ChomboExportOptions opt;
            opt.nodeCentred = node;
            const std::string sparse = (dir / "sparse.hdf5").string(), dense = (dir / "dense.hdf5").string();
            const ChomboExportFigures fig = exportChombo(c.field, c.tree, sparse, opt);
            {
                const detail::DenseExportOracle oracle;
                exportChombo(c.field, c.tree, dense, opt);
            }
            EXPECT_GT(fig.values, 0);
            EXPECT_TRUE(readBytes(sparse) == readBytes(dense)) << (node ? "node" : "cell") << "-centred";
        }
    }
    fs::remove_all(dir);
}

TEST(SparseExports, VdbGridsAreIdenticalToTheDenseDecode) {
    auto same = [](const std::vector<VdbGrid>& a, const std::vector<VdbGrid>& b) {
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            EXPECT_EQ(a[i].name, b[i].name);
            EXPECT_EQ(a[i].voxelSize, b[i].voxelSize);
            EXPECT_EQ(a[i].coords, b[i].coords);
            EXPECT_EQ(a[i].values, b[i].values);  // float ==: bit-identical here (no NaN)
            EXPECT_EQ(a[i].intMeta, b[i].intMeta);
            EXPECT_EQ(a[i].stringMeta, b[i].stringMeta);
        }
    };
    for (const Geo& geo : oracleCases()) {
        const Case c = makeOracleCase(geo);
        SCOPED_TRACE(c.field.grid.describe());
        VdbExportOptions single;
        single.mode = VdbMode::Single;
        single.resolution = 45;
        std::vector<VdbGrid> a = vdbLevelGrids(c.field, c.tree), b;
        a.push_back(vdbResampledGrid(c.field, single));
        {
            const detail::DenseExportOracle oracle;
            b = vdbLevelGrids(c.field, c.tree);
            b.push_back(vdbResampledGrid(c.field, single));
        }
        same(a, b);
    }
    // A lattice evaluated in several batches of slabs (about 2^22 corners each).
    const Case c = makeCase({65, 65, 65}, 1e-3, {1, 1, 1});
    VdbExportOptions single;
    single.mode = VdbMode::Single;
    single.resolution = 100;  // step 64/99: 8 corners per sample, 2 batches
    std::vector<VdbGrid> a{vdbResampledGrid(c.field, single)}, b;
    {
        const detail::DenseExportOracle oracle;
        b.push_back(vdbResampledGrid(c.field, single));
    }
    EXPECT_GT(a[0].coords.size(), 1000u);
    same(a, b);
}

TEST(SparseExports, HtgFilesAreByteIdenticalToTheDenseDecode) {
    const fs::path dir = tempDir("sparse_htg");
    std::vector<Geo> cases = oracleCases();
    cases.push_back(Geo{{65, 33, 17}, {false, false, false}, 2});  // anisotropic levels: root level > 0
    cases.push_back(Geo{{200, 1, 1}, {false, false, false}, 4});   // 1-D
    for (const Geo& geo : cases) {
        const Case c = makeOracleCase(geo);
        SCOPED_TRACE(c.field.grid.describe());
        const std::string sparse = (dir / "sparse.htg").string(), dense = (dir / "dense.htg").string();
        const HtgExportFigures fig = exportHtg(c.field, c.tree, sparse);
        {
            const detail::DenseExportOracle oracle;
            exportHtg(c.field, c.tree, dense);
        }
        EXPECT_GT(fig.vertices, 0);
        EXPECT_TRUE(readBytes(sparse) == readBytes(dense));
    }
    fs::remove_all(dir);
}

namespace {

/// Peak resident bytes @p run adds to what the process holds before it (VmHWM reset first).
template <class F>
std::int64_t measuredPeak(F&& run) {
    malloc_trim(0);
    if (!sparsetest::resetPeak()) return -1;
    const std::int64_t before = sparsetest::procStatus("VmRSS:");
    run();
    return sparsetest::procStatus("VmHWM:") - before;
}

/// Every leaf of @p tree (refined to the isotropic level, cropped) as htg_check.py expects it.
nlohmann::json htgLeaves(const WaveletField& f, const AmrTree& tree, const FieldEvaluator& ev, std::int64_t* count) {
    const GridHierarchy& g = f.grid;
    const int R = isotropicLevel(g);
    const AmrTree t = refineTo(tree, R);
    int ext[3];
    for (int a = 0; a < 3; ++a) ext[a] = g.axis(a).size <= 1 ? 1 : croppedCellDims(g, R, R)[std::size_t(a)] * g.stride(a, R);
    nlohmann::json cells = nlohmann::json::array();
    *count = 0;
    for (std::int64_t i = 0; i < t.leafCount(); ++i) {
        const std::array<int, 3> lo = t.leafLower(i);
        if (lo[0] >= ext[0] || lo[1] >= ext[1] || lo[2] >= ext[2]) continue;
        const int j = t.leafLevel(i);
        double centre[3], world[3], width[3];
        for (int a = 0; a < 3; ++a) {
            const double e = cellExtent(g, a, j);
            centre[a] = lo[std::size_t(a)] + e / 2;
            world[a] = f.origin[std::size_t(a)] + f.spacing[std::size_t(a)] * centre[a];
            width[a] = f.spacing[std::size_t(a)] * e;
        }
        cells.push_back({world[0], world[1], world[2], width[0], width[1], width[2], ev.at(centre[0], centre[1], centre[2])});
        ++*count;
    }
    return cells;
}

}  // namespace

TEST(SparseExports, A2049CubedFieldWithAClusterOfDetailsExportsInAFewMegabytes) {
    const fs::path dir = tempDir("sparse_2049");
    const WaveletField f = sparsetest::spotField({2049, 2049, 2049}, 4, {1031, 990, 1013}, 1);
    const GridHierarchy& g = f.grid;
    ASSERT_EQ(g.paddedCount(), std::int64_t(2049) * 2049 * 2049);
    EXPECT_GT(f.detailCount(), 100);
    EXPECT_LT(f.detailCount(), 5000);
    const AmrTree tree = completeByBisection(f);
    const FieldEvaluator ev(f);
    const double tol = 1e-12 * f.normValue;
    constexpr std::int64_t kBound = std::int64_t(32) << 20;  // the dense decode would need 68.8 GB
    std::printf("2049^3: %lld details, %lld leaves\n", (long long)f.detailCount(), (long long)tree.leafCount());

    // Chombo: level-0 cells and the finest boxes, each value against Eq. (1) at the cell centre.
    const std::int64_t chomboWork = chomboExportWorkBytes(f, tree);
    EXPECT_LT(chomboWork, kBound);
    ChomboExportFigures fig;
    const ChomboFile cf = buildChombo(f, tree, {}, &fig);
    ASSERT_GE(cf.levels.size(), 4u);
    int checked = 0;
    for (std::size_t b = 0; b < cf.levels.size(); ++b) {
        const ChomboLevel& L = cf.levels[b];
        const int S = g.stride(0, fig.levels[b].treeLevel);
        std::int64_t at = 0;
        for (const IndexBox& box : L.boxes) {
            // The box's first and last cells (Fortran order: i fastest).
            const std::array<int, 3> cells[2] = {box.lo, box.hi};
            const std::int64_t index[2] = {at, at + box.cells() - 1};
            for (int e = 0; e < 2; ++e) {
                const double x = (cells[e][0] + 0.5) * S, y = (cells[e][1] + 0.5) * S, z = (cells[e][2] + 0.5) * S;
                EXPECT_NEAR(L.data[std::size_t(index[e])], ev.at(x, y, z), tol) << "level " << b;
                ++checked;
            }
            at += box.cells();
        }
    }
    EXPECT_GT(checked, 8);
    const std::string chombo = (dir / "f.hdf5").string();
    writeChombo(chombo, cf);
    EXPECT_GT(fs::file_size(chombo), 0u);

    // OpenVDB levels: voxels are fine points, values the decoded samples there.
    const std::int64_t vdbWork = vdbExportWorkBytes(f, tree);
    EXPECT_LT(vdbWork, kBound);
    const std::vector<VdbGrid> grids = vdbLevelGrids(f, tree);
    ASSERT_EQ(int(grids.size()), g.maxLevel() + 1);
    for (std::size_t n = 0; n < grids.size(); ++n) {
        const int S = g.stride(0, int(n));
        ASSERT_FALSE(grids[n].coords.empty());
        for (std::size_t i = 0; i < grids[n].coords.size(); i += std::max<std::size_t>(1, grids[n].coords.size() / 7)) {
            const auto& v = grids[n].coords[i];
            EXPECT_NEAR(grids[n].values[i], ev.at(v[0] * S, v[1] * S, v[2] * S), 1e-6 * f.normValue);
        }
    }
    const VdbExportFigures vf = exportVdb(f, tree, (dir / "f.vdb").string());
    EXPECT_GT(vf.bytes, 0);

    // HyperTreeGrid: VTK reads every leaf back with Eq. (1) at its centre.
    const std::int64_t htgWork = htgExportWorkBytes(f, tree);
    EXPECT_LT(htgWork, kBound);
    const std::string htg = (dir / "f.htg").string();
    const HtgExportFigures hf = exportHtg(f, tree, htg);
    std::int64_t leaves = 0;
    const nlohmann::json cells = htgLeaves(f, tree, ev, &leaves);
    EXPECT_EQ(hf.leaves, leaves);
    const nlohmann::json expect = {{"dim", 3}, {"trees", hf.trees}, {"leaves", leaves}, {"array", "u"}, {"cells", cells}, {"tolerance", 1e-10 * f.normValue}};
    EXPECT_EQ(runCheck("htg_check.py", htg, expect, dir), 0);
    std::printf("2049^3 work bytes: chombo %lld (%lld values), vdb %lld, htg %lld (%lld nodes)\n", (long long)chomboWork,
                (long long)fig.values, (long long)vdbWork, (long long)htgWork, (long long)hf.vertices);
    fs::remove_all(dir);
}

TEST(SparseExports, WorkBytesAreCloseToTheMeasuredPeak) {
    // A mid-size case whose work dominates the process's own noise.
    const WaveletField f = sparsetest::spotField({1025, 1025, 1025}, 4, {500, 530, 470}, 24);
    const AmrTree tree = completeByBisection(f);
    const fs::path dir = tempDir("sparse_work");
    struct Row {
        const char* name;
        std::int64_t declared, measured;
    };
    {  // one-time costs (libraries' set-up, worker threads) are not the exports' work
        const Case warm = makeCase({33, 33, 33}, 1e-2, {1, 1, 1});
        exportChombo(warm.field, warm.tree, (dir / "w.hdf5").string());
        exportVdb(warm.field, warm.tree, (dir / "w.vdb").string());
        exportHtg(warm.field, warm.tree, (dir / "w.htg").string());
    }
    std::vector<Row> rows;
    rows.push_back({"chombo", chomboExportWorkBytes(f, tree), measuredPeak([&] { exportChombo(f, tree, (dir / "f.hdf5").string()); })});
    rows.push_back({"vdb", vdbExportWorkBytes(f, tree), measuredPeak([&] { exportVdb(f, tree, (dir / "f.vdb").string()); })});
    rows.push_back({"htg", htgExportWorkBytes(f, tree), measuredPeak([&] { exportHtg(f, tree, (dir / "f.htg").string()); })});
    std::printf("mid-size: %lld details, %lld leaves\n", (long long)f.detailCount(), (long long)tree.leafCount());
    for (const Row& r : rows) {
        std::printf("%-7s declared %9.2f MB  measured %9.2f MB  ratio %.2f\n", r.name, r.declared / 1048576.0, r.measured / 1048576.0,
                    double(r.declared) / double(r.measured));
        if (r.measured < 0) continue;  // no peak reset on this kernel
        EXPECT_GT(double(r.declared), 0.75 * double(r.measured)) << r.name;
        EXPECT_LT(double(r.declared), 1.25 * double(r.measured)) << r.name;
    }
    fs::remove_all(dir);
}
