#include <gtest/gtest.h>

#include <random>

#include "render_test_util.h"
#include "wavamr/error.h"
#include "wavamr/render/wavelet_sampler.h"
#include "wavamr/wavelet/basis.h"
#include "wavamr/wavelet/evaluate.h"

using namespace wavamr;
using wavamr::test::trilinear;

namespace {

WaveletField encodeFunction(std::array<int, 3> n, int order, double eps, std::array<bool, 3> periodic = {false, false, false}) {
    const Volume v = test::sampleVolume(n, [&](double x, double y, double z) {
        // Periodic in x and z with periods n[0] and n[2] (for the periodic cases), sharp and smooth parts.
        const double px = 2 * M_PI * x / n[0], pz = 2 * M_PI * z / n[2];
        return std::sin(px) * std::cos(pz) + 2.0 * std::exp(-(std::pow(std::sin(px / 2) * 4, 2) + std::pow((y - n[1] * 0.4) / 3, 2) +
                                                         std::pow(std::sin(pz / 2 - 0.6) * 4, 2)));
    });
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.periodic = periodic;
    return encode(v, opt);
}

struct Case {
    std::array<int, 3> n;
    std::array<bool, 3> periodic;
    int order;
};

}  // namespace

// Exact mode: the block arrays with table lookups give the trilinear
// interpolant of the decoded field, for every coarse level, bounded and
// periodic axes, all three orders.
TEST(WaveletSampler, ExactModeEqualsTrilinearInterpolationOfTheDecodedField) {
    const Case cases[] = {{{33, 17, 25}, {false, false, false}, 4},
                          {{32, 20, 16}, {true, false, true}, 4},
                          {{29, 33, 21}, {false, false, false}, 2},
                          {{40, 24, 32}, {true, false, false}, 6}};
    for (const Case& c : cases) {
        const WaveletField f = encodeFunction(c.n, c.order, 1e-3, c.periodic);
        ASSERT_GT(f.detailCount(), 100);
        const std::vector<double> dec = decode(f);
        std::mt19937 rng(7);
        for (int L = 0; L <= f.grid.maxLevel(); ++L) {
            WaveletSamplerOptions o;
            o.coarseLevel = L;
            const WaveletSampler s(f, o);
            EXPECT_EQ(s.coarseLevel(), L);
            double worst = 0;
            for (int t = 0; t < 300; ++t) {
                const double x = std::uniform_real_distribution<double>(0, c.n[0] - 1)(rng);
                const double y = std::uniform_real_distribution<double>(0, c.n[1] - 1)(rng);
                const double z = std::uniform_real_distribution<double>(0, c.n[2] - 1)(rng);
                worst = std::max(worst, std::abs(s.value(x, y, z) - trilinear(dec, c.n, x, y, z)));
            }
            // Block faces and corners, where a missing overlapping wavelet would show.
            for (int bz = 0; bz <= s.blockDims()[2]; ++bz)
                for (int bx = 0; bx <= s.blockDims()[0]; ++bx) {
                    const double x = std::min<double>(bx * f.grid.stride(0, L), c.n[0] - 1);
                    const double z = std::min<double>(bz * f.grid.stride(2, L), c.n[2] - 1);
                    const double y = 0.37 * (c.n[1] - 1);
                    worst = std::max(worst, std::abs(s.value(x, y, z) - trilinear(dec, c.n, x, y, z)));
                }
            EXPECT_LT(worst, 1e-11) << "order " << c.order << " L " << L << " dims " << c.n[0] << "x" << c.n[1] << "x" << c.n[2];
        }
    }
}

