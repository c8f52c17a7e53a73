// Top-down sparse sampling against the dense path (sample the grid ->
// forwardTransform -> keepMask): kept set, detail values bit for bit, the
// threshold's error bound, stencil closure, thread-count independence, and a
// 16385^3 field whose memory follows its few kept details.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "wavamr/error.h"
#include "wavamr/samples/samples.h"
#include "wavamr/samples/topdown.h"
#include "wavamr/wavelet/evaluate.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;
using namespace wavamr::samples;

namespace {

/// The sample on the whole padded grid (f itself past the input, as the
/// top-down sampler takes it), rounded to float32 if asked.
Volume paddedVolume(const AnalyticSample& s, const GridHierarchy& g, bool float32) {
    AnalyticSample p = s;
    p.dims = g.paddedDims();
    Volume v = sampleVolume(p);
    if (float32)
        for (double& x : v.values) x = double(float(x));
    return v;
}

struct Comparison {
    std::int64_t denseKept = 0;    ///< details the dense path keeps (same threshold)
    std::int64_t missed = 0;       ///< of those, not in the top-down field
    double worstMissed = 0.0;      ///< largest |d| / threshold among the missed
    std::int64_t extra = 0;        ///< top-down details the dense path does not keep
    std::int64_t valueMismatch = 0;///< common details whose values differ (any bit)
    double decodeError = 0.0;      ///< max |decode(top-down) - f| over the input grid
};

/// Compares a top-down field with the dense path on the same samples and threshold.
Comparison compareWithDense(const AnalyticSample& s, const WaveletField& td, bool float32) {
    const GridHierarchy& g = td.grid;
    const Volume v = paddedVolume(s, g, float32);
    const GridHierarchy gp(v.dims, s.periodic, g.order());
    EXPECT_EQ(gp.paddedDims(), g.paddedDims());
    EXPECT_EQ(gp.maxLevel(), g.maxLevel());
    const std::vector<double> dense = forwardTransform(gp, v.values);
    const double threshold = td.eps * td.normValue;
    const std::vector<std::uint8_t> mask = keepMask(gp, dense, threshold);
    std::unordered_map<std::uint64_t, double> have;
    for (std::size_t t = 0; t < td.index.size(); ++t) have.emplace(td.index[t], td.value[t]);
    Comparison c;
    for (std::int64_t t = 0; t < gp.paddedCount(); ++t) {
        int x, y, z;
        gp.unlinear(t, x, y, z);
        if (gp.pointLevel(x, y, z) == 0) {
            continue;
        }
        if (!mask[std::size_t(t)]) continue;
        ++c.denseKept;
        const auto it = have.find(std::uint64_t(t));
        if (it == have.end()) {
            ++c.missed;
            c.worstMissed = std::max(c.worstMissed, std::abs(dense[std::size_t(t)]) / threshold);
        }
    }
    for (std::size_t t = 0; t < td.index.size(); ++t) {
        if (!mask[td.index[t]]) ++c.extra;
        if (std::memcmp(&td.value[t], &dense[td.index[t]], sizeof(double)) != 0) ++c.valueMismatch;
    }
    // Coarse values are the samples.
    for (int k = 0; k < g.count(2, 0); ++k)
        for (int j = 0; j < g.count(1, 0); ++j)
            for (int i = 0; i < g.count(0, 0); ++i)
                EXPECT_EQ(td.coarse[std::size_t(i + g.count(0, 0) * (j + std::int64_t(g.count(1, 0)) * k))],
                          dense[std::size_t(g.linear(i * g.stride(0, 0), j * g.stride(1, 0), k * g.stride(2, 0)))]);
    const std::vector<double> dec = decode(td);
    const auto dims = g.dims();
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const double f = v.values[std::size_t(gp.linear(i, j, k))];
                c.decodeError = std::max(c.decodeError, std::abs(dec[std::size_t(i + dims[0] * (j + std::int64_t(dims[1]) * k))] - f));
            }
    return c;
}

