// Worst-case amplification of coefficient errors; see error_bound.h.
#include "wavamr/io/error_bound.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "detail_code.h"
#include "wavamr/wavelet/basis.h"

namespace wavamr {

namespace {
/// Per axis and level: the sums over the level's even, odd and all functions of |phi(i)|.
struct AxisSums {
    std::vector<double> even, odd;
};

AxisSums axisSums(const AxisBasis& b, int la) {
    const int n = b.fineSize();
    AxisSums s{std::vector<double>(std::size_t(n), 0.0), std::vector<double>(std::size_t(n), 0.0)};
    const int stride = b.stride(la), reach = b.reach(la);
    for (int k = 0; k < b.count(la); ++k) {
        std::vector<double>& out = k % 2 ? s.odd : s.even;
        // Each fine point once: on a periodic axis a coarse function's support
        // can be as wide as the axis (its window would wrap onto itself).
        int lo = k * stride - reach, hi = k * stride + reach;
        if (b.periodic() && hi - lo + 1 >= n) lo = 0, hi = n - 1;
        for (int i = lo; i <= hi; ++i) {
            int w = i;
            if (b.periodic()) w = ((i % n) + n) % n;
            else if (i < 0 || i >= n) continue;
            out[std::size_t(w)] += std::abs(b.sample(la, k, w));
        }
    }
    return s;
}
}  // namespace

std::int64_t amplificationWorkBytes(const GridHierarchy& g) {
    std::int64_t bytes = 0;
    for (int a = 0; a < 3; ++a) {
        const std::int64_t n = g.axis(a).paddedSize, L = g.axis(a).levels + 1;
        bytes += n * 2 * (2 * g.order()) * L * std::int64_t(sizeof(double));  // AxisBasis tables
        bytes += n * 2 * (g.maxLevel() + 1) * std::int64_t(sizeof(double));   // the sums
    }
    return bytes;
}

Amplification amplification(const GridHierarchy& g, std::int64_t exactPoints) {
    const int J = g.maxLevel();
    std::array<AxisBasis, 3> basis;
    for (int a = 0; a < 3; ++a) basis[std::size_t(a)] = AxisBasis(g, a);
    // sums[j][a]: even/odd sums of axis a's functions at level j (all = even + odd).
    std::vector<std::array<AxisSums, 3>> sums(std::size_t(J + 1));
    for (int j = 0; j <= J; ++j)
        for (int a = 0; a < 3; ++a) sums[std::size_t(j)][std::size_t(a)] = axisSums(basis[std::size_t(a)], g.axisLevel(a, j));
    auto all = [&](int j, int a, std::size_t i) { return sums[std::size_t(j)][std::size_t(a)].even[i] + sums[std::size_t(j)][std::size_t(a)].odd[i]; };
    Amplification amp;
    const int n0 = g.axis(0).paddedSize, n1 = g.axis(1).paddedSize, n2 = g.axis(2).paddedSize;
    if (g.paddedCount() <= exactPoints) {
        for (int z = 0; z < n2; ++z)
            for (int y = 0; y < n1; ++y)
                for (int x = 0; x < n0; ++x) {
                    const std::size_t xyz[3] = {std::size_t(x), std::size_t(y), std::size_t(z)};
                    double lambda = 0;
                    for (int j = 1; j <= J; ++j) {
                        // Level j's wavelets: every family f != 0 of the refined
                        // axes = (product of all) - (product of evens) over them.
                        double other = 1, full = 1, evens = 1;
                        for (int a = 0; a < 3; ++a) {
                            if (g.refines(a, j)) {
                                full *= all(j, a, xyz[a]);
                                evens *= sums[std::size_t(j)][std::size_t(a)].even[xyz[a]];
                            } else {
                                other *= all(j, a, xyz[a]);
                            }
                        }
                        lambda += other * (full - evens);
                    }
                    if (lambda > amp.details) {
                        amp.details = lambda;
                        amp.at = {x, y, z};
                    }
                    amp.coarse = std::max(amp.coarse, all(0, 0, xyz[0]) * all(0, 1, xyz[1]) * all(0, 2, xyz[2]));
                }
        return amp;
    }
    amp.exact = false;
    auto maxOf = [](const std::vector<double>& a, const std::vector<double>& b) {
        double m = 0;
        for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, a[i] + (b.empty() ? 0.0 : b[i]));
        return m;
    };
    for (int j = 1; j <= J; ++j) {
        double other = 1, full = 1, evens = 1;
        for (int a = 0; a < 3; ++a) {
            const AxisSums& s = sums[std::size_t(j)][std::size_t(a)];
            if (g.refines(a, j)) {
                full *= maxOf(s.even, s.odd);
                evens *= *std::min_element(s.even.begin(), s.even.end());
            } else {
                other *= maxOf(s.even, s.odd);
            }
        }
        amp.details += other * (full - evens);
    }
    amp.coarse = 1;
    for (int a = 0; a < 3; ++a) amp.coarse *= maxOf(sums[0][std::size_t(a)].even, sums[0][std::size_t(a)].odd);
    return amp;
}

double maxErrorBound(const Amplification& amp, double eps, double normValue, double quantStep) {
    const double detail = std::max(eps * normValue, quantStep / 2);
    const double coarse = quantStep > 0 ? code::coarseStep(quantStep) / 2 : 0.0;
    return amp.details * detail + amp.coarse * coarse;
}

}  // namespace wavamr
