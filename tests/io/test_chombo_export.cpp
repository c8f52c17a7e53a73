// exportChombo: files that yt (ChomboDataset) and h5py read back, with values
// checked against Eq. (1) summation (FieldEvaluator) and against the input
// within the threshold's error bound.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>
#include <tbb/global_control.h>

#include "export_test_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/io/chombo_export.h"
#include "wavamr/wavelet/evaluate.h"

using namespace wavamr;
using namespace exporttest;

namespace {

/// Finest level whose boxes hold the cell around fine point p (Chombo axes); -1 if none.
int finestLevelAt(const ChomboExportFigures& fig, const GridHierarchy& g, const std::array<double, 3>& p, int dim, std::array<int, 3>& idx) {
    for (int b = int(fig.levels.size()) - 1; b >= 0; --b) {
        const int S = g.stride(fig.axes[0], fig.levels[std::size_t(b)].treeLevel);
        std::array<int, 3> c{0, 0, 0};
        for (int q = 0; q < dim; ++q) c[std::size_t(q)] = int(std::floor(p[std::size_t(fig.axes[std::size_t(q)])] / S));
        for (const IndexBox& box : fig.levels[std::size_t(b)].boxes)
            if (box.contains(c)) {
                idx = c;
                return b;
            }
    }
    return -1;
}

struct Samples {
    nlohmann::json exact = nlohmann::json::array(), input = nlohmann::json::array();
};

/// Random cell centres (finest covering level), with Eq. (1) values and the input's trilinear values.
Samples cellSamples(const Case& c, const ChomboExportFigures& fig, int count, unsigned seed) {
    const GridHierarchy& g = c.field.grid;
    const int D = g.dimension();
    const FieldEvaluator ev(c.field);
    std::mt19937 rng(seed);
    Samples s;
    while (int(s.exact.size()) < count) {
        std::array<double, 3> p{0, 0, 0};
        for (int a = 0; a < 3; ++a)
            if (g.axis(a).size > 1) p[std::size_t(a)] = std::uniform_real_distribution<double>(0, g.axis(a).size - 1)(rng);
        std::array<int, 3> idx{};
        const int b = finestLevelAt(fig, g, p, D, idx);
        if (b < 0) continue;
        const int S = g.stride(fig.axes[0], fig.levels[std::size_t(b)].treeLevel);
        std::array<double, 3> centre{0, 0, 0};
        bool inside = true;
        for (int q = 0; q < D; ++q) {
            const int a = fig.axes[std::size_t(q)];
            centre[std::size_t(a)] = (idx[std::size_t(q)] + 0.5) * S;
            inside &= centre[std::size_t(a)] <= g.axis(a).size - 1;
        }
        if (!inside) continue;  // FieldEvaluator and the input stop at the last sample
        // Chombo's code coordinates: fine coordinate times the spacing, in Chombo's axes.
        nlohmann::json pos = nlohmann::json::array();
        for (int q = 0; q < 3; ++q) pos.push_back(q < D ? centre[std::size_t(fig.axes[std::size_t(q)])] * c.field.spacing[std::size_t(fig.axes[std::size_t(q)])] : 0.0);
        const double exact = ev.at(centre[0], centre[1], centre[2]);
        const double input = inputTrilinear(c.volume, centre[0], centre[1], centre[2]);
        s.exact.push_back({pos[0], pos[1], pos[2], exact});
        s.input.push_back({pos[0], pos[1], pos[2], input});
    }
    return s;
}

nlohmann::json gridsPerLevel(const ChomboExportFigures& fig) {
    nlohmann::json n = nlohmann::json::array();
    for (const auto& l : fig.levels) n.push_back(l.boxes.size());
    return n;
}

}  // namespace