// With cutoffs the result is no longer the decoded field; it must still match
// the foundation's FieldEvaluator (hash-map lookup over all nearby wavelets)
// with the same cutoffs: the per-block arrays hold every wavelet whose cut-off
// support overlaps the block.
TEST(WaveletSampler, CutoffsMatchTheReferenceEvaluator) {
    const Case cases[] = {{{33, 33, 33}, {false, false, false}, 4}, {{32, 24, 32}, {true, false, true}, 4}};
    const std::pair<double, double> cutoffs[] = {{1, 2}, {0.5, 1.5}, {2, 0}, {0, 1}, {3, 2.5}};
    for (const Case& c : cases) {
        const WaveletField f = encodeFunction(c.n, c.order, 1e-3, c.periodic);
        for (const auto& [sc, wc] : cutoffs)
            for (int L : {1, 2}) {
                WaveletSamplerOptions o;
                o.coarseLevel = L;
                o.scalingCutoff = sc;
                o.waveletCutoff = wc;
                const WaveletSampler s(f, o);
                EvaluateOptions eo;
                eo.coarseLevel = L;
                eo.scalingCutoff = sc;
                eo.waveletCutoff = wc;
                const FieldEvaluator ref(f, eo);
                std::mt19937 rng(11);
                double worst = 0;
                for (int t = 0; t < 300; ++t) {
                    const double x = std::uniform_real_distribution<double>(0, c.n[0] - 1)(rng);
                    const double y = std::uniform_real_distribution<double>(0, c.n[1] - 1)(rng);
                    const double z = std::uniform_real_distribution<double>(0, c.n[2] - 1)(rng);
                    worst = std::max(worst, std::abs(s.value(x, y, z) - ref.at(x, y, z)));
                }
                EXPECT_LT(worst, 1e-11) << "cutoffs " << sc << "/" << wc << " L " << L;
            }
    }
}

// Every block's array holds exactly the details whose support overlaps it,
// checked by brute force against the 1-D functions' nonzero extents.
TEST(WaveletSampler, BlockArraysHoldEveryOverlappingWaveletSortedByLevelAndFamily) {
    const std::array<int, 3> n{33, 25, 29};
    const WaveletField f = encodeFunction(n, 4, 3e-3);
    WaveletSamplerOptions o;
    o.coarseLevel = 2;
    const WaveletSampler s(f, o);
    const GridHierarchy& g = f.grid;
    std::array<AxisBasis, 3> basis{AxisBasis(g, 0), AxisBasis(g, 1), AxisBasis(g, 2)};
    const int L = s.coarseLevel();
    std::int64_t expectedNodes = 0;
    std::vector<std::int64_t> perBlock(std::size_t(s.blockCount()), 0);
    for (int j = L + 1; j <= g.maxLevel(); ++j)
        for (std::int64_t t = f.groupOffset[std::size_t(j * 8)]; t < f.groupOffset[std::size_t(j * 8 + 8)]; ++t) {
            int p[3];
            g.unlinear(std::int64_t(f.index[std::size_t(t)]), p[0], p[1], p[2]);
            int lo[3], hi[3];  // open support (lo, hi) in fine cells
            for (int a = 0; a < 3; ++a) {
                const int la = g.axisLevel(a, j), k = p[a] / g.stride(a, j);
                lo[a] = p[a];
                hi[a] = p[a];
                for (int i = 0; i < basis[a].fineSize(); ++i)
                    if (basis[a].sample(la, k, i) != 0.0) {
                        lo[a] = std::min(lo[a], i);
                        hi[a] = std::max(hi[a], i);
                    }
                lo[a] -= 1;
                hi[a] += 1;
            }
            for (std::int64_t b = 0; b < s.blockCount(); ++b) {
                const int bi[3] = {int(b % s.blockDims()[0]), int((b / s.blockDims()[0]) % s.blockDims()[1]),
                                   int(b / (std::int64_t(s.blockDims()[0]) * s.blockDims()[1]))};
                bool overlaps = true;
                for (int a = 0; a < 3; ++a) {
                    const int B = g.stride(a, L);
                    if (!(lo[a] < (bi[a] + 1) * B && hi[a] > bi[a] * B)) overlaps = false;
                }
                if (!overlaps) continue;
                ++perBlock[std::size_t(b)];
                ++expectedNodes;
                // It is in the block's array of its level.
                std::int64_t first, last;
                s.levelRange(b, j, first, last);
                bool found = false;
                for (std::int64_t q = first; q < last && !found; ++q) {
                    const WaveletNode& w = s.nodes()[std::size_t(q)];
                    found = w.level == j && w.k[0] * g.stride(0, j) == p[0] && w.k[1] * g.stride(1, j) == p[1] &&
                            w.k[2] * g.stride(2, j) == p[2] && w.coefficient == f.value[std::size_t(t)] &&
                            w.family == g.family(p[0], p[1], p[2]);
                }
                EXPECT_TRUE(found) << "detail " << t << " missing from block " << b;
            }
        }
    // Nothing more than those.
    std::int64_t listed = 0;
    for (std::int64_t b = 0; b < s.blockCount(); ++b) {
        std::int64_t first, last, total = 0;
        int prevLevel = 0, prevFamily = 0;
        std::uint64_t prevIndex = 0;
        for (int j = L + 1; j <= g.maxLevel(); ++j) {
            s.levelRange(b, j, first, last);
            total += last - first;
            for (std::int64_t q = first; q < last; ++q) {
                const WaveletNode& w = s.nodes()[std::size_t(q)];
                const std::uint64_t idx = std::uint64_t(g.linear(w.k[0] * g.stride(0, j), w.k[1] * g.stride(1, j), w.k[2] * g.stride(2, j)));
                const bool ordered = w.level > prevLevel || (w.level == prevLevel && (w.family > prevFamily ||
                                                                                        (w.family == prevFamily && idx > prevIndex)));
                EXPECT_TRUE(ordered) << "block " << b;
                prevLevel = w.level;
                prevFamily = w.family;
                prevIndex = idx;
            }
        }
        EXPECT_EQ(total, perBlock[std::size_t(b)]);
        listed += total;
    }
    EXPECT_EQ(listed, expectedNodes);
    EXPECT_EQ(s.nodeCount(), listed);
}

