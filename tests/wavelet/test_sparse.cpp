// Sparse closure and sparse inverse (wavelet/sparse.h) against the dense code:
// closeKeepMask for the closure, toDense + inverseTransform for the values.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <unordered_map>

#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/sparse.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;

namespace {

struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int maxLevels = -1;
};

// Bounded, periodic, padded, mixed, anisotropic (axes with different level
// counts), 2-D and 1-D grids.
std::vector<Case> cases() {
    return {
        {{33, 33, 33}, {false, false, false}},
        {{32, 32, 32}, {true, true, true}},
        {{37, 29, 31}, {false, false, false}},
        {{37, 32, 31}, {false, true, false}},
        {{65, 17, 9}, {false, false, false}},
        {{64, 40, 1}, {true, false, false}},
        {{45, 1, 1}, {false, false, false}},
        {{40, 24, 20}, {true, true, false}, 2},
    };
}

std::vector<std::uint64_t> maskPoints(const std::vector<std::uint8_t>& mask) {
    std::vector<std::uint64_t> p;
    for (std::size_t t = 0; t < mask.size(); ++t)
        if (mask[t]) p.push_back(t);
    return p;
}

// Points of level >= 1 marked by a mask.
std::vector<std::uint64_t> detailPoints(const GridHierarchy& g, const std::vector<std::uint8_t>& mask) {
    std::vector<std::uint64_t> p;
    for (std::size_t t = 0; t < mask.size(); ++t) {
        if (!mask[t]) continue;
        int x, y, z;
        g.unlinear(std::int64_t(t), x, y, z);
        if (g.pointLevel(x, y, z) > 0) p.push_back(t);
    }
    return p;
}

}  // namespace

TEST(SparseClosure, EqualsCloseKeepMaskOnRandomMasks) {
    std::mt19937_64 rng(7);
    for (int order : {2, 4, 6})
        for (const Case& c : cases()) {
            const GridHierarchy g(c.dims, c.periodic, order, c.maxLevels);
            for (double density : {0.0005, 0.01, 0.2}) {
                std::bernoulli_distribution keep(density);
                std::vector<std::uint8_t> mask(std::size_t(g.paddedCount()));
                for (auto& m : mask) m = keep(rng);
                // Input in random order with duplicates.
                std::vector<std::uint64_t> in = maskPoints(mask);
                const std::size_t n = in.size();
                for (std::size_t t = 0; t < n / 3; ++t) in.push_back(in[t]);
                std::shuffle(in.begin(), in.end(), rng);
                std::vector<std::uint8_t> closed = mask;
                closeKeepMask(g, closed);
                const std::vector<std::uint64_t> got = closeUnderStencils(g, in);
                EXPECT_EQ(got, detailPoints(g, closed)) << "order " << order << " " << g.describe() << " density " << density;
            }
        }
}

TEST(SparseClosure, ClosedSetIsAFixedPointAndEmptyStaysEmpty) {
    const GridHierarchy g({37, 29, 31}, {false, false, false}, 4);
    EXPECT_TRUE(closeUnderStencils(g, {}).empty());
    // Level-0 points alone close to nothing.
    EXPECT_TRUE(closeUnderStencils(g, {0, std::uint64_t(g.linear(g.stride(0, 0), 0, 0))}).empty());
    const std::vector<std::uint64_t> once = closeUnderStencils(g, {std::uint64_t(g.linear(17, 9, 5)), std::uint64_t(g.linear(1, 1, 1))});
    EXPECT_FALSE(once.empty());
    EXPECT_EQ(closeUnderStencils(g, once), once);
}

TEST(SparseClosure, SortToFieldOrderMatchesFieldFromDense) {
    std::mt19937_64 rng(11);
    for (const Case& c : cases()) {
        const GridHierarchy g(c.dims, c.periodic, 4, c.maxLevels);
        std::bernoulli_distribution keep(0.05);
        std::vector<std::uint8_t> mask(std::size_t(g.paddedCount()));
        for (auto& m : mask) m = keep(rng);
        const WaveletField ref = fieldFromDense(g, std::vector<double>(mask.size(), 1.0), mask);
        std::vector<std::uint64_t> in = maskPoints(mask);
        in.push_back(in.front());
        std::shuffle(in.begin(), in.end(), rng);
        std::vector<std::int64_t> offsets;
        EXPECT_EQ(sortToFieldOrder(g, in, offsets), ref.index) << g.describe();
        EXPECT_EQ(offsets, ref.groupOffset);
    }
}

