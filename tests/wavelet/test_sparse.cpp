// Sparse closure and sparse inverse (wavelet/sparse.h) against the dense code:
// closeKeepMask for the closure, toDense + inverseTransform for the values.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <unordered_map>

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
