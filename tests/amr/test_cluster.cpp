#include <gtest/gtest.h>

#include <random>
#include <set>

#include "wavamr/amr/cluster.h"

using namespace wavamr;
using P = std::array<int, 3>;

namespace {
void expectCoverWithoutOverlap(const std::vector<P>& tags, const std::vector<IndexBox>& boxes) {
    for (const P& t : tags) {
        int n = 0;
        for (const IndexBox& b : boxes) n += b.contains(t);
        EXPECT_EQ(n, 1) << t[0] << "," << t[1] << "," << t[2];
    }
    for (std::size_t i = 0; i < boxes.size(); ++i)
        for (std::size_t j = i + 1; j < boxes.size(); ++j) {
            bool overlap = true;
            for (std::size_t a = 0; a < 3; ++a)
                overlap &= boxes[i].lo[a] <= boxes[j].hi[a] && boxes[j].lo[a] <= boxes[i].hi[a];
            EXPECT_FALSE(overlap) << "boxes " << i << " and " << j;
        }
}
}  // namespace

TEST(Cluster, TwoSeparateBlobsGiveTwoExactBoxes) {
    std::vector<P> tags;
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                tags.push_back({x, y, z});
                tags.push_back({x + 10, y + 3, z + 1});
            }
    const auto boxes = clusterBoxes(tags);
    ASSERT_EQ(boxes.size(), 2u);
    EXPECT_EQ(coveringEfficiency(boxes, std::int64_t(tags.size())), 1.0);
    expectCoverWithoutOverlap(tags, boxes);
}

TEST(Cluster, LShapeIsSplitAtItsInflection) {
    std::vector<P> tags;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            if (x < 4 || y < 4) tags.push_back({x, y, 0});
    ClusterOptions o;
    o.efficiency = 0.9;
    const auto boxes = clusterBoxes(tags, o);
    expectCoverWithoutOverlap(tags, boxes);
    EXPECT_GE(coveringEfficiency(boxes, std::int64_t(tags.size())), 0.9);
    EXPECT_LE(boxes.size(), 3u);
}

TEST(Cluster, RandomTagsAreCoveredAndEfficiencyRisesWithTheOption) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> u(0, 40);
    std::vector<P> tags;
    for (int n = 0; n < 600; ++n) {
        const int cx = u(rng), cy = u(rng), cz = u(rng) / 4;
        tags.push_back({cx, cy, cz});
    }
    double lastEff = 0;
    std::size_t lastCount = 0;
    for (double e : {0.3, 0.6, 0.9}) {
        ClusterOptions o;
        o.efficiency = e;
        o.minSize = 1;
        const auto boxes = clusterBoxes(tags, o);
        expectCoverWithoutOverlap(tags, boxes);
        std::set<P> unique(tags.begin(), tags.end());
        const double eff = coveringEfficiency(boxes, std::int64_t(unique.size()));
        EXPECT_GE(eff, lastEff);
        EXPECT_GE(boxes.size(), lastCount);
        lastEff = eff;
        lastCount = boxes.size();
    }
    EXPECT_GE(lastEff, 0.9);
}

TEST(Cluster, MaxSizeCutsLargeBoxes) {
    std::vector<P> tags;
    for (int x = 0; x < 64; ++x) tags.push_back({x, 0, 0});
    ClusterOptions o;
    o.maxSize = 16;
    const auto boxes = clusterBoxes(tags, o);
    EXPECT_EQ(boxes.size(), 4u);
    for (const IndexBox& b : boxes) EXPECT_LE(b.hi[0] - b.lo[0] + 1, 16);
    expectCoverWithoutOverlap(tags, boxes);
}
