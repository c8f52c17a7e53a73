// Issue 13's speed-ups, checked against what they replace: the AMR sampler's
// per-leaf hanging terms against the hash look-ups, leaf bounds against
// sampled values, empty-space skipping against rendering without it (same
// bytes), the transfer function's zero intervals against point evaluation.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "render_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/render/amr_sampler.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/volume_sampler.h"
#include "wavamr/render/wavelet_sampler.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;

namespace {

struct Case {
    std::array<int, 3> n;
    std::array<bool, 3> periodic;
    int order;
};

const std::vector<Case>& cases() {
    static const std::vector<Case> c = {{{33, 33, 33}, {false, false, false}, 4},
                                        {{37, 29, 31}, {false, false, false}, 2},
                                        {{32, 30, 32}, {true, false, true}, 6}};
    return c;
}

WaveletField encodeCase(const Case& c, double eps) {
    const Volume v = test::sampleVolume(c.n, [&](double x, double y, double z) { return test::blobs(x, y, z, c.n[0] - 1.0); });
    EncodeOptions eo;
    eo.eps = eps;
    eo.order = c.order;
    eo.periodic = c.periodic;
    return encode(v, eo);
}

struct Amr {
    AmrTree tree;
    AmrNodes nodes;
    std::vector<double> values;
    explicit Amr(const WaveletField& f) : tree(completeByBisection(f)), nodes(amrNodes(tree)), values(nodeValues(nodes, f)) {}
};

/// A transfer function with no extinction over two intervals of [lo, hi]:
/// the field's background is empty, its blobs' flanks are not.
TransferFunction hollow(double lo, double hi, double density) {
    TransferFunction tf = presetTransferFunction("viridis", lo, hi, density);
    const double w = hi - lo;
    tf.opacity = {{lo, 0.0}, {lo + 0.3 * w, 0.0}, {lo + 0.5 * w, density}, {lo + 0.7 * w, 0.0}, {lo + 0.8 * w, 0.0},
                  {hi, density}};
    return tf;
}

bool sameBytes(const RadianceImage& a, const RadianceImage& b) {
    return a.width == b.width && a.height == b.height && a.rgba == b.rgba;
}

}  // namespace

// The hanging terms prepared per leaf give the values of the look-up path
// (to round-off), on orders 2/4/6, padded and periodic grids.
TEST(FastAmr, PreparedHangingTermsEqualTheLookups) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        const Amr a(f);
        const AmrSampler s(a.tree, a.nodes, a.values, f);
        ASSERT_GT(s.hangingLeafCount(), 0);
        ASSERT_GT(s.hangingTermCount(), s.hangingLeafCount());
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> U(0, 1);
        double worst = 0;
        for (int k = 0; k < 20000; ++k) {
            const std::array<double, 3> u = {U(rng) * (c.n[0] - 1), U(rng) * (c.n[1] - 1), U(rng) * (c.n[2] - 1)};
            worst = std::max(worst, std::abs(s.valueAtFine(u) - s.valueAtFineByLookup(u)));
        }
        EXPECT_LT(worst, 1e-12) << c.n[0] << "x" << c.n[1] << "x" << c.n[2] << " order " << c.order;
    }
}

// Every sampled value lies in its leaf's bounds (the skipping's premise),
// hanging leaves included, also on faces and corners.
TEST(FastAmr, LeafBoundsHoldTheInterpolant) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        const Amr a(f);
        for (bool conforming : {true, false}) {
            AmrSamplerOptions o;
            o.conforming = conforming;
            const AmrSampler s(a.tree, a.nodes, a.values, f, o);
            std::mt19937 rng(5);
            std::uniform_real_distribution<double> U(0, 1);
            int outside = 0, checked = 0;
            for (int k = 0; k < 30000; ++k) {
                std::array<double, 3> u = {U(rng) * (c.n[0] - 1), U(rng) * (c.n[1] - 1), U(rng) * (c.n[2] - 1)};
                if (k % 3 == 0) u[std::size_t(k % 9 / 3)] = std::floor(u[std::size_t(k % 9 / 3)]);  // on a fine grid plane
                double lo, hi;
                s.leafBoundsAtFine(u, lo, hi);
                const double v = s.valueAtFine(u);
                const double tol = 1e-12 * (std::abs(lo) + std::abs(hi) + 1);
                outside += v < lo - tol || v > hi + tol;
                ++checked;
            }
            EXPECT_EQ(outside, 0) << "of " << checked << ", conforming " << conforming;
        }
    }
}

TEST(FastRender, ZeroIntervalsOfTheTransferFunction) {
    const TransferFunction tf = hollow(0.0, 1.0, 2.0);
    const TransferLookup look(tf);
    ASSERT_TRUE(look.hasZeroIntervals());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-0.2, 1.2);
    for (int k = 0; k < 20000; ++k) {
        double lo = U(rng), hi = U(rng);
        if (lo > hi) std::swap(lo, hi);
        bool zero = true;  // independent: the curve at many points (piecewise linear: the knots and the ends decide)
        for (int i = 0; i <= 64 && zero; ++i) zero = tf.extinction(lo + (hi - lo) * i / 64.0) == 0.0;
        for (const auto& p : tf.opacity)
            if (p[0] > lo && p[0] < hi) zero = zero && p[1] == 0.0;
        EXPECT_EQ(look.zeroOver(lo, hi), zero) << lo << " " << hi;
    }
    EXPECT_FALSE(look.zeroOver(NAN, 0.5));
    const TransferLookup full(presetTransferFunction("viridis:constant", 0, 1, 1));
    EXPECT_FALSE(full.hasZeroIntervals());
    // The linear ramp is 0 at and below its low end only.
    const TransferLookup ramp(presetTransferFunction("viridis:linear", 0, 1, 1));
    EXPECT_TRUE(ramp.zeroOver(-1.0, -0.5));
    EXPECT_FALSE(ramp.zeroOver(-1.0, 0.1));
}

// Skipping on and off: the same bytes, for the AMR method (conforming and
// plain), orthographic and perspective, 1 and 2 threads; it skips samples.
TEST(FastRender, EmptySpaceSkippingKeepsTheImageBytes) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        const Amr a(f);
        for (bool conforming : {true, false}) {
            AmrSamplerOptions o;
            o.conforming = conforming;
            const AmrSampler s(a.tree, a.nodes, a.values, f, o);
            for (Projection proj : {Projection::Perspective, Projection::Orthographic}) {
                ViewOptions view;
                view.width = 72;
                view.height = 60;
                view.azimuth = 30;
                view.elevation = 20;
                view.projection = proj;
                const Camera cam = cameraForBounds(s.bounds(), view);
                const TransferFunction tf = hollow(f.inputMin, f.inputMax, 8.0 / s.bounds().largestSide());
                RenderOptions on, off;
                off.skipEmpty = false;
                RenderStats son, soff;
                const RadianceImage img = renderImage(s, cam, tf, off, &soff);
                const RadianceImage fast = renderImage(s, cam, tf, on, &son);
                EXPECT_TRUE(sameBytes(img, fast)) << c.order << " conforming " << conforming;
                EXPECT_GT(son.skipped, soff.samples / 10);
                // Runs end at region ends, so fewer samples are wasted past early termination.
                EXPECT_LE(son.samples + son.skipped, soff.samples);
                tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
                EXPECT_TRUE(sameBytes(renderImage(s, cam, tf, on), fast));
            }
        }
    }
}
