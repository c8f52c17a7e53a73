// Hydrogen orbitals against textbook closed forms, the normalisation of the
// sampled density, and the radial nodes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tbb/global_control.h>

#include "wavamr/error.h"
#include "wavamr/samples/samples.h"

using namespace wavamr;
using namespace wavamr::samples;

namespace {

constexpr double kPi = 3.14159265358979323846;

// psi_nlm for small n in closed form (atomic units), |psi|^2 of the complex
// orbital: independent of the recurrences in hydrogen.cpp.
double closedForm(int n, int l, int m, double x, double y, double z) {
    const double r = std::sqrt(x * x + y * y + z * z);
    const double c = r > 0 ? z / r : 1.0, s2 = 1.0 - c * c;
    double psi2 = 0;
    if (n == 1) psi2 = std::exp(-2 * r) / kPi;
    else if (n == 2 && l == 0) psi2 = std::pow((2 - r) * std::exp(-r / 2), 2) / (32 * kPi);
    else if (n == 2 && l == 1 && m == 0) psi2 = std::pow(r * std::exp(-r / 2) * c, 2) / (32 * kPi);
    else if (n == 2 && l == 1) psi2 = r * r * std::exp(-r) * s2 / (64 * kPi);
    else if (n == 3 && l == 0) psi2 = std::pow((27 - 18 * r + 2 * r * r) * std::exp(-r / 3), 2) / (81.0 * 81.0 * 3 * kPi);
    else if (n == 3 && l == 2 && m == 0) psi2 = std::pow(r * r * std::exp(-r / 3) * (3 * c * c - 1), 2) / (81.0 * 81.0 * 6 * kPi);
    else if (n == 3 && l == 2) psi2 = std::pow(r * r * std::exp(-r / 3), 2) * s2 * c * c / (81.0 * 81.0 * kPi);  // |m| = 1
    return psi2;
}

}  // namespace

TEST(Hydrogen, MatchesClosedForms) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-12.0, 12.0);
    const int qn[][3] = {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {2, 1, 1}, {2, 1, -1}, {3, 0, 0}, {3, 2, 0}, {3, 2, 1}, {3, 2, -1}};
    for (const auto& q : qn) {
        HydrogenOptions o;
        o.n = q[0], o.l = q[1], o.m = q[2];
        for (int t = 0; t < 200; ++t) {
            const double x = u(rng), y = u(rng), z = u(rng);
            const double ref = closedForm(q[0], q[1], q[2], x, y, z);
            EXPECT_NEAR(hydrogenDensity(o, x, y, z), ref, 1e-12 * std::max(ref, 1e-8))
                << q[0] << q[1] << q[2] << " at " << x << "," << y << "," << z;
        }
    }
}

TEST(Hydrogen, RadialFunctionsAreNormalisedAndHaveTheirNodes) {
    for (int n = 1; n <= 12; ++n)
        for (int l = 0; l < n; ++l) {
            // Simpson on [0, 8 n^2 + 40]: the integrand is smooth and decays like exp(-2r/n).
            const double R = 8.0 * n * n + 40.0;
            const int steps = 20000;
            const double h = R / steps;
            double sum = 0;
            int signChanges = 0;
            double prev = hydrogenRadial(n, l, h * 0.5);
            for (int s = 0; s <= steps; ++s) {
                const double r = s * h, f = hydrogenRadial(n, l, r);
                sum += (s == 0 || s == steps ? 1 : (s % 2 ? 4 : 2)) * f * f * r * r;
                if (s > 0 && f * prev < 0) ++signChanges;
                if (f != 0) prev = f;
            }
            EXPECT_NEAR(sum * h / 3, 1.0, 1e-8) << n << "," << l;
            EXPECT_EQ(signChanges, n - l - 1) << n << "," << l;  // radial nodes
        }
    // Known node positions: R_30 at (9 -+ 3 sqrt 3)/2, R_42 at 12, R_20 at 2.
    for (double r0 : {(9 - 3 * std::sqrt(3.0)) / 2, (9 + 3 * std::sqrt(3.0)) / 2}) EXPECT_NEAR(hydrogenRadial(3, 0, r0), 0, 1e-14);
    EXPECT_NEAR(hydrogenRadial(4, 2, 12.0), 0, 1e-14);
    EXPECT_NEAR(hydrogenRadial(2, 0, 2.0), 0, 1e-14);
    EXPECT_GT(std::abs(hydrogenRadial(4, 2, 11.0)), 1e-4);
}

TEST(Hydrogen, SampledDensityIntegratesToOne) {
    // Default (4,2,0) on its default box, and a real orbital with m != 0.
    for (bool real : {false, true}) {
        HydrogenOptions o;
        if (real) o.n = 3, o.l = 2, o.m = -2, o.real = true, o.box = 90;
        const Volume v = hydrogen({96, 96, 96}, o);
        const double h = v.spacing[0];
        double sum = 0;
        for (double x : v.values) sum += x;
        EXPECT_NEAR(sum * h * h * h, 1.0, 5e-3) << "real=" << real;
        EXPECT_DOUBLE_EQ(v.origin[0], -0.5 * (real ? 90.0 : defaultHydrogenBox(4)));
        EXPECT_DOUBLE_EQ(h, (real ? 90.0 : defaultHydrogenBox(4)) / 95);
    }
}

TEST(Hydrogen, SignOfMAndRealOrbitals) {
    HydrogenOptions p, q;
    p.n = q.n = 3, p.l = q.l = 2, p.m = 1, q.m = -1;
    const Volume a = hydrogen({17, 17, 17}, p), b = hydrogen({17, 17, 17}, q);
    EXPECT_TRUE(a.values == b.values);  // |psi|^2 does not depend on the sign of m
    p.real = q.real = true;
    const Volume ra = hydrogen({17, 17, 17}, p), rb = hydrogen({17, 17, 17}, q);
    EXPECT_FALSE(ra.values == rb.values);
    // cos^2 + sin^2 = 1: the two real orbitals average to the complex density.
    for (std::size_t t = 0; t < a.values.size(); ++t)
        EXPECT_NEAR(0.5 * (ra.values[t] + rb.values[t]), a.values[t], 1e-15 + 1e-12 * a.values[t]);
}

TEST(Hydrogen, GridIsCentredOnTheNucleus) {
    HydrogenOptions o;
    o.n = 1, o.l = 0, o.m = 0, o.box = 10;
    const Volume v = hydrogen({11, 11, 11}, o);
    EXPECT_DOUBLE_EQ(v.spacing[0], 1.0);
    EXPECT_NEAR(v.at(5, 5, 5), 1.0 / kPi, 1e-15);  // psi_100(0)^2 = 1/pi
    EXPECT_NEAR(v.at(6, 5, 5), std::exp(-2.0) / kPi, 1e-15);
}

TEST(Hydrogen, RejectsBadQuantumNumbers) {
    const int bad[][3] = {{0, 0, 0}, {2, 2, 0}, {3, 1, 2}, {3, -1, 0}, {3, 2, -3}};
    for (const auto& q : bad) {
        HydrogenOptions o;
        o.n = q[0], o.l = q[1], o.m = q[2];
        EXPECT_THROW(hydrogen({4, 4, 4}, o), InputError);
    }
    EXPECT_THROW(hydrogen({4, 0, 4}), InputError);
}

TEST(Hydrogen, SameBytesWhateverTheThreadCount) {
    std::vector<double> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = hydrogen({40, 33, 29}).values;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = hydrogen({40, 33, 29}).values;
    }
    EXPECT_TRUE(one == two);
}
