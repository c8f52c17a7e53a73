#include <gtest/gtest.h>

#include <random>

#include "test_util.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;

namespace {
struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int order;
};
std::vector<Case> cases() {
    std::vector<Case> c;
    for (int order : {2, 4, 6}) {
        c.push_back({{33, 17, 9}, {false, false, false}, order});
        c.push_back({{32, 16, 24}, {true, true, true}, order});
        c.push_back({{20, 13, 1}, {false, false, false}, order});  // 2-D, even and prime
        c.push_back({{37, 1, 1}, {false, false, false}, order});   // 1-D prime
        c.push_back({{24, 19, 16}, {true, false, true}, order});   // mixed
    }
    return c;
}
}  // namespace

TEST(Lifting, WeightsReproducePolynomialsOfDegreeBelowOrder) {
    for (int order : {2, 4, 6})
        for (int nc : {order, order + 3})
            for (int k = 0; k < nc - 1; ++k) {
                const Stencil st = predictionStencil(order, nc, k, false);
                for (int deg = 0; deg < order; ++deg) {
                    double pred = 0;
                    for (int q = 0; q < st.size; ++q) pred += st.weights[q] * std::pow(double(st.start + q), deg);
                    EXPECT_NEAR(pred, std::pow(k + 0.5, deg), 1e-9 * std::pow(nc, deg)) << order << " " << k << " " << deg;
                }
            }
}

TEST(Transform, ForwardThenInverseReproducesTheInput) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (const Case& c : cases()) {
        GridHierarchy g(c.dims, c.periodic, c.order);
        std::vector<double> v(std::size_t(g.paddedCount()));
        for (auto& x : v) x = u(rng);
        std::vector<double> d = forwardTransform(g, v);
        inverseTransform(g, d);
        EXPECT_LT(maxAbsDiff(v, d), 1e-12) << g.describe();
    }
}

TEST(Transform, DetailsOfPolynomialsBelowTheOrderVanishEverywhere) {
    for (const Case& c : cases()) {
        if (c.periodic[0] || c.periodic[1] || c.periodic[2]) continue;  // polynomials are not periodic
        GridHierarchy g(c.dims, c.periodic, c.order);
        const int p = c.order - 1;  // total degree p in each variable at most
        const auto pd = g.paddedDims();
        auto poly = [&](double x, double y, double z) {
            x /= pd[0];
            y /= pd[1];
            z /= pd[2];
            return 1.0 + std::pow(x, p) - 0.5 * std::pow(y, p) * x + std::pow(z, p) * std::pow(y, p - 1) + x * y * z;
        };
        const std::vector<double> v = sampleGrid(pd, poly);
        const std::vector<double> d = forwardTransform(g, v);
        double worst = 0;
        for (int k = 0; k < pd[2]; ++k)
            for (int j = 0; j < pd[1]; ++j)
                for (int i = 0; i < pd[0]; ++i)
                    if (g.pointLevel(i, j, k) > 0) worst = std::max(worst, std::abs(d[std::size_t(g.linear(i, j, k))]));
        EXPECT_LT(worst, 1e-12) << g.describe();
    }
}

TEST(Transform, PeriodicTrigonometricFieldHasSmallDetailsAtTheSeams) {
    GridHierarchy g({64, 64, 1}, {true, true, false}, 6);
    auto f = [](double x, double y, double) { return std::sin(2 * M_PI * x / 64) * std::cos(2 * M_PI * y / 64); };
    const std::vector<double> v = sampleGrid(g.paddedDims(), f);
    const std::vector<double> d = forwardTransform(g, v);
    double seam = 0, interior = 0;
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            if (g.pointLevel(i, j, 0) != g.maxLevel()) continue;
            double& m = (i < 4 || i > 59 || j < 4 || j > 59) ? seam : interior;
            m = std::max(m, std::abs(d[std::size_t(g.linear(i, j, 0))]));
        }
    EXPECT_LT(seam, 2 * interior + 1e-15);  // wrap-around stencils: no boundary blow-up
}

TEST(Transform, PaddingExtendsSmoothlyAndCropRecoversTheInput) {
    GridHierarchy g({30, 1, 1}, {false, false, false}, 4);
    ASSERT_GT(g.axis(0).paddedSize, 30);
    std::vector<double> in(30);
    for (int i = 0; i < 30; ++i) in[std::size_t(i)] = 0.1 * i;  // a line extends exactly, within range
    std::vector<double> p = padVolume(g, in.data());
    for (int i = 30; i < g.axis(0).paddedSize; ++i) EXPECT_LE(p[std::size_t(i)], 2.9 + 1e-12);  // clamped to the range
    EXPECT_EQ(cropVolume(g, p.data()), in);
}
