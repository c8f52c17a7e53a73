// nodeValues' sparse path (valuesAt at the nodes) against the dense level-grid
// oracle and the dense inverse, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/wavelet/sparse.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A smooth field with a sharp front, thresholded: details on every level near the front.
WaveletField frontField(std::array<int, 3> n, std::array<bool, 3> periodic, int order, double eps, int maxLevels = -1) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double x = double(i) / n[0], y = double(j) / n[1], z = double(k) / std::max(1, n[2]);
                v[t++] = std::tanh((x + 0.5 * y - 0.6 + 0.1 * std::sin(6.28 * z)) * 30) + 0.3 * std::cos(6.28 * y) * z;
            }
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.periodic = periodic;
    opt.maxLevels = maxLevels;
    return encode(v.data(), n, opt);
}

struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int maxLevels;
};

}  // namespace

TEST(NodeValuesSparse, BitIdenticalToTheDenseOracleAndTheInverse) {
    const std::vector<Case> cases = {
        {{33, 33, 33}, {false, false, false}, -1},
        {{37, 29, 31}, {false, false, false}, -1},  // padded
        {{32, 24, 17}, {true, false, false}, -1},   // periodic x (duplicate plane), padded y, z
        {{32, 32, 16}, {true, true, true}, -1},     // periodic
        {{65, 17, 9}, {false, false, false}, -1},   // anisotropic level counts
        {{45, 38, 1}, {false, false, false}, -1},   // 2-D
        {{64, 40, 1}, {true, false, false}, -1},    // 2-D periodic x
        {{40, 24, 20}, {true, true, false}, 2},     // capped levels
    };
    for (int order : {2, 4, 6})
        for (const Case& c : cases) {
            const WaveletField f = frontField(c.dims, c.periodic, order, 2e-3, c.maxLevels);
            const AmrNodes nodes = amrNodes(completeByBisection(f));
            NodeValueOptions dense;
            dense.finest = NodeValueOptions::Finest::Dense;
            const std::vector<double> ref = nodeValues(nodes, f, dense);
            const std::vector<double> got = nodeValues(nodes, f);
            std::vector<double> full = f.toDense();
            inverseTransform(f.grid, full);
            const std::vector<std::uint64_t> pts = nodeFinePoints(nodes, f.grid);
            ASSERT_EQ(got.size(), std::size_t(nodes.count()));
            std::int64_t bad = 0;
            for (std::size_t n = 0; n < got.size(); ++n)
                bad += !sameBits(got[n], ref[n]) || !sameBits(got[n], full[pts[n]]);
            EXPECT_EQ(bad, 0) << "order " << order << " " << f.grid.describe();
            EXPECT_GT(nodeValuesWorkBytes(nodes, f.grid), 8 * nodes.count());
        }
}

// A 513^3 field with a few hundred details near one corner: the sparse path's
// work is a small fraction of the dense oracle's, and the values are the same bits.
TEST(NodeValuesSparse, MemoryFollowsTheNodesOnALargeSparseField) {
    const GridHierarchy g({513, 513, 513}, {false, false, false}, 4);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    WaveletField f;
    f.grid = g;
    f.coarse.resize(std::size_t(g.levelCount(0)));
    for (double& v : f.coarse) v = u(rng);
    std::vector<std::uint64_t> seeds;
    for (int t = 0; t < 300; ++t) {
        const int j = 1 + int(rng() % std::uint64_t(g.maxLevel()));
        int c[3];
        for (int a = 0; a < 3; ++a) {
            const int s = g.stride(a, j);
            c[a] = std::min(((40 + int(rng() % 24)) / s | 1) * s, g.axis(a).paddedSize - 1 - s);
        }
        seeds.push_back(std::uint64_t(g.linear(c[0], c[1], c[2])));
    }
    f.index = sortToFieldOrder(g, closeUnderStencils(g, seeds), f.groupOffset);
    f.value.resize(f.index.size());
    for (double& v : f.value) v = u(rng);
    f.validate();
    const AmrNodes nodes = amrNodes(completeByBisection(f));
    const std::int64_t sparse = nodeValuesWorkBytes(nodes, g);
    const std::int64_t dense = nodeValuesWorkBytes(nodes, g, NodeValueOptions::Finest::Auto);
    EXPECT_LT(sparse * 8, dense) << "sparse " << sparse << " dense " << dense << " nodes " << nodes.count();
    const std::vector<double> got = nodeValues(nodes, f);
    NodeValueOptions oracle;
    oracle.finest = NodeValueOptions::Finest::Auto;
    const std::vector<double> again = nodeValues(nodes, f, oracle);
    std::int64_t bad = 0;
    for (std::size_t n = 0; n < got.size(); ++n) bad += !sameBits(got[n], again[n]);
    EXPECT_EQ(bad, 0);
}
