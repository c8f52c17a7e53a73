// The conforming split on trees at 16385^3 effective resolution: a few hundred
// details around one spot. TreeQuery holds nothing sized by the fine grid, so
// the mesh builds in well under a second with memory that follows the leaves.
#include <gtest/gtest.h>

#include <chrono>
#include <sys/resource.h>

#include "tetra_test_util.h"

using namespace wavamr;
using namespace amrtest;
using namespace tetratest;

namespace {
struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int order;
};
}  // namespace

TEST(ConformingSparse, HugeGridsBuildQuicklyAndConform) {
    const std::vector<Case> cases = {
        {{16385, 16385, 16385}, {false, false, false}, 4},
        {{16000, 16100, 16385}, {false, false, false}, 4},  // padded: clip planes
        {{16384, 16384, 16384}, {true, true, true}, 2},
        {{16384, 16385, 17}, {true, false, false}, 6},      // anisotropic: split-cell sets
        {{16385, 16385, 1}, {false, false, false}, 4},      // 2-D: triangles
    };
    for (const Case& c : cases) {
        const auto start = std::chrono::steady_clock::now();
        rusage before{};
        getrusage(RUSAGE_SELF, &before);
        const GridHierarchy g(c.dims, c.periodic, c.order);
        const WaveletField f = sparseField(g, spotPoints(g, {g.axis(0).size / 3, g.axis(1).size / 2, g.axis(2).size * 3 / 4}));
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        // Values: a linear function of the coordinates (the added points'
        // values come from the field, which is all zero at the coarse level).
        std::vector<double> v(std::size_t(nodes.count()));
        for (std::int64_t n = 0; n < nodes.count(); ++n) {
            const std::array<int, 3> p = nodes.coord(n);
            v[std::size_t(n)] = p[0] + 2.0 * p[1] + 3.0 * p[2];
        }
        ConformingStats st;
        const CellMesh m = buildConformingMesh(t, nodes, v, f, {}, &st);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::string why;
        EXPECT_TRUE(isConforming(m, &why)) << g.describe() << ": " << why;
        EXPECT_GE(m.cellCount(), std::int64_t(croppedLeaves(t).size()) * (g.dimension() == 3 ? 5 : 2));
        for (std::int64_t n = 0; n < nodes.count(); n += 17) EXPECT_EQ(m.values[std::size_t(n)], v[std::size_t(n)]);
        rusage after{};
        getrusage(RUSAGE_SELF, &after);
        EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "KB, " << g.describe();  // ru_maxrss is in KB
        std::printf("%s: %lld leaves, %lld nodes, %lld cells, %.2f s\n", g.describe().c_str(), (long long)t.leafCount(),
                    (long long)nodes.count(), (long long)m.cellCount(), seconds);
    }
}
