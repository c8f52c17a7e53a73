// The sparse node set (nodes.h, key_index.h): agreement with an independent
// set of leaf corners on random trees, lookups of non-nodes, memory that
// follows the node count at 16385^3.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <random>
#include <set>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include "amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/key_index.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"

using namespace wavamr;
using namespace amrtest;

namespace {

/// Held bytes allowed per node: KeyIndex holds 8 per key and 36 per occupied
/// block of 64 keys (24 per slot, 2/3 full), at worst one key per block.
constexpr std::int64_t kBytesPerNode = 44;

/// Node extents written from nodes.h's definition.
std::array<int, 3> nodeDims(const GridHierarchy& g) {
    std::array<int, 3> d{};
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        d[std::size_t(a)] = ax.size <= 1 ? 1 : ax.periodic ? ax.paddedSize + 1 : ax.size;
    }
    return d;
}

/// The corners of the leaves after cropping, from the definition in nodes.h
/// (not croppedLeafBox): coordinates per axis {lo, lo + extent}, a leaf with
/// lo >= size-1 on a bounded axis dropped, hi clipped to size-1.
struct CornerOracle {
    std::set<std::array<int, 3>> points;
    explicit CornerOracle(const AmrTree& t) {
        const GridHierarchy& g = t.grid;
        for (std::int64_t i = 0; i < t.leafCount(); ++i) {
            const int l = t.leafLevel(i);
            const std::array<int, 3> lo = t.leafLower(i);
            std::array<std::array<int, 2>, 3> c{};
            bool dropped = false;
            for (int a = 0; a < 3; ++a) {
                const AxisLayout& ax = g.axis(a);
                int hi = ax.size <= 1 ? lo[a] : lo[a] + g.stride(a, l);
                if (ax.size > 1 && !ax.periodic) {
                    if (lo[a] >= ax.size - 1) dropped = true;
                    hi = std::min(hi, ax.size - 1);
                }
                c[std::size_t(a)] = {lo[a], hi};
            }
            if (dropped) continue;
            for (int m = 0; m < 8; ++m) points.insert({c[0][m & 1], c[1][(m >> 1) & 1], c[2][(m >> 2) & 1]});
        }
    }
    std::uint64_t key(const std::array<int, 3>& d, const std::array<int, 3>& p) const {
        return std::uint64_t(p[0]) + std::uint64_t(d[0]) * (std::uint64_t(p[1]) + std::uint64_t(d[1]) * std::uint64_t(p[2]));
    }
    /// Distinct grid points: periodic upper planes wrapped onto plane 0.
    std::int64_t distinct(const GridHierarchy& g) const {
        std::set<std::array<int, 3>> w;
        for (std::array<int, 3> p : points) {
            for (int a = 0; a < 3; ++a)
                if (g.axis(a).periodic && g.axis(a).size > 1 && p[std::size_t(a)] == g.axis(a).paddedSize) p[std::size_t(a)] = 0;
            w.insert(p);
        }
        return std::int64_t(w.size());
    }
};

/// Checks @p nodes against the oracle: keys, ranks, coordinates, distinct
/// count, misses (every non-node of a small index space, keys far out of
/// range) and the memory bound.
void expectMatches(const AmrTree& t, const AmrNodes& nodes, bool allKeys) {
    const GridHierarchy& g = t.grid;
    const CornerOracle oracle(t);
    const std::array<int, 3> d = nodeDims(g);
    ASSERT_EQ(nodes.dims(), d) << g.describe();
    std::vector<std::uint64_t> keys;
    for (const auto& p : oracle.points) keys.push_back(oracle.key(d, p));
    std::sort(keys.begin(), keys.end());
    ASSERT_EQ(nodes.keys(), keys) << g.describe();
    ASSERT_EQ(nodes.count(), std::int64_t(keys.size()));
    for (std::int64_t n = 0; n < nodes.count(); ++n) {
        const std::uint64_t k = keys[std::size_t(n)];
        ASSERT_EQ(nodes.find(k), n);
        ASSERT_EQ(nodes.indexOf(k), n);
        const std::array<int, 3> c = nodes.coord(n);
        ASSERT_EQ(nodes.key(c[0], c[1], c[2]), k);
    }
    EXPECT_EQ(nodes.distinctCount(), oracle.distinct(g)) << g.describe();
    const std::uint64_t total = std::uint64_t(d[0]) * std::uint64_t(d[1]) * std::uint64_t(d[2]);
    const std::set<std::uint64_t> present(keys.begin(), keys.end());
    if (allKeys) {
        for (std::uint64_t k = 0; k < total; ++k) {
            if (!present.count(k)) {
                ASSERT_EQ(nodes.find(k), -1) << k;
            }
        }
    } else {
        std::mt19937_64 rng(7);
        for (int i = 0; i < 200000; ++i) {
            const std::uint64_t k = rng() % total;
            ASSERT_EQ(nodes.find(k), present.count(k) ? std::int64_t(std::lower_bound(keys.begin(), keys.end(), k) - keys.begin()) : -1);
        }
    }
    std::mt19937_64 rng(11);
    for (std::uint64_t k : {total, total + 1, total * 2, std::uint64_t(1) << 40, std::uint64_t(1) << 63,
                            std::numeric_limits<std::uint64_t>::max(), std::numeric_limits<std::uint64_t>::max() - 1})
        EXPECT_EQ(nodes.find(k), -1) << k;
    for (int i = 0; i < 10000; ++i) {
        const std::uint64_t k = total + (rng() >> 1);
        ASSERT_EQ(nodes.find(k), -1) << k;
    }
    EXPECT_LE(nodes.bytes(), kBytesPerNode * nodes.count() + 64) << g.describe();
}