/// Every kept point's stencil points of levels >= 1 are kept (from the definition).
std::int64_t unclosedStencilPoints(const WaveletField& f) {
    const GridHierarchy& g = f.grid;
    std::unordered_set<std::uint64_t> kept(f.index.begin(), f.index.end());
    std::int64_t bad = 0;
    for (std::uint64_t idx : f.index) {
        int c[3];
        g.unlinear(std::int64_t(idx), c[0], c[1], c[2]);
        const int j = g.pointLevel(c[0], c[1], c[2]);
        std::vector<int> lists[3];
        for (int a = 0; a < 3; ++a) {
            const int ci = c[a] / g.stride(a, j);
            if (!(g.refines(a, j) && (ci & 1))) {
                lists[a] = {c[a]};
                continue;
            }
            const int nc = g.count(a, j - 1);
            const Stencil st = predictionStencil(g.order(), nc, ci / 2, g.axis(a).periodic);
            for (int q = 0; q < st.size; ++q) lists[a].push_back((((st.start + q) % nc + nc) % nc) * g.stride(a, j - 1));
        }
        for (int z : lists[2])
            for (int y : lists[1])
                for (int x : lists[0])
                    if (g.pointLevel(x, y, z) > 0 && !kept.count(std::uint64_t(g.linear(x, y, z)))) ++bad;
    }
    return bad;
}

void expectMatchesDense(const AnalyticSample& s, TopDownOptions o, const std::string& what) {
    TopDownStats st;
    const WaveletField td = sampleTopDown(s, o, &st);
    td.validate("top-down " + what);
    const Comparison c = compareWithDense(s, td, o.float32);
    EXPECT_EQ(c.missed, 0) << what << ": misses " << c.missed << " of " << c.denseKept << " dense details, worst |d|/T = " << c.worstMissed;
    EXPECT_EQ(c.extra, 0) << what;
    EXPECT_EQ(c.valueMismatch, 0) << what;
    EXPECT_LE(c.decodeError, 5 * o.eps * td.normValue) << what;
    EXPECT_EQ(unclosedStencilPoints(td), 0) << what;
    EXPECT_GT(c.denseKept, 0) << what << ": a test that keeps nothing checks nothing";
}

}  // namespace

// The tree rule alone (no level computed in full past level 1), every order,
// cubes 33..129, two thresholds: nothing the dense path keeps is missed.
TEST(TopDown, GaussianTreeRuleMatchesDenseEveryOrder) {
    for (int order : {2, 4, 6})
        for (int n : {33, 65, 129})
            for (double eps : {1e-2, 1e-3}) {
                if (n == 129 && order != 4) continue;  // keep the test fast
                TopDownOptions o;
                o.order = order;
                o.eps = eps;
                o.fullLevelPoints = 0;
                expectMatchesDense(gaussianSample({n, n, n}, 0.1), o,
                                   "gaussian n=" + std::to_string(n) + " order " + std::to_string(order) + " eps " + std::to_string(eps));
            }
}

TEST(TopDown, HydrogenMatchesDense) {
    HydrogenOptions h;
    for (int order : {2, 4, 6}) {
        TopDownOptions o;
        o.order = order;
        o.eps = 1e-2;
        o.float32 = true;  // what `wavamr sample` encodes by default
        o.fullLevelPoints = 0;
        expectMatchesDense(hydrogenSample({65, 65, 65}, h), o, "hydrogen 65 order " + std::to_string(order));
    }
    TopDownOptions o;
    o.eps = 3e-3;
    o.fullLevelPoints = 0;
    h.n = 3, h.l = 1, h.m = 1, h.real = true;
    expectMatchesDense(hydrogenSample({129, 97, 81}, h), o, "hydrogen 3,1,1 real 129x97x81");
}

// Periodic x and y, a plume field with sharp layers; 2-D; padded sizes.
TEST(TopDown, ConvectionPeriodicTwoDAndPaddedSizes) {
    TopDownOptions o;
    o.fullLevelPoints = 0;
    o.eps = 2e-2;
    ConvectionOptions co;
    co.edgeWidth = 2.0;
    expectMatchesDense(convectionSample({64, 64, 33}, co), o, "convection 64x64x33 periodic");
    expectMatchesDense(gaussianSample({129, 129, 1}, 0.08), o, "gaussian 2-D 129x129");
    // Not m 2^L + 1: the top-down field takes f on the padded points.
    for (int order : {2, 4, 6}) {
        o.order = order;
        expectMatchesDense(gaussianSample({37, 29, 31}, 0.1), o, "gaussian 37x29x31 order " + std::to_string(order));
        expectMatchesDense(gaussianSample({40, 50, 44}, 0.1), o, "gaussian 40x50x44 order " + std::to_string(order));
    }
}

