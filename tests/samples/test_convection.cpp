// The convection sample: physical shape (walls, layers, interior, plumes),
// the slice fill against the point evaluation, periodicity, determinism, and
// its sparsity in wavelets.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tbb/global_control.h>

#include "wavamr/error.h"
#include "wavamr/samples/samples.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using namespace wavamr::samples;

namespace {

double planeMean(const Volume& v, int k) {
    double s = 0;
    for (int j = 0; j < v.dims[1]; ++j)
        for (int i = 0; i < v.dims[0]; ++i) s += v.at(i, j, k);
    return s / (double(v.dims[0]) * v.dims[1]);
}

}  // namespace

TEST(Convection, WallsLayersInteriorAndPlumes) {
    const Volume v = convection({64, 64, 64});
    EXPECT_EQ(v.name, "temperature");
    EXPECT_DOUBLE_EQ(v.spacing[2], 1.0 / 63);
    double lo = 1, hi = 0;
    for (double x : v.values) lo = std::min(lo, x), hi = std::max(hi, x);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
    EXPECT_NEAR(planeMean(v, 0), 1.0, 1e-6);   // hot bottom
    EXPECT_NEAR(planeMean(v, 63), 0.0, 1e-6);  // cold top
    EXPECT_NEAR(planeMean(v, 32), 0.5, 0.03);  // well mixed
    // Thin layers: one spacing up, the tanh profile of width h has already
    // dropped to 0.5 + 0.5 (1 - tanh 1) = 0.62 (plumes add a little).
    EXPECT_NEAR(planeMean(v, 1), 0.5 + 0.5 * (1 - std::tanh(1.0)), 0.03);
    EXPECT_NEAR(planeMean(v, 62), 0.5 - 0.5 * (1 - std::tanh(1.0)), 0.03);
    // Rising hot and falling cold fluid in the interior.
    int hot = 0, cold = 0;
    for (int k = 16; k < 48; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i) hot += v.at(i, j, k) > 0.65, cold += v.at(i, j, k) < 0.35;
    EXPECT_GT(hot, 200);
    EXPECT_GT(cold, 200);
}

TEST(Convection, LayerWidthFollowsTheGridSpacing) {
    // Same number of points across the layer at every resolution.
    for (int n : {32, 64, 128}) {
        ConvectionOptions o;
        o.plumeDensity = 0;  // layers and interior only
        const Volume v = convection({8, 8, n}, o);
        EXPECT_NEAR(planeMean(v, 1), 0.5 + 0.5 * (1 - std::tanh(1.0)), 1e-3) << n;
        EXPECT_NEAR(planeMean(v, 3), 0.5 + 0.5 * (1 - std::tanh(3.0)), 2e-3) << n;
    }
}

TEST(Convection, SliceFillEqualsPointEvaluation) {
    for (bool periodic : {true, false}) {
        ConvectionOptions o;
        o.periodic = periodic;
        o.seed = 11;
        const std::array<int, 3> dims{40, 28, 33};
        const ConvectionModel m = convectionModel(dims, o);
        ASSERT_FALSE(m.plumes.empty());
        const Volume v = convection(dims, o);
        for (int k = 0; k < dims[2]; ++k)
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i) {
                    const std::array<double, 3> p{v.origin[0] + i * v.spacing[0], v.origin[1] + j * v.spacing[1],
                                                  v.origin[2] + k * v.spacing[2]};
                    ASSERT_EQ(v.at(i, j, k), convectionTemperature(m, p)) << i << "," << j << "," << k << " periodic=" << periodic;
                }
    }
}

TEST(Convection, PeriodicInXAndY) {
    const ConvectionModel m = convectionModel({64, 48, 64});
    EXPECT_DOUBLE_EQ(m.period[0], 64.0 / 63);
    EXPECT_DOUBLE_EQ(m.period[1], 48.0 / 63);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double maxDiff = 0, maxValue = 0;
    for (int t = 0; t < 20000; ++t) {
        const std::array<double, 3> p{u(rng) * m.period[0], u(rng) * m.period[1], u(rng)};
        const double a = convectionTemperature(m, p);
        const double b = convectionTemperature(m, {p[0] + m.period[0], p[1] - 2 * m.period[1], p[2]});
        maxDiff = std::max(maxDiff, std::abs(a - b));
        maxValue = std::max(maxValue, std::abs(a - 0.5));
    }
    EXPECT_LT(maxDiff, 1e-9);
    EXPECT_GT(maxValue, 0.2);  // the points did hit plumes or layers
    // A bounded box does not wrap: somewhere the two differ.
    ConvectionOptions b;
    b.periodic = false;
    const ConvectionModel mb = convectionModel({64, 48, 64}, b);
    EXPECT_DOUBLE_EQ(mb.period[0], 1.0);
    double diff = 0;
    for (const Plume& p : mb.plumes) {
        const std::array<double, 3> at{p.root[0], p.root[1], p.hot ? 0.1 : 0.9};
        diff = std::max(diff, std::abs(convectionTemperature(mb, at) - convectionTemperature(mb, {at[0] + 1.0, at[1], at[2]})));
    }
    EXPECT_GT(diff, 0.1);
}

TEST(Convection, DeterministicForASeedAndThreadCount) {
    ConvectionOptions o;
    std::vector<double> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = convection({48, 40, 36}, o).values;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = convection({48, 40, 36}, o).values;
    }
    EXPECT_TRUE(one == two);
    o.seed = 2;
    EXPECT_FALSE(convection({48, 40, 36}, o).values == one);
}

TEST(Convection, RejectsBadOptions) {
    EXPECT_THROW(convection({16, 16, 2}), InputError);
    EXPECT_THROW(convection({0, 16, 16}), InputError);
    ConvectionOptions o;
    o.edgeWidth = 0;
    EXPECT_THROW(convection({16, 16, 16}, o), InputError);
    o.edgeWidth = 1;
    o.plumeDensity = -1;
    EXPECT_THROW(convection({16, 16, 16}, o), InputError);
}

// The point of the sample: sharp layers and plumes over a smooth interior, so
// eps = 1e-2 at order 4 keeps few points, fewer as the grid refines (the kept
// band around each interface is a fixed number of points thick).
TEST(Convection, SparseInWavelets) {
    EncodeOptions e;
    e.order = 4;
    e.eps = 1e-2;
    e.periodic = {true, true, false};
    const double s64 = encode(convection({64, 64, 64}), e).sigma();
    const double s128 = encode(convection({128, 128, 128}), e).sigma();
    EXPECT_LT(s128, 0.12);
    EXPECT_LT(s128, 0.65 * s64);
}