struct Case {
    std::array<int, 3> dims;
    std::array<bool, 3> periodic;
    int order;
};

}  // namespace

TEST(KeyIndex, RanksAndMisses) {
    std::mt19937_64 rng(3);
    for (std::int64_t n : {0, 1, 2, 3, 17, 1000, 100000}) {
        std::set<std::uint64_t> s;
        while (std::int64_t(s.size()) < n) s.insert(rng() >> (rng() % 60));  // all magnitudes, clustered and spread
        const std::vector<std::uint64_t> keys(s.begin(), s.end());
        const KeyIndex idx(keys);
        ASSERT_EQ(idx.size(), n);
        ASSERT_EQ(idx.keys(), keys);
        for (std::int64_t r = 0; r < n; ++r) ASSERT_EQ(idx.find(keys[std::size_t(r)]), r);
        for (int i = 0; i < 20000; ++i) {
            const std::uint64_t k = i % 2 ? rng() : rng() >> (rng() % 60);
            ASSERT_EQ(idx.find(k), s.count(k) ? std::int64_t(std::distance(s.begin(), s.find(k))) : -1);
        }
        EXPECT_EQ(idx.bytes(), KeyIndex::bytesFor(n, idx.blockCount()));
        EXPECT_LE(idx.bytes(), kBytesPerNode * n + 64);
    }
}

TEST(KeyIndex, CollectKeysSortsAndDeduplicates) {
    // Two emitters: scrambled keys (sorted), and a few ascending runs with
    // repeats across them (merged). The result is the sorted distinct set,
    // whatever the chunking and the thread count.
    const std::int64_t n = 50000;
    auto scrambled = [](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
        for (std::int64_t i = b; i < e; ++i) {
            out.push_back(std::uint64_t(i * 7919 % 100003 + 1));
            out.push_back(std::uint64_t(i * 7919 % 100003));
        }
    };
    auto runs = [](std::int64_t b, std::int64_t e, std::vector<std::uint64_t>& out) {
        for (std::uint64_t m : {2, 3, 5, 7, 1000})
            for (std::int64_t i = b; i < e; ++i) out.push_back(std::uint64_t(i) * m);
    };
    for (int which = 0; which < 2; ++which) {
        std::vector<std::uint64_t> all;
        if (which == 0) scrambled(0, n, all);
        else runs(0, n, all);
        const std::set<std::uint64_t> want(all.begin(), all.end());
        const std::vector<std::uint64_t> expect(want.begin(), want.end());
        for (int threads : {1, 2})
            for (std::int64_t chunk : {1, 3, 1000, 1 << 14, 1 << 20}) {
                tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
                const auto got = which == 0 ? collectKeys(n, scrambled, chunk) : collectKeys(n, runs, chunk);
                ASSERT_EQ(got, expect) << which << " " << chunk;
            }
    }
}

