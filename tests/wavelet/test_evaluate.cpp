#include <gtest/gtest.h>

#include <random>

#include "test_util.h"
#include "wavamr/wavelet/evaluate.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;

namespace {
double trilinear(const std::vector<double>& v, std::array<int, 3> n, double x, double y, double z) {
    auto clampi = [](int i, int m) { return std::max(0, std::min(i, m - 2)); };
    const double p[3] = {x, y, z};
    int i0[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        if (n[a] == 1) {
            i0[a] = 0;
            t[a] = 0;
            continue;
        }
        i0[a] = clampi(int(std::floor(p[a])), n[a]);
        t[a] = p[a] - i0[a];
    }
    double s = 0;
    for (int c = 0; c < 8; ++c) {
        int idx[3];
        double w = 1;
        bool ok = true;
        for (int a = 0; a < 3; ++a) {
            const int b = (c >> a) & 1;
            if (n[a] == 1 && b) ok = false;
            idx[a] = i0[a] + b;
            w *= b ? t[a] : 1 - t[a];
        }
        if (!ok) continue;
        s += w * v[std::size_t(idx[0] + n[0] * (idx[1] + std::int64_t(n[1]) * idx[2]))];
    }
    return s;
}
}  // namespace

// Eq. (1) by direct summation equals the trilinear interpolant of the decoded
// field, for every coarse level of the partial inverse.
TEST(Evaluate, DirectSummationEqualsTrilinearInterpolationOfTheDecodedField) {
    for (int order : {2, 4, 6}) {
        const std::array<int, 3> n{33, 17, 25};
        const std::vector<double> v = sampleGrid(n, [](double x, double y, double z) {
            return std::exp(-((x - 20) * (x - 20) + (y - 5) * (y - 5) + (z - 12) * (z - 12)) / 30.0);
        });
        EncodeOptions opt;
        opt.order = order;
        opt.eps = 1e-3;
        const WaveletField f = encode(v.data(), n, opt);
        const std::vector<double> dec = decode(f);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> ux(0, n[0] - 1), uy(0, n[1] - 1), uz(0, n[2] - 1);
        for (int L = 0; L <= f.grid.maxLevel(); ++L) {
            EvaluateOptions eo;
            eo.coarseLevel = L;
            FieldEvaluator ev(f, eo);
            for (int s = 0; s < 60; ++s) {
                const double x = ux(rng), y = uy(rng), z = uz(rng);
                EXPECT_NEAR(ev.at(x, y, z), trilinear(dec, n, x, y, z), 1e-12) << "order " << order << " L " << L;
            }
            // On grid points: exactly the decoded values.
            EXPECT_NEAR(ev.at(20, 5, 12), dec[std::size_t(20 + 33 * (5 + 17 * 12))], 1e-12);
        }
    }
}

TEST(Evaluate, PeriodicAndTwoDimensionalFieldsToo) {
    const std::array<int, 3> n{32, 24, 1};
    const std::vector<double> v = sampleGrid(n, [](double x, double y, double) {
        return std::sin(2 * M_PI * x / 32) + std::exp(-((x - 5) * (x - 5) + (y - 12) * (y - 12)) / 4.0);
    });
    EncodeOptions opt;
    opt.periodic = {true, false, false};
    opt.eps = 1e-4;
    const WaveletField f = encode(v.data(), n, opt);
    const std::vector<double> dec = decode(f);
    FieldEvaluator ev(f);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(0, 31), uy(0, 23);
    for (int s = 0; s < 100; ++s) {
        const double x = ux(rng), y = uy(rng);
        EXPECT_NEAR(ev.at(x, y, 0), trilinear(dec, n, x, y, 0), 1e-12);
    }
}

TEST(Evaluate, CutoffsSumFewerTermsWithABoundedError) {
    const std::array<int, 3> n{65, 65, 65};
    const std::vector<double> v = sampleGrid(n, [](double x, double y, double z) {
        return std::exp(-((x - 30) * (x - 30) + (y - 33) * (y - 33) + (z - 31) * (z - 31)) / 40.0);
    });
    EncodeOptions opt;
    opt.eps = 1e-3;
    const WaveletField f = encode(v.data(), n, opt);
    FieldEvaluator exact(f);
    EvaluateOptions eo;
    eo.scalingCutoff = 1;
    eo.waveletCutoff = 2;
    FieldEvaluator cut(f, eo);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(20, 44);
    std::int64_t te = 0, tc = 0;
    double err = 0;
    for (int s = 0; s < 200; ++s) {
        const double x = u(rng), y = u(rng), z = u(rng);
        std::int64_t a = 0, b = 0;
        const double ve = exact.at(x, y, z, &a), vc = cut.at(x, y, z, &b);
        te += a;
        tc += b;
        err = std::max(err, std::abs(ve - vc));
    }
    EXPECT_LT(tc, te / 2);
    EXPECT_LT(err, 0.1);  // the paper's cutoffs trade accuracy for speed
    EXPECT_GT(err, 0.0);
}
