// exportHtg: VTK's XML HyperTreeGrid reader opens the file; every leaf is one of
// the tree's leaves (refined to the isotropic level, cropped) with the field's
// Eq. (1) value at its centre.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "export_test_util.h"
#include "wavamr/amr/levels.h"
#include "wavamr/error.h"
#include "wavamr/io/htg.h"
#include "wavamr/wavelet/evaluate.h"

using namespace wavamr;
using namespace exporttest;

namespace {

/// Expected leaves, computed from the tree: [centre (world), widths (world), value].
nlohmann::json expectedLeaves(const Case& c, std::int64_t* count) {
    const GridHierarchy& g = c.field.grid;
    const int R = isotropicLevel(g);
    const AmrTree t = refineTo(c.tree, R);
    const FieldEvaluator ev(c.field);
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
            world[a] = c.field.origin[std::size_t(a)] + c.field.spacing[std::size_t(a)] * centre[a];
            width[a] = c.field.spacing[std::size_t(a)] * e;
        }
        cells.push_back({world[0], world[1], world[2], width[0], width[1], width[2], ev.at(centre[0], centre[1], centre[2])});
        ++*count;
    }
    return cells;
}

}  // namespace

TEST(HtgExport, VtkReadsTheOctreeWithTheTreesLeavesAndValues) {
    const fs::path dir = tempDir("htg_export");
    struct Geo {
        std::array<int, 3> dims;
        std::array<double, 3> spacing;
        int order;
    };
    // Padded 3-D; 2-D with non-square cells; anisotropic levels (root level > 0) with non-cubic
    // cells; 2-D over y and z (the HTG is oriented); 1-D.
    for (const Geo& geo : {Geo{{40, 33, 38}, {0.05, 0.05, 0.05}, 4}, Geo{{50, 41, 1}, {0.1, 0.3, 1.0}, 4},
                           Geo{{65, 33, 17}, {1.0, 2.0, 0.5}, 2}, Geo{{1, 45, 37}, {1.0, 0.2, 0.2}, 4},  // 2-D in the y-z plane
                           Geo{{200, 1, 1}, {0.01, 1.0, 1.0}, 4}}) {                                        // 1-D
        const Case c = makeCase(geo.dims, 1e-3, geo.spacing, {-1, 0.5, 2}, {false, false, false}, geo.order);
        const GridHierarchy& g = c.field.grid;
        SCOPED_TRACE(g.describe());
        const std::string path = (dir / "f.htg").string();
        const HtgExportFigures fig = exportHtg(c.field, c.tree, path);
        std::int64_t leaves = 0;
        const nlohmann::json cells = expectedLeaves(c, &leaves);
        const int R = isotropicLevel(g);
        const std::array<int, 3> roots = croppedCellDims(g, R, R);
        EXPECT_EQ(fig.rootCells, roots);
        EXPECT_EQ(fig.trees, std::int64_t(roots[0]) * roots[1] * roots[2]);
        EXPECT_EQ(fig.leaves, leaves);
        EXPECT_GT(fig.vertices, fig.leaves);
        EXPECT_GT(fig.depth, 1);
        const nlohmann::json expect = {{"dim", g.dimension()}, {"trees", fig.trees}, {"leaves", leaves}, {"array", "density"},
                                       {"cells", cells}, {"tolerance", 1e-10 * c.field.normValue}};
        EXPECT_EQ(runCheck("htg_check.py", path, expect, dir), 0);
    }
    fs::remove_all(dir);
}

TEST(HtgExport, SameBytesWhateverTheThreadCount) {
    const fs::path dir = tempDir("htg_threads");
    const Case c = makeCase({40, 33, 38}, 1e-3, {1, 1, 1});
    for (int threads : {1, 2}) {
        tbb::global_control ctl(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        exportHtg(c.field, c.tree, (dir / ("t" + std::to_string(threads) + ".htg")).string());
    }
    const std::string one = readBytes((dir / "t1.htg").string()), two = readBytes((dir / "t2.htg").string());
    EXPECT_GT(one.size(), 0u);
    EXPECT_TRUE(one == two);
    fs::remove_all(dir);
}

TEST(HtgExport, BadTreesAreInputErrorsWithNoFile) {
    const fs::path dir = tempDir("htg_bad");
    const std::string path = (dir / "bad.htg").string();
    const Case c = makeCase({33, 33, 33}, 1e-2, {1, 1, 1});
    const Case other = makeCase({33, 33, 17}, 1e-2, {1, 1, 1});
    AmrTree holed = c.tree;
    holed.corner.erase(holed.corner.begin() + holed.levelOffset[std::size_t(holed.grid.maxLevel())]);
    holed.levelOffset[std::size_t(holed.grid.maxLevel() + 1)]--;
    for (const AmrTree* t : std::vector<const AmrTree*>{&other.tree, &holed}) {
        try {
            exportHtg(c.field, *t, path);
            ADD_FAILURE() << "accepted";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_NE(m.find("HyperTreeGrid: inconsistent AMR tree"), std::string::npos) << m;
        }
        EXPECT_FALSE(fs::exists(path));
    }
    fs::remove_all(dir);
}