TEST(ChomboExport, YtReadsLevelsGridsParentsAndCellCentreValues) {
    const fs::path dir = tempDir("chombo_export");
    struct Geo {
        std::array<int, 3> dims;
        double h;
        std::array<double, 3> origin;
        std::string axes;
        std::array<bool, 3> periodic{false, false, false};
    };
    // 3-D padded along x and z (40, 38 -> 41 points); 2-D in the x-z plane.
    // And a periodic x axis (every cell of it is in the domain; values wrap).
    for (const Geo& geo : {Geo{{40, 33, 38}, 0.05, {-1, 0.5, 2}, "xyz"}, Geo{{50, 1, 41}, 0.02, {0, 3, 0}, "xz"},
                           Geo{{48, 33, 33}, 0.1, {0, 0, 0}, "xyz", {true, false, false}}}) {
        const double eps = 1e-3;
        const Case c = makeCase(geo.dims, eps, {geo.h, geo.h, geo.h}, geo.origin, geo.periodic);
        const GridHierarchy& g = c.field.grid;
        const int D = g.dimension();
        SCOPED_TRACE(g.describe());
        const std::string path = (dir / ("f" + geo.axes + (geo.periodic[0] ? "p" : "") + ".hdf5")).string();
        const ChomboExportFigures fig = exportChombo(c.field, c.tree, path);
        ASSERT_GE(fig.levels.size(), 3u);
        EXPECT_GT(fig.bytes, 0);
        const int R = isotropicLevel(g);
        for (std::size_t b = 0; b < fig.levels.size(); ++b) {
            const ChomboLevelFigures& L = fig.levels[b];
            EXPECT_EQ(L.treeLevel, R + int(b));
            EXPECT_DOUBLE_EQ(L.dx, geo.h * (1 << (g.maxLevel() - L.treeLevel)));
            EXPECT_GT(L.efficiency, 0.0);
            EXPECT_LE(L.efficiency, 1.0);
            EXPECT_DOUBLE_EQ(L.efficiency, double(L.treeCells) / double(L.boxCells));
        }
        // The tree refines the blob: the finest level covers part of the domain only.
        EXPECT_LT(fig.levels.back().boxCells, fig.levels.front().boxCells << (D * int(fig.levels.size() - 1)));
        bool past = false;
        for (int q = 0; q < D; ++q) {
            const int a = fig.axes[std::size_t(q)];
            past |= !g.axis(a).periodic && fig.domainCells[std::size_t(q)] * g.stride(a, R) > g.axis(a).size - 1;
        }
        EXPECT_EQ(fig.embedded, past);

        const Samples s = cellSamples(c, fig, 150, 7);
        const double scale = c.field.normValue;
        nlohmann::json expect = {{"levels", fig.levels.size()}, {"grids", gridsPerLevel(fig)}, {"dim", D}, {"component", "density"},
                                 {"samples", s.exact}, {"tolerance", 1e-10 * scale}};
        EXPECT_EQ(runCheck("chombo_check.py", path, expect, dir), 0) << "exact values";
        // The threshold's bound: |u_eps - u| <= 5 eps ||u|| at the samples, so also
        // between their trilinear interpolants.
        expect["samples"] = s.input;
        expect["tolerance"] = 5 * eps * scale;
        EXPECT_EQ(runCheck("chombo_check.py", path, expect, dir), 0) << "eps bound";
        const nlohmann::json attrs = {{"dim", D}, {"centering", "cell"},
                                      {"attrs_contain", {{"wavamr_axes", geo.axes},
                                                         {"wavamr_embedding", g.padded() ? "embedded in a" : "none"},
                                                         {"wavamr_centering", "cell"}}}};
        EXPECT_EQ(runCheck("chombo_node_check.py", path, attrs, dir), 0) << "notes";
    }
    fs::remove_all(dir);
}

TEST(ChomboExport, NodeCentringWritesDataCentering7AndNodeValues) {
    const fs::path dir = tempDir("chombo_node");
    const double eps = 3e-3;
    const Case c = makeCase({33, 37, 29}, eps, {0.1, 0.1, 0.1});
    const GridHierarchy& g = c.field.grid;
    ChomboExportOptions opt;
    opt.nodeCentred = true;
    const std::string path = (dir / "n.hdf5").string();
    const ChomboExportFigures fig = exportChombo(c.field, c.tree, path, opt);
    ASSERT_GE(fig.levels.size(), 2u);
    const FieldEvaluator ev(c.field);
    std::mt19937 rng(3);
    nlohmann::json exact = nlohmann::json::array(), input = nlohmann::json::array();
    std::int64_t expectValues = 0;
    for (const auto& L : fig.levels)
        for (const IndexBox& b : L.boxes) expectValues += std::int64_t(b.hi[0] - b.lo[0] + 2) * (b.hi[1] - b.lo[1] + 2) * (b.hi[2] - b.lo[2] + 2);
    EXPECT_EQ(fig.values, expectValues);
    while (exact.size() < 200) {
        const int lv = std::uniform_int_distribution<int>(0, int(fig.levels.size()) - 1)(rng);
        const auto& L = fig.levels[std::size_t(lv)];
        const int bi = std::uniform_int_distribution<int>(0, int(L.boxes.size()) - 1)(rng);
        const IndexBox& b = L.boxes[std::size_t(bi)];
        std::array<int, 3> n{};
        for (int a = 0; a < 3; ++a) n[std::size_t(a)] = std::uniform_int_distribution<int>(b.lo[std::size_t(a)], b.hi[std::size_t(a)] + 1)(rng);
        const int S = g.stride(0, L.treeLevel);
        const int p[3] = {n[0] * S, n[1] * S, n[2] * S};
        if (p[0] > g.axis(0).size - 1 || p[1] > g.axis(1).size - 1 || p[2] > g.axis(2).size - 1) continue;
        exact.push_back({lv, bi, n[0], n[1], n[2], ev.at(p[0], p[1], p[2])});
        input.push_back({lv, bi, n[0], n[1], n[2], c.volume.at(p[0], p[1], p[2])});
    }
    nlohmann::json expect = {{"dim", 3}, {"centering", "node"}, {"int_attrs", {{"data_centering", 7}, {"num_levels", fig.levels.size()}}},
                             {"attrs_contain", {{"wavamr_centering", "node"}}}, {"samples", exact}, {"tolerance", 1e-10 * c.field.normValue}};
    EXPECT_EQ(runCheck("chombo_node_check.py", path, expect, dir), 0);
    expect["samples"] = input;
    expect["tolerance"] = 5 * eps * c.field.normValue;
    EXPECT_EQ(runCheck("chombo_node_check.py", path, expect, dir), 0);
    fs::remove_all(dir);
}