// The node set equals the set of cropped leaf corners on random trees: 1-D,
// 2-D, 3-D, bounded, periodic, padded, orders 2/4/6.
TEST(NodesSparse, AgreeWithSetOfCornersOnRandomTrees) {
    const std::vector<Case> cases = {
        {{33, 33, 33}, {false, false, false}, 4}, {{37, 29, 31}, {false, false, false}, 4},
        {{37, 29, 31}, {false, false, false}, 2}, {{30, 27, 20}, {false, false, false}, 6},
        {{32, 24, 17}, {true, false, false}, 4},  {{32, 32, 16}, {true, true, true}, 2},
        {{24, 36, 1}, {true, false, false}, 4},   {{45, 38, 1}, {false, false, false}, 4},
        {{24, 1, 20}, {false, false, true}, 2},   {{50, 1, 1}, {false, false, false}, 6},
        {{64, 1, 1}, {true, false, false}, 6},    {{1, 1, 1}, {false, false, false}, 4},
    };
    unsigned seed = 1;
    for (const Case& c : cases)
        for (double prob : {0.0, 0.01, 0.2}) {
            const GridHierarchy g(c.dims, c.periodic, c.order);
            const AmrTree t = completeByBisection(randomField(g, prob, seed++));
            const AmrNodes nodes = amrNodes(t);
            expectMatches(t, nodes, true);
            if (HasFatalFailure()) return;
        }
}

// Same keys and distinct count at 1 and 2 threads.
TEST(NodesSparse, DeterministicAcrossThreadCounts) {
    const GridHierarchy g({57, 41, 33}, {true, false, false}, 4);
    const AmrTree t = completeByBisection(randomField(g, 0.05, 99));
    AmrNodes one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = amrNodes(t);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = amrNodes(t);
    }
    EXPECT_EQ(one.keys(), two.keys());
    EXPECT_EQ(one.distinctCount(), two.distinctCount());
    EXPECT_EQ(one.bytes(), two.bytes());
}

// 16385^3 effective (and padded, periodic variants): a few hundred details
// around one spot down to the finest level. The node set, the six-tetra mesh
// and the voxel mesh hold O(leaves) bytes; nothing follows the 4.4e12 fine points.
TEST(NodesSparse, HugeGridMemoryFollowsNodes) {
    const std::vector<Case> cases = {
        {{16385, 16385, 16385}, {false, false, false}, 4},
        {{16000, 16100, 16385}, {false, false, false}, 4},  // padded: leaves past the input are cropped
        {{16384, 16384, 16384}, {true, true, true}, 2},
        {{16384, 16385, 17}, {true, false, false}, 6},      // anisotropic levels
    };
    for (const Case& c : cases) {
        const auto start = std::chrono::steady_clock::now();
        rusage before{};
        getrusage(RUSAGE_SELF, &before);
        const GridHierarchy g(c.dims, c.periodic, c.order);
        ASSERT_GT(g.paddedCount(), std::int64_t(1) << 32);
        const std::vector<std::array<int, 3>> spot = spotPoints(g, {g.axis(0).size / 3, g.axis(1).size / 2, g.axis(2).size * 3 / 4});
        const WaveletField f = sparseField(g, spot);
        const AmrTree t = completeByBisection(f);
        const AmrNodes nodes = amrNodes(t);
        expectMatches(t, nodes, false);
        EXPECT_GT(nodes.count(), 100);
        EXPECT_LT(nodes.count(), 100 * t.leafCount() + 100);
        const std::int64_t work = amrNodesWorkBytes(t);
        EXPECT_GE(work, nodes.bytes()) << g.describe();
        EXPECT_LE(work, 64 * nodes.count() + (std::int64_t(64) << 20)) << g.describe();
        for (LeafCells cells : {LeafCells::SixTetra, LeafCells::Box}) {
            MeshOptions mo;
            mo.cells = cells;
            const CellMesh m = buildCellMesh(t, nodes, std::vector<double>(std::size_t(nodes.count()), 1.0), f, mo);
            const std::int64_t perLeaf = cells == LeafCells::Box ? 1 : (g.dimension() == 3 ? 6 : 2);
            EXPECT_EQ(m.cellCount(), std::int64_t(croppedLeaves(t).size()) * perLeaf);
            EXPECT_EQ(std::int64_t(m.points.size()), 3 * nodes.count());
        }
        rusage after{};
        getrusage(RUSAGE_SELF, &after);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "KB, " << g.describe();  // ru_maxrss is in KB
        std::printf("%s: %lld leaves, %lld nodes, %lld bytes (%.1f per node), %.2f s\n", g.describe().c_str(),
                    (long long)t.leafCount(), (long long)nodes.count(), (long long)nodes.bytes(),
                    double(nodes.bytes()) / double(nodes.count()), seconds);
    }
}
