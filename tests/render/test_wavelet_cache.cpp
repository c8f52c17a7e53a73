// The wavelet sampler's cell cache (issue 13, second round) against the
// direct summation it replaces: the trilinear interpolation of a cell's
// fine-point values is the direct sum (every 1-D factor is linear between
// fine points) up to round-off, on orders 2/4/6, bounded, periodic and padded
// axes, every coarse level, with and without the screen-space level limit;
// images agree with the direct path to round-off and do not depend on the
// thread count; the cache's bytes follow its cell size, not the grid.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "amr/amr_test_util.h"
#include "render_test_util.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/wavelet_sampler.h"
#include "wavamr/wavelet/basis.h"

using namespace wavamr;

namespace {

struct Case {
    std::array<int, 3> n;
    std::array<bool, 3> periodic;
    int order;
};

WaveletField encodeCase(const Case& c, double eps) {
    const Volume v = test::sampleVolume(c.n, [&](double x, double y, double z) {
        const double px = 2 * M_PI * x / c.n[0], pz = 2 * M_PI * z / c.n[2];
        return std::sin(px) * std::cos(pz) + test::blobs(x, y, z, c.n[0] - 1.0);
    });
    EncodeOptions eo;
    eo.eps = eps;
    eo.order = c.order;
    eo.periodic = c.periodic;
    return encode(v, eo);
}

const std::vector<Case>& cases() {
    static const std::vector<Case> c = {{{33, 17, 25}, {false, false, false}, 4},
                                        {{37, 29, 31}, {false, false, false}, 2},
                                        {{32, 20, 16}, {true, false, true}, 4},
                                        {{40, 24, 32}, {true, false, false}, 6},
                                        {{32, 30, 32}, {true, false, true}, 6}};
    return c;
}

}  // namespace

TEST(WaveletCache, CachedValuesEqualTheDirectSummation) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        ASSERT_GT(f.detailCount(), 50);
        const int J = f.grid.maxLevel();
        for (int L = 0; L <= J; ++L) {
            WaveletSamplerOptions o;
            o.coarseLevel = L;
            const WaveletSampler s(f, o);
            ASSERT_TRUE(s.usesCellCache());
            for (int a = 0; a < 3; ++a)
                EXPECT_EQ(s.cacheCellSize()[std::size_t(a)], std::min(f.grid.stride(a, L), WaveletSampler::kCacheCell));
            std::mt19937 rng(11 + L);
            double worst = 0, scale = 0;
            auto check = [&](double x, double y, double z, int jmax) {
                const double want = s.value(x, y, z, nullptr, jmax);
                scale = std::max(scale, std::abs(want));
                worst = std::max(worst, std::abs(s.cachedValue(x, y, z, jmax) - want));
            };
            for (int t = 0; t < 400; ++t) {
                const double x = std::uniform_real_distribution<double>(0, c.n[0] - 1)(rng);
                const double y = std::uniform_real_distribution<double>(0, c.n[1] - 1)(rng);
                const double z = std::uniform_real_distribution<double>(0, c.n[2] - 1)(rng);
                check(x, y, z, J);
                check(x, y, z, L + (t % (J - L + 1)));  // the screen-space rule's limits
            }
            // Fine points, cell and block faces, the box's far faces.
            for (int z = 0; z < c.n[2]; z += 3)
                for (int x = 0; x < c.n[0]; x += 2) {
                    check(x, 0.5 * (c.n[1] - 1), z, J);
                    check(x, c.n[1] - 1, z + 0.25, J);
                    check(c.n[0] - 1, x * 0.5, z, J);
                }
            EXPECT_LT(worst, 1e-12 * std::max(1.0, scale)) << "order " << c.order << " L " << L;
        }
    }
}

// Images through the cache agree with the direct path to round-off, are the
// same bytes for 1 and 2 threads, and the work counters are deterministic.
TEST(WaveletCache, ImagesMatchTheDirectPathAndTheThreadCount) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 1e-3);
        for (double pixels : {0.0, 3.0}) {
            WaveletSamplerOptions o;
            o.coarseSize = 8;
            o.screenSpacePixels = pixels;
            WaveletSamplerOptions direct = o;
            direct.cellCache = false;
            const WaveletSampler cached(f, o), plain(f, direct);
            ASSERT_FALSE(plain.usesCellCache());
            ViewOptions view;
            view.width = 48;
            view.height = 40;
            view.azimuth = 25;
            view.elevation = 15;
            const Camera cam = cameraForBounds(cached.bounds(), view);
            const TransferFunction tf =
                presetTransferFunction("viridis", f.inputMin, f.inputMax, 6.0 / cached.bounds().largestSide());
            RenderStats s2, s1, sp;
            const RadianceImage two = renderImage(cached, cam, tf, {}, &s2);
            const RadianceImage ref = renderImage(plain, cam, tf, {}, &sp);
            RadianceImage one;
            {
                tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
                one = renderImage(cached, cam, tf, {}, &s1);
            }
            EXPECT_EQ(one.rgba, two.rgba) << c.order << " pixels " << pixels;
            EXPECT_EQ(s1.samples, s2.samples);
            EXPECT_EQ(s1.termsSummed, s2.termsSummed);
            EXPECT_EQ(s1.termsSkipped, s2.termsSkipped);
            EXPECT_EQ(s2.samples, sp.samples);  // same sample positions
            EXPECT_EQ(s2.termsSkipped, sp.termsSkipped);
            double worst = 0;
            for (std::size_t i = 0; i < ref.rgba.size(); ++i) worst = std::max(worst, std::abs(ref.rgba[i] - two.rgba[i]));
            EXPECT_LT(worst, 1e-9) << c.order << " pixels " << pixels;
        }
    }
}

