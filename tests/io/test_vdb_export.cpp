// exportVdb: per-level grids and the resampled grid, read back with pyopenvdb
// and vdb_print; voxel sets computed independently from the tree's leaves.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tbb/global_control.h>

#include "export_test_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/wavelet/evaluate.h"

using namespace wavamr;
using namespace exporttest;

namespace {

using Voxel = std::array<int, 3>;

/// Brute force from the tree: per tree level >= isotropicLevel, the corners
/// (level-grid indices) of its leaves, after refineTo, inside the cropped domain.
std::map<int, std::set<Voxel>> levelCorners(const AmrTree& tree) {
    const GridHierarchy& g = tree.grid;
    const int R = isotropicLevel(g);
    const AmrTree t = refineTo(tree, R);
    std::map<int, std::set<Voxel>> out;
    for (int j = R; j <= g.maxLevel(); ++j) out[j];
    int ext[3];
    for (int a = 0; a < 3; ++a) ext[a] = g.axis(a).size <= 1 ? 1 : croppedCellDims(g, R, R)[std::size_t(a)] * g.stride(a, R);
    for (std::int64_t i = 0; i < t.leafCount(); ++i) {
        const int j = t.leafLevel(i);
        const Voxel lo = t.leafLower(i);
        if (lo[0] >= ext[0] || lo[1] >= ext[1] || lo[2] >= ext[2]) continue;
        for (int c = 0; c < 8; ++c) {
            Voxel v;
            bool ok = true;
            for (int a = 0; a < 3; ++a) {
                const bool up = (c >> a) & 1;
                if (up && g.axis(a).size <= 1) ok = false;
                v[std::size_t(a)] = lo[std::size_t(a)] / (g.axis(a).size <= 1 ? 1 : g.stride(a, j)) + up;
            }
            if (ok) out[j].insert(v);
        }
    }
    return out;
}

}  // namespace

TEST(VdbExport, LevelGridsHoldTheLeafCornersWithExactValues) {
    const fs::path dir = tempDir("vdb_export");
    const double eps = 1e-3, h = 0.05;
    // Padded 3-D, and 2-D in the x-z plane (voxels of the unit axis stay at index 0).
    for (const std::array<int, 3> dims : {std::array<int, 3>{40, 33, 38}, std::array<int, 3>{50, 1, 41}}) {
        const Case c = makeCase(dims, eps, {h, h, h}, {-1, 0.5, 2});
        const GridHierarchy& g = c.field.grid;
        SCOPED_TRACE(g.describe());
        const int R = isotropicLevel(g), J = g.maxLevel();
        const std::string path = (dir / "levels.vdb").string();
        const VdbExportFigures fig = exportVdb(c.field, c.tree, path);
        ASSERT_EQ(int(fig.grids.size()), J - R + 1);
        const auto corners = levelCorners(c.tree);
        const FieldEvaluator ev(c.field);
        std::mt19937 rng(5);
        nlohmann::json exact = {{"tolerance", 1e-6 * c.field.normValue}, {"grids", nlohmann::json::object()}};
        nlohmann::json bound = {{"tolerance", 5 * eps * c.field.normValue + 1e-6}, {"grids", nlohmann::json::object()}};
        std::int64_t active = 0;
        for (int j = R; j <= J; ++j) {
            const int n = J - j;  // MultiResGrid numbering: 0 is the finest
            const std::string name = "density_level_" + std::to_string(n);
            const VdbGridFigures& gf = fig.grids[std::size_t(j - R)];
            EXPECT_EQ(gf.name, name);
            EXPECT_EQ(gf.treeLevel, j);
            const std::set<Voxel>& want = corners.at(j);
            EXPECT_EQ(gf.activeVoxels, std::int64_t(want.size()));
            active += gf.activeVoxels;
            const std::vector<Voxel> all(want.begin(), want.end());
            nlohmann::json se = nlohmann::json::array(), sb = nlohmann::json::array();
            const int S = 1 << n;
            for (int s = 0; s < 60 && !all.empty(); ++s) {
                const Voxel v = all[std::uniform_int_distribution<std::size_t>(0, all.size() - 1)(rng)];
                const int p[3] = {v[0] * S, v[1] * S, v[2] * S};
                if (p[0] > g.axis(0).size - 1 || p[1] > g.axis(1).size - 1 || p[2] > g.axis(2).size - 1) continue;
                se.push_back({v[0], v[1], v[2], ev.at(p[0], p[1], p[2])});
                sb.push_back({v[0], v[1], v[2], c.volume.at(p[0], p[1], p[2])});
            }
            const nlohmann::json meta = {{"MultiResGrid_Level", n}, {"MultiResGrid_Levels", J - R + 1}, {"wavamr_tree_level", j}};
            exact["grids"][name] = {{"voxel_size", h * S}, {"origin", c.field.origin}, {"active", want.size()}, {"samples", se}, {"meta", meta}};
            bound["grids"][name] = {{"voxel_size", h * S}, {"origin", c.field.origin}, {"active", want.size()}, {"samples", sb}};
    }
    EXPECT_GT(active, 0);
    EXPECT_EQ(runCheck("vdb_check.py", path, exact, dir), 0) << "exact values";
    EXPECT_EQ(runCheck("vdb_check.py", path, bound, dir), 0) << "eps bound";
    }
    fs::remove_all(dir);
}

