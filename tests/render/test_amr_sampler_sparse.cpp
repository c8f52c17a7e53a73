// The AMR ray caster on trees at 16385^3 effective resolution: its leaf, split
// and node registries hold O(leaves) bytes, and it reproduces a field that the
// AMR interpolant represents exactly.
#include <gtest/gtest.h>

#include <random>

#include "amr/amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/render/amr_sampler.h"

using namespace wavamr;
using namespace amrtest;

// Node values linear along the bounded axes (constant along periodic ones, so
// the seam duplicates agree): the hierarchical surpluses of every node above
// level 0 vanish and the interpolant is that linear function everywhere.
TEST(AmrSamplerSparse, HugeGridsHoldWhatExists) {
    struct Case {
        std::array<int, 3> dims;
        std::array<bool, 3> periodic;
        int order;
    };
    for (const Case& c : std::vector<Case>{{{16385, 16385, 16385}, {false, false, false}, 4},
                                           {{16384, 16385, 16385}, {true, false, false}, 2},
                                           {{16000, 16100, 16385}, {false, false, false}, 4}}) {
        const GridHierarchy g(c.dims, c.periodic, c.order);
        const WaveletField f = sparseField(g, spotPoints(g, {g.axis(0).size / 3, g.axis(1).size / 2, g.axis(2).size * 3 / 4}));
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        const double w[3] = {c.periodic[0] ? 0.0 : 1.0, c.periodic[1] ? 0.0 : 2.0, c.periodic[2] ? 0.0 : -3.0};
        auto linear = [&](double x, double y, double z) { return 5.0 + w[0] * x + w[1] * y + w[2] * z; };
        std::vector<double> v(std::size_t(nodes.count()));
        for (std::int64_t n = 0; n < nodes.count(); ++n) {
            const std::array<int, 3> p = nodes.coord(n);
            v[std::size_t(n)] = linear(p[0], p[1], p[2]);
        }
        const AmrSampler s(t, nodes, v, f);
        EXPECT_EQ(s.leafCount(), t.leafCount());
        EXPECT_GT(s.hangingLeafCount(), 0);
        // Leaves (corner values, bounds), nodes, and the hanging hats prepared
        // per leaf: a hanging node lies on the boundary of a few leaves only.
        EXPECT_LE(s.hangingTermCount(), 8 * s.nodeCount()) << g.describe();
        EXPECT_LE(s.bytes(), 144 * s.leafCount() + 60 * s.nodeCount() + 24 * s.hangingTermCount() + 4096) << g.describe();
        if (g.padded()) {
            EXPECT_GT(s.extraNodeCount(), 0);
            continue;  // corners past the input take the field's values: not linear
        }
        EXPECT_EQ(s.extraNodeCount(), 0);
        std::mt19937 rng(5);
        const std::array<int, 3> spot{g.axis(0).size / 3, g.axis(1).size / 2, g.axis(2).size * 3 / 4};
        for (int i = 0; i < 4000; ++i) {
            // Half the points near the refined spot, half anywhere.
            std::array<double, 3> u;
            for (int a = 0; a < 3; ++a) {
                const double ext = g.axis(a).periodic ? g.axis(a).paddedSize : g.axis(a).size - 1;
                std::uniform_real_distribution<double> any(0.0, ext), near(spot[std::size_t(a)] - 40.0, spot[std::size_t(a)] + 40.0);
                u[std::size_t(a)] = std::clamp(i % 2 ? any(rng) : near(rng), 0.0, ext);
            }
            const double want = linear(u[0], u[1], u[2]);
            ASSERT_NEAR(s.valueAtFine(u), want, 1e-9 * 1e5) << g.describe() << " at " << u[0] << " " << u[1] << " " << u[2];
        }
    }
}