namespace {

// A field with random coarse values and random details on a random subset of
// points (closed under the stencils or not: decode treats missing details as 0).
WaveletField randomField(const GridHierarchy& g, double density, bool closed, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::bernoulli_distribution keep(density);
    std::vector<double> dense(std::size_t(g.paddedCount()));
    std::vector<std::uint8_t> mask(dense.size());
    for (std::size_t t = 0; t < dense.size(); ++t) {
        dense[t] = u(rng);
        mask[t] = keep(rng);
    }
    if (closed) closeKeepMask(g, mask);
    return fieldFromDense(g, dense, mask);
}

// The dense oracle: decode's inverse on the padded grid, before cropping.
std::vector<double> denseValues(const WaveletField& f) {
    std::vector<double> d = f.toDense();
    inverseTransform(f.grid, d);
    return d;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectBitIdentical(const WaveletField& f, const std::vector<double>& dense, const std::vector<std::uint64_t>& pts,
                        const SparseInverseOptions& opt, const std::string& what) {
    const std::vector<double> got = valuesAt(f, pts, opt);
    ASSERT_EQ(got.size(), pts.size());
    std::int64_t bad = 0;
    for (std::size_t t = 0; t < pts.size(); ++t)
        if (!sameBits(got[t], dense[pts[t]])) {
            if (++bad <= 3) ADD_FAILURE() << what << ": point " << pts[t] << " got " << got[t] << " want " << dense[pts[t]];
        }
    EXPECT_EQ(bad, 0) << what;
}

}  // namespace

TEST(SparseInverse, BitIdenticalToTheDenseInverseEverywhere) {
    std::mt19937_64 rng(3);
    for (int order : {2, 4, 6})
        for (const Case& c : cases()) {
            const GridHierarchy g(c.dims, c.periodic, order, c.maxLevels);
            for (bool closed : {false, true}) {
                const WaveletField f = randomField(g, 0.1, closed, rng);
                const std::vector<double> dense = denseValues(f);
                std::vector<std::uint64_t> all(dense.size());
                for (std::size_t t = 0; t < all.size(); ++t) all[t] = t;
                for (int log2 : {1, 3}) {
                    SparseInverseOptions opt;
                    opt.brickLog2 = log2;
                    expectBitIdentical(f, dense, all, opt, "all points, order " + std::to_string(order) + " " + g.describe());
                }
            }
        }
}

TEST(SparseInverse, BitIdenticalOnRandomSubsetsInAnyOrder) {
    std::mt19937_64 rng(5);
    for (int order : {2, 4, 6})
        for (const Case& c : cases()) {
            const GridHierarchy g(c.dims, c.periodic, order, c.maxLevels);
            const WaveletField f = randomField(g, 0.03, true, rng);
            const std::vector<double> dense = denseValues(f);
            for (double share : {0.001, 0.05, 0.5}) {
                std::bernoulli_distribution pick(share);
                std::vector<std::uint64_t> pts;
                for (std::size_t t = 0; t < dense.size(); ++t)
                    if (pick(rng)) pts.push_back(t);
                if (pts.empty()) pts.push_back(dense.size() - 1);
                const std::size_t n = pts.size();
                for (std::size_t t = 0; t < n / 4; ++t) pts.push_back(pts[t]);  // duplicates
                std::shuffle(pts.begin(), pts.end(), rng);
                for (int log2 : {2, 3, 4}) {
                    SparseInverseOptions opt;
                    opt.brickLog2 = log2;
                    expectBitIdentical(f, dense, pts, opt, "subset " + std::to_string(share) + ", order " + std::to_string(order) + " " + g.describe());
                }
            }
        }
}

TEST(SparseInverse, EmptyInputAndBadPoints) {
    const GridHierarchy g({17, 17, 17}, {false, false, false}, 4);
    std::mt19937_64 rng(1);
    const WaveletField f = randomField(g, 0.1, true, rng);
    EXPECT_TRUE(valuesAt(f, {}).empty());
    EXPECT_EQ(valuesAtWorkBytes(f, {}), 0);
    EXPECT_THROW(valuesAt(f, {std::uint64_t(g.paddedCount())}), InputError);
    SparseInverseOptions opt;
    opt.brickLog2 = 9;
    EXPECT_THROW(valuesAt(f, {0}, opt), InputError);
    int calls = 0;
    opt.brickLog2 = 3;
    opt.progress = [&](double) { return ++calls > 2; };
    EXPECT_THROW(valuesAt(f, {std::uint64_t(g.linear(1, 1, 1))}, opt), RuntimeError);
}

namespace {

// Independent oracle: a point's value at its own level by recursive tensor
// prediction from the coarser points' own values (memoised), summed x
// innermost, then y, then z, plus its detail.
struct RecursiveValue {
    const WaveletField& f;
    std::unordered_map<std::uint64_t, double> detail, memo;
    explicit RecursiveValue(const WaveletField& field) : f(field) {
        for (std::size_t t = 0; t < f.index.size(); ++t) detail[f.index[t]] = f.value[t];
    }
    double operator()(std::uint64_t lin) {
        const GridHierarchy& g = f.grid;
        int c[3];
        g.unlinear(std::int64_t(lin), c[0], c[1], c[2]);
        const int l = g.pointLevel(c[0], c[1], c[2]);
        if (l == 0)
            return f.coarse[std::size_t(c[0] / g.stride(0, 0) +
                                        std::int64_t(g.count(0, 0)) * (c[1] / g.stride(1, 0) + std::int64_t(g.count(1, 0)) * (c[2] / g.stride(2, 0))))];
        const auto m = memo.find(lin);
        if (m != memo.end()) return m->second;
        std::vector<int> at[3];
        std::vector<double> w[3];
        for (int a = 0; a < 3; ++a) {
            if (g.indexLevel(a, c[a]) != l) {
                at[a] = {c[a]};
                w[a] = {1.0};
                continue;
            }
            const int nc = g.count(a, l - 1);
            const Stencil st = predictionStencil(g.order(), nc, c[a] / g.stride(a, l) / 2, g.axis(a).periodic);
            for (int q = 0; q < st.size; ++q) {
                at[a].push_back((((st.start + q) % nc + nc) % nc) * g.stride(a, l - 1));
                w[a].push_back(st.weights[q]);
            }
        }
        double sz = 0.0;
        for (std::size_t qz = 0; qz < at[2].size(); ++qz) {
            double sy = 0.0;
            for (std::size_t qy = 0; qy < at[1].size(); ++qy) {
                double sx = 0.0;
                for (std::size_t qx = 0; qx < at[0].size(); ++qx)
                    sx += w[0][qx] * (*this)(std::uint64_t(g.linear(at[0][qx], at[1][qy], at[2][qz])));
                sy += w[1][qy] * sx;
            }
            sz += w[2][qz] * sy;
        }
        const auto d = detail.find(lin);
        const double v = sz + (d == detail.end() ? 0.0 : d->second);
        memo[lin] = v;
        return v;
    }
};

}  // namespace

// The oracle agrees with the dense inverse on a small grid (so that it can
// stand in for it where the dense grid cannot be built).
TEST(SparseInverse, RecursiveOracleMatchesTheDenseInverse) {
    std::mt19937_64 rng(9);
    for (int order : {2, 4, 6}) {
        const GridHierarchy g({37, 32, 31}, {false, true, false}, order);
        const WaveletField f = randomField(g, 0.05, true, rng);
        const std::vector<double> dense = denseValues(f);
        RecursiveValue oracle(f);
        for (int t = 0; t < 300; ++t) {
            const std::uint64_t p = rng() % dense.size();
            EXPECT_TRUE(sameBits(oracle(p), dense[p])) << p;
        }
    }
}

// 16385^3 (bounded) and 16384^3 (periodic) fields with a few hundred details
// near one spot: the sparse inverse needs memory for the points and their
// stencils only, and agrees with the recursive oracle bit for bit.
TEST(SparseInverse, HugeSparseFieldNeedsLittleMemory) {
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int order : {4, 6})
        for (bool periodic : {false, true}) {
            const int n = periodic ? 16384 : 16385;
            const GridHierarchy g({n, n, n}, {periodic, periodic, periodic}, order);
            ASSERT_GE(g.maxLevel(), 11);
            WaveletField f;
            f.grid = g;
            f.coarse.resize(std::size_t(g.levelCount(0)));
            for (double& v : f.coarse) v = u(rng);
            // A few details per level around one spot, then their closure.
            const int spot[3] = {n / 3, n / 2 + 17, 2 * n / 3};
            std::vector<std::uint64_t> seeds;
            for (int j = 1; j <= g.maxLevel(); ++j)
                for (int t = 0; t < 24; ++t) {
                    int c[3];
                    for (int a = 0; a < 3; ++a) {
                        const int s = g.stride(a, j);
                        c[a] = ((spot[a] / s + int(rng() % 7)) | 1) * s;
                        c[a] = std::min(c[a], g.axis(a).paddedSize - 1 - (periodic ? 0 : s));
                    }
                    if (g.pointLevel(c[0], c[1], c[2]) == j) seeds.push_back(std::uint64_t(g.linear(c[0], c[1], c[2])));
                }
            ASSERT_GE(seeds.size(), 200u);
            f.index = sortToFieldOrder(g, closeUnderStencils(g, seeds), f.groupOffset);
            f.value.resize(f.index.size());
            for (double& v : f.value) v = u(rng);
            f.validate();
            EXPECT_LT(f.detailCount(), 200000);
            // Points: the details, fine points around the spot, scattered points.
            std::vector<std::uint64_t> pts = f.index;
            for (int t = 0; t < 2000; ++t) {
                int c[3];
                for (int a = 0; a < 3; ++a) c[a] = spot[a] + int(rng() % 64) - 32;
                pts.push_back(std::uint64_t(g.linear(c[0], c[1], c[2])));
            }
            for (int t = 0; t < 16; ++t) pts.push_back(rng() % std::uint64_t(g.paddedCount()));
            pts.push_back(0);
            const std::int64_t work = valuesAtWorkBytes(f, pts);
            EXPECT_LT(work, std::int64_t(64) << 20) << "order " << order << " periodic " << periodic;
            const std::vector<double> got = valuesAt(f, pts);
            RecursiveValue oracle(f);
            for (std::size_t t = 0; t < pts.size(); t += 7) EXPECT_TRUE(sameBits(got[t], oracle(pts[t]))) << pts[t];
            for (std::size_t t = pts.size() - 17; t < pts.size(); ++t) EXPECT_TRUE(sameBits(got[t], oracle(pts[t]))) << pts[t];
        }
}

