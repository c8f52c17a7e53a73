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

/// The block that holds fine coordinates @p u: written from the definition
/// (cells of the level-L grid, the last ones closed).
std::int64_t blockIndex(const WaveletSampler& s, const WaveletField& f, const double u[3]) {
    const auto nb = s.blockDims();
    std::int64_t b[3];
    for (int a = 0; a < 3; ++a) {
        const int B = f.grid.stride(a, s.coarseLevel());
        b[a] = std::min<std::int64_t>(std::int64_t(std::floor(u[a] / B)), nb[std::size_t(a)] - 1);
    }
    return b[0] + nb[0] * (b[1] + std::int64_t(nb[1]) * b[2]);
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

// The wavelet sampler's block bounds hold every value (orders 2/4/6, padded,
// periodic), and skipping keeps the image bytes (with and without the
// screen-space rule, 1 and 2 threads); with cutoffs there are no bounds.
TEST(FastWavelet, BlockBoundsHoldAndSkippingKeepsTheBytes) {
    std::int64_t skippedAll = 0;  // the bounds are loose on these small blocks: some skip, some do not
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        WaveletSamplerOptions wo;
        wo.coarseSize = 8;
        const WaveletSampler s(f, wo);
        std::mt19937 rng(9);
        std::uniform_real_distribution<double> U(0, 1);
        int outside = 0;
        double widest = 0;
        for (int k = 0; k < 20000; ++k) {
            const double u[3] = {U(rng) * (c.n[0] - 1), U(rng) * (c.n[1] - 1), U(rng) * (c.n[2] - 1)};
            double lo, hi;
            const std::int64_t blk = blockIndex(s, f, u);
            s.blockBounds(blk, lo, hi);
            ASSERT_TRUE(std::isfinite(lo) && std::isfinite(hi));
            widest = std::max(widest, hi - lo);
            const double v = s.value(u[0], u[1], u[2]);
            outside += v < lo - 1e-12 || v > hi + 1e-12;
        }
        EXPECT_EQ(outside, 0) << "order " << c.order;
        for (double pixels : {0.0, 2.0}) {
            WaveletSamplerOptions o2 = wo;
            o2.screenSpacePixels = pixels;
            const WaveletSampler ss(f, o2);
            ViewOptions view;
            view.width = 64;
            view.height = 56;
            view.azimuth = 30;
            view.elevation = 20;
            const Camera cam = cameraForBounds(ss.bounds(), view);
            const TransferFunction tf = hollow(f.inputMin, f.inputMax, 8.0 / ss.bounds().largestSide());
            RenderOptions on, off;
            off.skipEmpty = false;
            RenderStats son, soff;
            const RadianceImage img = renderImage(ss, cam, tf, off, &soff);
            const RadianceImage fast = renderImage(ss, cam, tf, on, &son);
            EXPECT_TRUE(sameBytes(img, fast)) << c.order << " screen space " << pixels;
            skippedAll += son.skipped;
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            EXPECT_TRUE(sameBytes(renderImage(ss, cam, tf, on), fast));
        }
    }
    EXPECT_GT(skippedAll, 0);
    WaveletSamplerOptions cut;
    cut.scalingCutoff = 1;
    const WaveletSampler sc(encodeCase(cases()[0], 1e-3), cut);
    double lo, hi;
    sc.blockBounds(0, lo, hi);
    EXPECT_TRUE(std::isinf(lo) && std::isinf(hi));
}

// The AMR sampler's own march (RenderOptions::samplerMarch, the default)
// against the generic loop it replaces (span, valueRegion and sample asked in
// turn): the same bytes, for conforming and plain leaves, orthographic and
// perspective, a transfer function with empty intervals and one without,
// skipping on and off, two step factors and early termination off; 1 and 2
// threads. The march takes no more samples. With spans cut at empty macro
// cells (RenderOptions::emptyCuts, the default) the image moves within a
// stated bound, and not at all for a transfer function without zero intervals.
TEST(FastAmr, OwnMarchKeepsTheGenericLoopsBytes) {
    std::int64_t marched = 0;
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        const Amr a(f);
        for (bool conforming : {true, false}) {
            AmrSamplerOptions o;
            o.conforming = conforming;
            const AmrSampler s(a.tree, a.nodes, a.values, f, o);
            for (Projection proj : {Projection::Perspective, Projection::Orthographic}) {
                ViewOptions view;
                view.width = 64;
                view.height = 52;
                view.azimuth = 30;
                view.elevation = 20;
                view.projection = proj;
                const Camera cam = cameraForBounds(s.bounds(), view);
                const double density = 8.0 / s.bounds().largestSide();
                for (int t = 0; t < 2; ++t) {
                    const TransferFunction tf = t == 0 ? hollow(f.inputMin, f.inputMax, density)
                                                       : presetTransferFunction("viridis", f.inputMin, f.inputMax, density);
                    for (int variant = 0; variant < 3; ++variant) {
                        RenderOptions generic, own, cuts;
                        generic.samplerMarch = false;
                        own.emptyCuts = false;
                        if (variant == 1) generic.skipEmpty = own.skipEmpty = cuts.skipEmpty = false;
                        if (variant == 2) {
                            generic.stepFactor = own.stepFactor = cuts.stepFactor = 0.3;
                            generic.minTransmittance = own.minTransmittance = cuts.minTransmittance = 0;
                        }
                        RenderStats sg, so;
                        const RadianceImage ref = renderImage(s, cam, tf, generic, &sg);
                        const RadianceImage img = renderImage(s, cam, tf, own, &so);
                        EXPECT_TRUE(sameBytes(ref, img)) << c.order << " conforming " << conforming << " tf " << t << " variant " << variant;
                        EXPECT_EQ(sg.spans, so.spans);
                        EXPECT_EQ(sg.terminated, so.terminated);
                        EXPECT_LE(so.samples, sg.samples);
                        marched += so.samples;
                        // Spans cut at empty macro cells: the samples next to them move, the
                        // image changes by a step's worth of quadrature error; without zero
                        // intervals in the transfer function nothing changes.
                        RenderStats sc;
                        const RadianceImage cut = renderImage(s, cam, tf, cuts, &sc);
                        double worst = 0, sum = 0;
                        for (std::size_t i = 0; i < ref.rgba.size(); ++i) {
                            worst = std::max(worst, std::abs(cut.rgba[i] - ref.rgba[i]));
                            sum += std::abs(cut.rgba[i] - ref.rgba[i]);
                        }
                        if (t == 1) {
                            EXPECT_TRUE(sameBytes(ref, cut));
                        } else {  // measured: max 0.016, mean 2.5e-5 (radiance in [0, 1])
                            EXPECT_LT(worst, 0.04) << c.order << " conforming " << conforming << " variant " << variant;
                            EXPECT_LT(sum / double(ref.rgba.size()), 1e-4);
                            EXPECT_LT(sc.spans, sg.spans);
                        }
                        if (variant == 0) {
                            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
                            EXPECT_TRUE(sameBytes(renderImage(s, cam, tf, own), img));
                        }
                    }
                }
            }
        }
    }
    EXPECT_GT(marched, 0);
}