TEST(WaveletSampler, CoarseLevelIsTheGridClosestToTheRequestedSize) {
    GridHierarchy g({257, 257, 129}, {false, false, false}, 4);
    const int L = chooseCoarseLevel(g, 64);
    EXPECT_EQ(g.count(0, L), 65);
    GridHierarchy h({256, 256, 256}, {true, true, true}, 4);
    EXPECT_EQ(h.count(0, chooseCoarseLevel(h, 64)), 64);
    EXPECT_EQ(h.count(0, chooseCoarseLevel(h, 16)), 16);
}

TEST(WaveletSampler, RejectsFieldsThatAreNotThreeDimensional) {
    const std::vector<double> v(32 * 32, 1.0);
    EncodeOptions opt;
    const WaveletField f = encode(v.data(), {32, 32, 1}, opt);
    EXPECT_THROW(WaveletSampler s(f), InputError);
}

// The partial inverse (compact, level by level) equals the dense inverse
// transform restricted to the level grid, on bounded and periodic axes.
TEST(WaveletSampler, PartialInverseEqualsTheDenseInverseOnTheLevelGrid) {
    const Case cases[] = {{{33, 17, 25}, {false, false, false}, 4}, {{32, 20, 16}, {true, false, true}, 6}};
    for (const Case& c : cases) {
        const WaveletField f = encodeFunction(c.n, c.order, 1e-3, c.periodic);
        for (int L = 0; L <= f.grid.maxLevel(); ++L) {
            const std::vector<double> p = partialInverse(f, L);
            std::array<int, 3> shape{};
            const std::vector<double> d = decode(f, L, &shape);
            const int n0 = f.grid.count(0, L), n1 = f.grid.count(1, L);
            double worst = 0;
            for (int k = 0; k < shape[2]; ++k)
                for (int j = 0; j < shape[1]; ++j)
                    for (int i = 0; i < shape[0]; ++i)
                        worst = std::max(worst, std::abs(p[std::size_t(i + n0 * (j + std::size_t(n1) * k))] -
                                                         d[std::size_t(i + shape[0] * (j + std::size_t(shape[1]) * k))]));
            EXPECT_EQ(worst, 0.0) << "L " << L;
        }
    }
}