// The defaults (coarse levels in full) against the dense encode of the sampled
// volume itself: encode's kept set (its norm >= ours) lies inside ours, values equal.
TEST(TopDown, ContainsWhatEncodeKeeps) {
    for (const char* name : {"hydrogen", "gaussian", "step", "ramp"}) {
        const AnalyticSample s = analyticSample(name, {65, 65, 65});
        TopDownOptions o;
        o.eps = 1e-2;
        o.fullLevelPoints = 1000;  // levels 1..2 in full, the rest top-down
        const WaveletField td = sampleTopDown(s, o);
        EncodeOptions eo;
        eo.eps = o.eps;
        const WaveletField enc = encode(sampleVolume(s), eo);
        EXPECT_GE(enc.normValue, td.normValue) << name;
        EXPECT_EQ(enc.coarse, td.coarse) << name;
        std::unordered_map<std::uint64_t, double> have;
        for (std::size_t t = 0; t < td.index.size(); ++t) have.emplace(td.index[t], td.value[t]);
        std::int64_t missing = 0, differ = 0;
        for (std::size_t t = 0; t < enc.index.size(); ++t) {
            const auto it = have.find(enc.index[t]);
            if (it == have.end()) ++missing;
            else if (it->second != enc.value[t]) ++differ;
        }
        EXPECT_EQ(missing, 0) << name;
        EXPECT_EQ(differ, 0) << name;
        if (std::string(name) == "ramp") {
            EXPECT_EQ(td.detailCount(), 0);
        }
    }
}

TEST(TopDown, SameBytesAtOneAndTwoThreads) {
    const AnalyticSample s = hydrogenSample({97, 97, 97});
    TopDownOptions o;
    o.eps = 3e-3;
    o.fullLevelPoints = 0;
    WaveletField a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = sampleTopDown(s, o);
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = sampleTopDown(s, o);
    }
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(0, std::memcmp(a.value.data(), b.value.data(), a.value.size() * sizeof(double)));
    EXPECT_EQ(a.normValue, b.normValue);
}

// 16385^3 (4.4e12 points): a few thousand details, memory that follows them.
TEST(TopDown, HugeGridFollowsTheKeptDetails) {
    const AnalyticSample s = gaussianSample({16385, 16385, 16385}, 0.15);
    TopDownOptions o;
    o.eps = 1e-2;
    TopDownStats st;
    const WaveletField f = sampleTopDown(s, o, &st);
    f.validate("top-down 16385^3");
    EXPECT_EQ(f.grid.paddedCount(), std::int64_t(16385) * 16385 * 16385);
    EXPECT_GT(f.detailCount(), 100);
    EXPECT_LT(st.samples, 20000000);
    EXPECT_LT(st.workBytes, std::int64_t(512) << 20);
    EXPECT_EQ(unclosedStencilPoints(f), 0);
    EXPECT_EQ(f.normValue, 1.0);  // the centre is a coarse point
    // The threshold's bound at random grid points, by direct summation.
    FieldEvaluator ev(f);
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int> pick(0, 16384);
    double err = 0.0;
    for (int t = 0; t < 300; ++t) {
        const int i = pick(rng), j = pick(rng), k = pick(rng);
        err = std::max(err, std::abs(ev.at(i, j, k) - s.at(i, j, k)));
    }
    EXPECT_LE(err, 5 * o.eps * f.normValue);
}

TEST(TopDown, RejectsBadOptionsAndRunaways) {
    const AnalyticSample s = gaussianSample({33, 33, 33});
    TopDownOptions o;
    o.eps = 0;
    EXPECT_THROW(sampleTopDown(s, o), InputError);
    o = {};
    o.margin = 0;
    EXPECT_THROW(sampleTopDown(s, o), InputError);
    o = {};
    o.refineFactor = 2;
    EXPECT_THROW(sampleTopDown(s, o), InputError);
    o = {};
    o.maxSamples = 1000;
    EXPECT_THROW(sampleTopDown(s, o), RuntimeError);
}

TEST(TopDown, DenseGeneratorsEqualTheirAnalyticSamples) {
    const std::array<int, 3> d{20, 17, 13};
    EXPECT_EQ(sampleVolume(gaussianSample(d, 0.2)).values, gaussian(d, 0.2).values);
    EXPECT_EQ(sampleVolume(hydrogenSample(d)).values, hydrogen(d).values);
    EXPECT_EQ(sampleVolume(convectionSample(d)).values, convection(d).values);
    EXPECT_EQ(sampleVolume(stepSample(d)).values, step(d).values);
    EXPECT_EQ(sampleVolume(rampSample(d)).values, ramp(d).values);
    EXPECT_EQ(sampleVolume(hydrogenSample(d)).name, hydrogen(d).name);
    EXPECT_EQ(sampleVolume(gaussianSample(d)).name, gaussian(d).name);
}