// rethreshold on the lists equals the dense procedure it replaced (keepMask
// on toDense, then fieldFromDense), on random fields, closed or not.
TEST(SparseRethreshold, EqualsTheDenseProcedure) {
    std::mt19937_64 rng(21);
    for (int order : {2, 4, 6})
        for (const Case& c : cases()) {
            const GridHierarchy g(c.dims, c.periodic, order, c.maxLevels);
            for (bool closed : {false, true}) {
                WaveletField f = randomField(g, 0.2, closed, rng);
                f.eps = 1e-3;
                f.normValue = 2.0;
                f.name = "v";
                for (double eps : {0.05, 0.3}) {
                    const WaveletField got = rethreshold(f, eps);
                    const std::vector<double> dense = f.toDense();
                    const WaveletField want = fieldFromDense(g, dense, keepMask(g, dense, eps * f.normValue));
                    EXPECT_EQ(got.index, want.index) << g.describe();
                    EXPECT_EQ(got.value, want.value);
                    EXPECT_EQ(got.groupOffset, want.groupOffset);
                    EXPECT_EQ(got.coarse, want.coarse);
                    EXPECT_EQ(got.eps, eps);
                    EXPECT_EQ(got.name, "v");
                    if (closed) {
                        EXPECT_LE(got.detailCount(), f.detailCount());  // (unclosed inputs gain zero details)
                    }
                }
            }
        }
}
