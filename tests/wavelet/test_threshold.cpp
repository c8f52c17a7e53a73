#include <gtest/gtest.h>

#include <random>

#include "test_util.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;

namespace {
// A smooth field with a sharp feature close to a corner, where one-sided
// stencils do the work, plus a broad background.
double feature(double x, double y, double z, std::array<int, 3> n) {
    const double X = x / n[0], Y = y / std::max(1, n[1] - 1), Z = z / std::max(1, n[2] - 1);
    const double r2 = (X - 0.9) * (X - 0.9) + (Y - 0.85) * (Y - 0.85) + (Z - 0.1) * (Z - 0.1);
    return std::exp(-r2 / 0.004) + 0.3 * std::cos(3 * X + 2 * Y) * (1 + Z);
}
}  // namespace

// max |u - u_eps| <= C eps ||u|| with C <= 5, over orders, sizes (odd, even,
// prime), boundary modes and a sweep of eps.
TEST(Threshold, ErrorIsBoundedByFiveEpsNormEverywhere) {
    const std::vector<std::array<int, 3>> sizes = {{33, 33, 33}, {32, 32, 32}, {37, 29, 31}, {40, 24, 1}, {64, 1, 1}};
    for (int order : {2, 4, 6})
        for (const auto& n : sizes)
            for (bool periodic : {false, true}) {
                const std::vector<double> v = sampleGrid(n, [&](double x, double y, double z) { return feature(x, y, z, n); });
                for (double eps : {1e-1, 3e-2, 1e-2, 1e-3, 1e-4}) {
                    EncodeOptions opt;
                    opt.order = order;
                    opt.eps = eps;
                    opt.periodic = {periodic, periodic, periodic};
                    const WaveletField f = encode(v.data(), n, opt);
                    const std::vector<double> back = decode(f);
                    ASSERT_EQ(back.size(), v.size());
                    const double err = maxAbsDiff(v, back);
                    EXPECT_LE(err, 5 * eps * f.normValue)
                        << "order " << order << " " << f.grid.describe() << " eps " << eps << " C=" << err / (eps * f.normValue);
                }
            }
}

TEST(Threshold, KeptSetIsClosedUnderThePredictionStencils) {
    const std::array<int, 3> n{33, 25, 17};
    const std::vector<double> v = sampleGrid(n, [&](double x, double y, double z) { return feature(x, y, z, n); });
    for (int order : {2, 4, 6}) {
        EncodeOptions opt;
        opt.order = order;
        opt.eps = 3e-3;
        const WaveletField f = encode(v.data(), n, opt);
        const GridHierarchy& g = f.grid;
        std::vector<std::uint8_t> kept(std::size_t(g.paddedCount()), 0);
        for (auto idx : f.index) kept[idx] = 1;
        std::int64_t checked = 0;
        for (std::size_t t = 0; t < f.index.size(); ++t) {
            int x, y, z;
            g.unlinear(std::int64_t(f.index[t]), x, y, z);
            const int j = g.pointLevel(x, y, z);
            const int fam = g.family(x, y, z);
            const int c[3] = {x, y, z};
            std::vector<int> list[3];
            for (int a = 0; a < 3; ++a) {
                if (!(fam >> a & 1)) {
                    list[a] = {c[a]};
                    continue;
                }
                const int k = c[a] / g.stride(a, j);
                const Stencil st = predictionStencil(order, g.count(a, j - 1), k / 2, false);
                for (int q = 0; q < st.size; ++q) list[a].push_back((st.start + q) * g.stride(a, j - 1));
            }
            for (int zz : list[2])
                for (int yy : list[1])
                    for (int xx : list[0]) {
                        if (g.pointLevel(xx, yy, zz) == 0) continue;
                        EXPECT_TRUE(kept[std::size_t(g.linear(xx, yy, zz))]);
                        ++checked;
                    }
        }
        EXPECT_GT(checked, 0);
        f.validate();
    }
}

TEST(Threshold, KeepsFewerPointsAsEpsGrowsAndTheFieldIsSorted) {
    const std::array<int, 3> n{65, 65, 65};
    const std::vector<double> v = sampleGrid(n, [&](double x, double y, double z) { return feature(x, y, z, n); });
    double last = 2.0;
    for (double eps : {1e-5, 1e-4, 1e-3, 1e-2, 1e-1}) {
        EncodeOptions opt;
        opt.eps = eps;
        const WaveletField f = encode(v.data(), n, opt);
        EXPECT_LE(f.sigma(), last);
        last = f.sigma();
        f.validate();
    }
    EXPECT_LT(last, 0.02);
}

TEST(Threshold, RethresholdEqualsEncodingWithTheLargerEps) {
    const std::array<int, 3> n{33, 33, 9};
    const std::vector<double> v = sampleGrid(n, [&](double x, double y, double z) { return feature(x, y, z, n); });
    EncodeOptions opt;
    opt.eps = 1e-4;
    const WaveletField fine = encode(v.data(), n, opt);
    opt.eps = 1e-2;
    const WaveletField direct = encode(v.data(), n, opt);
    const WaveletField re = rethreshold(fine, 1e-2);
    EXPECT_EQ(re.index, direct.index);
    EXPECT_EQ(re.value, direct.value);
}

TEST(Threshold, ConstantAndZeroFieldsKeepOnlyTheCoarseGrid) {
    const std::array<int, 3> n{17, 17, 17};
    for (double c : {0.0, 3.5}) {
        std::vector<double> v(17 * 17 * 17, c);
        EncodeOptions opt;
        const WaveletField f = encode(v.data(), n, opt);
        EXPECT_EQ(f.detailCount(), 0);
        EXPECT_EQ(maxAbsDiff(decode(f), v), 0.0);
    }
}

TEST(Threshold, RejectsNanInfAndBadEps) {
    const std::array<int, 3> n{9, 9, 1};
    std::vector<double> v(81, 1.0);
    EncodeOptions opt;
    opt.eps = -1;
    EXPECT_THROW(encode(v.data(), n, opt), InputError);
    opt.eps = 1e-2;
    v[40] = std::nan("");
    EXPECT_THROW(encode(v.data(), n, opt), InputError);
    v[40] = INFINITY;
    EXPECT_THROW(encode(v.data(), n, opt), InputError);
}