// A 2049^3 grid with a few hundred details: the cache is sized by its cells
// (the same bytes as on a 129^3 grid), and its values near and away from the
// refined spot are the direct sum's.
TEST(WaveletCache, LargeSparseGridCacheFollowsTheCellNotTheGrid) {
    std::int64_t small = 0;
    for (int n : {129, 2049}) {
        const GridHierarchy g({n, n, n}, {false, false, false}, 4);
        const std::array<int, 3> spot{n / 3, n / 2, n * 3 / 4};
        WaveletField f = amrtest::sparseField(g, amrtest::spotPoints(g, spot), 0.25);
        std::mt19937 rng(3);
        for (double& v : f.coarse) v = std::uniform_real_distribution<double>(-1, 1)(rng);
        WaveletSamplerOptions o;
        o.coarseSize = 16;
        const WaveletSampler s(f, o);
        ASSERT_TRUE(s.usesCellCache());
        EXPECT_LT(s.detailCount(), 1000);
        const std::int64_t bytes = s.cellCacheWorkBytesPerThread();
        EXPECT_LT(bytes, 8 << 20);
        if (n == 129) small = bytes;
        else EXPECT_EQ(bytes, small);
        double worst = 0, scale = 0;
        for (int t = 0; t < 3000; ++t) {
            double u[3];
            for (int a = 0; a < 3; ++a) {
                std::uniform_real_distribution<double> any(0.0, n - 1.0), near(spot[std::size_t(a)] - 20.0, spot[std::size_t(a)] + 20.0);
                u[a] = t % 2 ? any(rng) : near(rng);
            }
            const double want = s.value(u[0], u[1], u[2]);
            scale = std::max(scale, std::abs(want));
            worst = std::max(worst, std::abs(s.cachedValue(u[0], u[1], u[2], g.maxLevel()) - want));
        }
        EXPECT_LT(worst, 1e-12 * std::max(1.0, scale)) << n;
    }
}

// Steps below the coarse level: a block without wavelets above L takes a
// level no coarser than that of any detail (levels 1..L) whose function is
// nonzero somewhere in the closed block (brute force over the details, from
// the exact 1-D functions), and exactly level L where a level-L detail does.
TEST(WaveletCache, CoarseStepLevelsAreNeverCoarserThanTheField) {
    for (const Case& c : cases()) {
        const WaveletField f = encodeCase(c, 3e-3);
        const GridHierarchy& g = f.grid;
        std::array<AxisBasis, 3> basis{AxisBasis(g, 0), AxisBasis(g, 1), AxisBasis(g, 2)};
        // Per detail (levels >= 1) and axis: the fine indices where its 1-D factor is nonzero.
        struct Support {
            int level, lo[3], hi[3];
        };
        std::vector<Support> sup;
        for (int j = 1; j <= g.maxLevel(); ++j)
            for (std::int64_t t = f.groupOffset[std::size_t(j * 8 + 1)]; t < f.groupOffset[std::size_t(j * 8 + 8)]; ++t) {
                int x[3];
                g.unlinear(std::int64_t(f.index[std::size_t(t)]), x[0], x[1], x[2]);
                Support sp{j, {INT32_MAX, INT32_MAX, INT32_MAX}, {-1, -1, -1}};
                for (int a = 0; a < 3; ++a)
                    for (int i = 0; i < c.n[a]; ++i)
                        if (basis[std::size_t(a)].sample(g.axisLevel(a, j), x[a] / g.stride(a, j), i) != 0.0) {
                            sp.lo[a] = std::min(sp.lo[a], i);
                            sp.hi[a] = i;
                        }
                sup.push_back(sp);
            }
        for (int L = 1; L <= g.maxLevel(); ++L) {
            WaveletSamplerOptions o;
            o.coarseLevel = L;
            const WaveletSampler s(f, o);
            const auto nb = s.blockDims();
            int below = 0;
            for (std::int64_t b = 0; b < s.blockCount(); ++b) {
                if (s.block(b).finestLevel > L) {
                    EXPECT_EQ(s.blockStepLevel(b), s.block(b).finestLevel);
                    continue;
                }
                const int bi[3] = {int(b % nb[0]), int((b / nb[0]) % nb[1]), int(b / (std::int64_t(nb[0]) * nb[1]))};
                int want = 0;
                for (const Support& sp : sup) {
                    if (sp.level > L) continue;
                    bool meets = true;
                    for (int a = 0; a < 3; ++a) {
                        const int B = g.stride(a, L), lo = bi[a] * B, hi = std::min((bi[a] + 1) * B, c.n[a] - 1);
                        meets &= sp.lo[a] <= hi && sp.hi[a] >= lo;
                    }
                    if (meets) want = std::max(want, sp.level);
                }
                EXPECT_GE(s.blockStepLevel(b), want) << "order " << c.order << " L " << L << " block " << b;
                EXPECT_LE(s.blockStepLevel(b), L);
                below += s.blockStepLevel(b) < L;
            }
            if (L == g.maxLevel()) {
                EXPECT_GT(below, 0) << "order " << c.order;
            }
        }
    }
}
