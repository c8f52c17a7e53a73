// The analytic samples against their formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "wavamr/error.h"
#include "wavamr/samples/samples.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using namespace wavamr::samples;

TEST(Analytic, RampIsLinearAndHasNoDetails) {
    const Volume v = ramp({9, 5, 17});
    const double h = 1.0 / 16;
    EXPECT_DOUBLE_EQ(v.spacing[0], h);
    for (int k = 0; k < 17; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 9; ++i) ASSERT_NEAR(v.at(i, j, k), i * h + 2 * j * h + 3 * k * h, 1e-15);
    EncodeOptions e;
    e.eps = 1e-6;
    const WaveletField f = encode(ramp({33, 33, 33}), e);
    EXPECT_EQ(f.detailCount(), 0);  // interpolating wavelets reproduce linear fields
}

TEST(Analytic, GaussianPeaksAtTheCentre) {
    const Volume v = gaussian({21, 21, 21}, 0.2);
    EXPECT_DOUBLE_EQ(v.at(10, 10, 10), 1.0);
    EXPECT_NEAR(v.at(20, 10, 10), std::exp(-0.25 / (2 * 0.04)), 1e-15);
    EXPECT_NEAR(v.at(0, 3, 7), v.at(20, 17, 13), 1e-15);  // symmetric about the centre
    EXPECT_THROW(gaussian({4, 4, 4}, 0), InputError);
}

TEST(Analytic, StepJumpsBetweenTwoSamples) {
    for (int nx : {16, 17}) {
        const Volume v = step({nx, 3, 2});
        const int last0 = (nx - 1) / 2;
        for (int i = 0; i < nx; ++i) EXPECT_EQ(v.at(i, 2, 1), i <= last0 ? 0.0 : 1.0) << nx << " " << i;
    }
}

TEST(Analytic, Catalogue) {
    std::vector<std::string> names;
    for (const auto& s : sampleCatalogue()) names.push_back(s.name);
    EXPECT_EQ(names, (std::vector<std::string>{"hydrogen", "convection", "gaussian", "ramp", "step"}));
}