TEST(ChomboExport, EfficiencyOptionTradesBoxesForCoveredCells) {
    const Case c = makeCase({65, 65, 65}, 1e-3, {1, 1, 1});
    ChomboExportOptions loose, tight;
    loose.boxes.efficiency = 0.3;
    tight.boxes.efficiency = 0.95;
    ChomboExportFigures a, b;
    buildChombo(c.field, c.tree, loose, &a);
    buildChombo(c.field, c.tree, tight, &b);
    ASSERT_EQ(a.levels.size(), b.levels.size());
    std::size_t na = 0, nb = 0;
    for (std::size_t l = 1; l < a.levels.size(); ++l) {
        na += a.levels[l].boxes.size();
        nb += b.levels[l].boxes.size();
        EXPECT_EQ(a.levels[l].treeCells, b.levels[l].treeCells);
        EXPECT_LE(a.levels[l].efficiency, b.levels[l].efficiency + 1e-12);
    }
    EXPECT_LT(na, nb);
}

TEST(ChomboExport, SameBytesWhateverTheThreadCountAndTheClock) {
    const fs::path dir = tempDir("chombo_threads");
    const Case c = makeCase({40, 33, 30}, 1e-3, {1, 1, 1});
    for (int threads : {1, 2}) {
        tbb::global_control ctl(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        exportChombo(c.field, c.tree, (dir / ("t" + std::to_string(threads) + ".hdf5")).string());
        // A second apart: HDF5 would stamp object headers with their modification time.
        if (threads == 1) std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    }
    const std::string one = readBytes((dir / "t1.hdf5").string()), two = readBytes((dir / "t2.hdf5").string());
    EXPECT_GT(one.size(), 0u);
    EXPECT_TRUE(one == two);
    fs::remove_all(dir);
}

TEST(ChomboExport, GeometryChomboCannotHoldAndBadTreesAreInputErrorsWithNoFile) {
    const fs::path dir = tempDir("chombo_bad");
    const std::string path = (dir / "bad.hdf5").string();
    auto expectRejected = [&](const WaveletField& f, const AmrTree& t, const std::string& needle) {
        try {
            exportChombo(f, t, path);
            ADD_FAILURE() << "accepted; expected " << needle;
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_NE(m.find("Chombo"), std::string::npos) << m;
            EXPECT_NE(m.find(needle), std::string::npos) << m;
        }
        EXPECT_FALSE(fs::exists(path));
    };
    const Case aniso = makeCase({33, 33, 17}, 1e-2, {1, 1, 2});
    expectRejected(aniso.field, aniso.tree, "not cubes");
    const Case line = makeCase({65, 1, 1}, 1e-2, {1, 1, 1});
    expectRejected(line.field, line.tree, "1-D");
    const Case c = makeCase({33, 33, 33}, 1e-2, {1, 1, 1});
    expectRejected(c.field, aniso.tree, "another grid");
    AmrTree holed = c.tree;
    const int J = holed.grid.maxLevel();
    holed.corner.pop_back();
    holed.levelOffset[std::size_t(J + 1)]--;
    expectRejected(c.field, holed, "inconsistent AMR tree");
    EXPECT_THROW(exportChombo(c.field, c.tree, (dir / "missing" / "x.hdf5").string()), InputError);
    fs::remove_all(dir);
}