TEST(VdbExport, SingleGridIsTheResampledFieldActiveAboveTheThreshold) {
    const fs::path dir = tempDir("vdb_single");
    const double eps = 1e-3, h = 0.1;
    const Case c = makeCase({33, 29, 25}, eps, {h, h, h}, {1, 2, 3});
    VdbExportOptions opt;
    opt.mode = VdbMode::Single;
    opt.resolution = 21;  // step (33-1)/20 = 1.6 fine cells
    opt.activeThreshold = 0.05;
    const std::string path = (dir / "single.vdb").string();
    const VdbExportFigures fig = exportVdb(c.field, c.tree, path, opt);
    ASSERT_EQ(fig.grids.size(), 1u);
    const double step = 32.0 / 20;
    const std::array<int, 3> lattice{21, int(std::floor(28 / step + 1e-9)) + 1, int(std::floor(24 / step + 1e-9)) + 1};
    EXPECT_EQ(fig.lattice, lattice);
    EXPECT_DOUBLE_EQ(fig.activeThreshold, 0.05);
    // The expected active set, from Eq. (1) summation at every lattice point.
    const FieldEvaluator ev(c.field);
    const double cut = 0.05 * c.field.normValue;
    std::vector<std::array<double, 4>> act;
    int nearCut = 0;
    for (int k = 0; k < lattice[2]; ++k)
        for (int j = 0; j < lattice[1]; ++j)
            for (int i = 0; i < lattice[0]; ++i) {
                const double v = ev.at(std::min(i * step, 32.0), std::min(j * step, 28.0), std::min(k * step, 24.0));
                if (std::abs(std::abs(v) - cut) < 1e-9 * c.field.normValue) ++nearCut;
                if (std::abs(v) > cut) act.push_back({double(i), double(j), double(k), v});
            }
    ASSERT_EQ(nearCut, 0) << "a value at the threshold would make the count ambiguous";
    ASSERT_GT(act.size(), 10u);
    EXPECT_EQ(fig.grids[0].activeVoxels, std::int64_t(act.size()));
    EXPECT_LT(act.size(), std::size_t(lattice[0]) * lattice[1] * lattice[2]);
    std::mt19937 rng(9);
    nlohmann::json samples = nlohmann::json::array();
    for (int s = 0; s < 80; ++s) {
        const auto& a = act[std::uniform_int_distribution<std::size_t>(0, act.size() - 1)(rng)];
        samples.push_back({int(a[0]), int(a[1]), int(a[2]), a[3]});
    }
    const nlohmann::json expect = {{"tolerance", 1e-6 * c.field.normValue},
                                   {"grids", {{"density", {{"voxel_size", step * h}, {"origin", c.field.origin}, {"active", act.size()}, {"samples", samples}}}}}};
    EXPECT_EQ(runCheck("vdb_check.py", path, expect, dir), 0);
    // The default threshold is the field's eps.
    opt.activeThreshold = -1;
    double used = 0;
    vdbResampledGrid(c.field, opt, &used);
    EXPECT_DOUBLE_EQ(used, eps);
    fs::remove_all(dir);
}

TEST(VdbExport, SameGridsWhateverTheThreadCount) {
    // (OpenVDB files carry a random UUID, so the bytes differ run to run; the grids must not.)
    const Case c = makeCase({40, 33, 38}, 1e-3, {1, 1, 1});
    std::vector<VdbGrid> a, b;
    VdbExportOptions single;
    single.mode = VdbMode::Single;
    single.resolution = 30;
    VdbGrid sa, sb;
    {
        tbb::global_control ctl(tbb::global_control::max_allowed_parallelism, 1);
        a = vdbLevelGrids(c.field, c.tree);
        sa = vdbResampledGrid(c.field, single);
    }
    {
        tbb::global_control ctl(tbb::global_control::max_allowed_parallelism, 2);
        b = vdbLevelGrids(c.field, c.tree);
        sb = vdbResampledGrid(c.field, single);
    }
    a.push_back(sa);
    b.push_back(sb);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].name, b[i].name);
        EXPECT_EQ(a[i].coords, b[i].coords);
        EXPECT_EQ(a[i].values, b[i].values);
    }
}

TEST(VdbExport, NonCubicCellsAndBadTreesAreInputErrorsWithNoFile) {
    const fs::path dir = tempDir("vdb_bad");
    const std::string path = (dir / "bad.vdb").string();
    auto expectRejected = [&](const WaveletField& f, const AmrTree& t, const VdbExportOptions& o, const std::string& needle) {
        try {
            exportVdb(f, t, path, o);
            ADD_FAILURE() << "accepted; expected " << needle;
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_NE(m.find("OpenVDB"), std::string::npos) << m;
            EXPECT_NE(m.find(needle), std::string::npos) << m;
        }
        EXPECT_FALSE(fs::exists(path));
    };
    VdbExportOptions levels, single;
    single.mode = VdbMode::Single;
    const Case aniso = makeCase({33, 33, 17}, 1e-2, {1, 2, 1});
    expectRejected(aniso.field, aniso.tree, levels, "not cubes");
    expectRejected(aniso.field, aniso.tree, single, "not cubes");
    const Case c = makeCase({33, 33, 33}, 1e-2, {1, 1, 1});
    expectRejected(c.field, aniso.tree, levels, "another grid");
    AmrTree holed = c.tree;
    holed.corner.erase(holed.corner.begin() + holed.levelOffset[std::size_t(holed.grid.maxLevel())]);
    holed.levelOffset[std::size_t(holed.grid.maxLevel() + 1)]--;
    expectRejected(c.field, holed, levels, "inconsistent AMR tree");
    single.resolution = 1;
    expectRejected(c.field, c.tree, single, "resolution");
    fs::remove_all(dir);
}
