// The out-of-core encoder against the dense one (the oracle): the same field,
// bit for bit, over orders, boundary modes, padded and odd sizes, 2-D and 1-D,
// norms and eps; and the plane-by-plane check against decode().
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "test_util.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/stream_encode.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;

namespace {

/// Smooth background, a sharp bump near a corner (one-sided stencils), a
/// little noise, and exact zeros of both signs on the first plane (row in 1-D/2-D).
Volume testVolume(std::array<int, 3> n, unsigned seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> noise(-1e-3, 1e-3);
    Volume v;
    v.dims = n;
    v.values = sampleGrid(n, [&](double x, double y, double z) {
        const double X = x / n[0], Y = y / std::max(1, n[1]), Z = z / std::max(1, n[2]);
        const double r2 = (X - 0.85) * (X - 0.85) + (Y - 0.8) * (Y - 0.8) + (Z - 0.15) * (Z - 0.15);
        return std::exp(-r2 / 0.005) + 0.4 * std::cos(4 * X + 3 * Y - 2 * Z) - 0.2 + noise(rng);
    });
    const std::int64_t zeros = n[2] > 1 ? std::int64_t(n[0]) * n[1] : n[0] / 2;  // the first plane, or half a row
    for (std::int64_t t = 0; t < zeros; ++t) v.values[std::size_t(t)] = (t & 1) ? 0.0 : -0.0;
    v.origin = {1.5, -2, 0.25};
    v.spacing = {0.5, 0.25, 2};
    v.name = "rho";
    v.dtype = "float32";
    return v;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expectSameField(const WaveletField& want, const WaveletField& got, const std::string& what) {
    ASSERT_EQ(want.grid.describe(), got.grid.describe()) << what;
    EXPECT_EQ(want.groupOffset, got.groupOffset) << what;
    EXPECT_EQ(want.index, got.index) << what;
    EXPECT_TRUE(sameBits(want.value, got.value)) << what;
    EXPECT_TRUE(sameBits(want.coarse, got.coarse)) << what;
    EXPECT_EQ(std::memcmp(&want.normValue, &got.normValue, sizeof(double)), 0) << what;
    EXPECT_EQ(std::memcmp(&want.inputMin, &got.inputMin, sizeof(double)), 0) << what;
    EXPECT_EQ(std::memcmp(&want.inputMax, &got.inputMax, sizeof(double)), 0) << what;
    EXPECT_EQ(want.eps, got.eps) << what;
    EXPECT_EQ(want.norm, got.norm) << what;
    EXPECT_EQ(want.origin, got.origin) << what;
    EXPECT_EQ(want.spacing, got.spacing) << what;
    EXPECT_EQ(want.name, got.name) << what;
    EXPECT_EQ(want.sourceType, got.sourceType) << what;
}

/// Counts reads, to check the planes are streamed (each read a bounded number of times).
class CountingPlanes : public VolumePlanes {
public:
    using VolumePlanes::VolumePlanes;
    void readPlane(int z, double* out) override {
        ++reads;
        VolumePlanes::readPlane(z, out);
    }
    int reads = 0;
};

void checkCase(const Volume& v, const EncodeOptions& opt, const std::string& what) {
    const WaveletField want = encode(v, opt);
    CountingPlanes planes(v);
    const WaveletField got = encodeStream(planes, opt);
    expectSameField(want, got, what + " " + want.grid.describe());
    EXPECT_LE(planes.reads, 3 * v.dims[2] + 2 * opt.order + 2) << what;
    if (want.grid.maxLevel() > 0) {
        EXPECT_GT(got.detailCount(), 0) << what;
    }
    // The plane-by-plane check sums what the dense check sums, in its order.
    const std::vector<double> back = decode(want);
    double maxErr = 0, sumSq = 0;
    for (std::size_t t = 0; t < back.size(); ++t) {
        const double e = std::abs(back[t] - v.values[t]);
        maxErr = std::max(maxErr, e);
        sumSq += e * e;
    }
    VolumePlanes again(v);
    const StreamErrors se = streamErrors(got, again);
    EXPECT_EQ(se.count, v.count()) << what;
    EXPECT_EQ(std::memcmp(&se.maxError, &maxErr, sizeof(double)), 0) << what << " " << se.maxError << " vs " << maxErr;
    EXPECT_EQ(std::memcmp(&se.sumSquares, &sumSq, sizeof(double)), 0) << what << " " << se.sumSquares << " vs " << sumSq;
}

}  // namespace

TEST(StreamEncode, SameFieldAsTheDenseEncoderOverOrdersAndBoundaries) {
    const std::vector<std::array<int, 3>> sizes = {{37, 29, 31}, {65, 33, 17}, {24, 40, 48}, {19, 23, 70}};
    for (int order : {2, 4, 6})
        for (const auto& n : sizes)
            for (int per = 0; per < 3; ++per) {
                const Volume v = testVolume(n, unsigned(order * 10 + per));
                EncodeOptions opt;
                opt.order = order;
                opt.eps = 1e-3;
                // bounded; periodic everywhere; periodic in z and x only.
                opt.periodic = per == 0 ? std::array<bool, 3>{false, false, false}
                             : per == 1 ? std::array<bool, 3>{true, true, true}
                                        : std::array<bool, 3>{true, false, true};
                checkCase(v, opt, "order " + std::to_string(order) + " periodic mode " + std::to_string(per));
            }
}

TEST(StreamEncode, SameFieldIn2DAnd1DWithNormsEpsAndLevelCaps) {
    for (int order : {2, 4, 6}) {
        for (const std::array<int, 3> n : {std::array<int, 3>{45, 38, 1}, std::array<int, 3>{130, 1, 1}}) {
            EncodeOptions opt;
            opt.order = order;
            opt.eps = 1e-4;
            checkCase(testVolume(n), opt, "low-dim order " + std::to_string(order));
        }
        EncodeOptions opt;
        opt.order = order;
        opt.norm = NormKind::L2;
        opt.eps = 3e-2;
        opt.maxLevels = 2;
        checkCase(testVolume({41, 35, 27}), opt, "l2 capped order " + std::to_string(order));
        opt.maxLevels = 1;
        opt.eps = 1e-5;
        checkCase(testVolume({33, 17, 9}), opt, "one level order " + std::to_string(order));
    }
}

TEST(StreamEncode, NoLevelsKeepsTheInputAsCoarseValues) {
    // Periodic odd sizes cannot be coarsened: J = 0, the field is the input.
    const Volume v = testVolume({37, 29, 31});
    EncodeOptions opt;
    opt.periodic = {true, true, true};
    const WaveletField want = encode(v, opt);
    ASSERT_EQ(want.grid.maxLevel(), 0);
    VolumePlanes planes(v);
    expectSameField(want, encodeStream(planes, opt), "J = 0");
    VolumePlanes again(v);
    EXPECT_EQ(streamErrors(want, again).maxError, 0.0);
}

TEST(StreamEncode, RefusesWhatEncodeRefuses) {
    Volume v = testVolume({17, 17, 17});
    EncodeOptions opt;
    opt.eps = 0;
    VolumePlanes planes(v);
    EXPECT_THROW(encodeStream(planes, opt), InputError);
    v.values[1000] = std::nan("");
    opt.eps = 1e-2;
    VolumePlanes nan(v);
    try {
        encodeStream(nan, opt);
        FAIL() << "a NaN sample was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("NaN value at index 1000"), std::string::npos) << e.what();
    }
    int calls = 0;
    opt.progress = [&](double) { return ++calls > 3; };
    const Volume small = testVolume({17, 17, 17});  // VolumePlanes keeps a reference: the volume must outlive it
    VolumePlanes stop(small);
    EXPECT_THROW(encodeStream(stop, opt), RuntimeError);
}

TEST(StreamEncode, WorkBytesFollowTheLevelBelowTheFinest) {
    // 3-D, all axes refined: the level-(J-1) grid is ~P/8 points, 16 bytes each
    // at the coarse stage, plus a few planes: about 2 bytes a padded point,
    // against the dense encoder's ~27.
    const GridHierarchy g({1024, 1024, 1024}, {false, false, false}, 4);
    const double perPoint = double(encodeStreamWorkBytes(g)) / double(g.paddedCount());
    EXPECT_GT(perPoint, 1.9);
    EXPECT_LT(perPoint, 2.3);
    EXPECT_LT(encodeStreamWorkBytes(g), 4LL << 30);  // a 1024^3 float32 input is 4 GiB
    // Kept details add ~40 bytes each.
    EXPECT_EQ(encodeStreamWorkBytes(g, 1000000) - encodeStreamWorkBytes(g), 40000000);
    EXPECT_LE(streamErrorsWorkBytes(g), encodeStreamWorkBytes(g));
}
