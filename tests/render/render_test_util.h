#pragma once
// Helpers of the render tests: fields sampled from functions, trilinear
// interpolation written independently of the library.
#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr::test {

inline Volume sampleVolume(std::array<int, 3> n, const std::function<double(double, double, double)>& f,
                           std::array<double, 3> origin = {0, 0, 0}, std::array<double, 3> spacing = {1, 1, 1}) {
    Volume v;
    v.dims = n;
    v.origin = origin;
    v.spacing = spacing;
    v.values.resize(std::size_t(v.count()));
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i)
                v.values[t++] = f(origin[0] + spacing[0] * i, origin[1] + spacing[1] * j, origin[2] + spacing[2] * k);
    return v;
}

/// Trilinear interpolation of samples v (dims n, x fastest) at index coordinates.
inline double trilinear(const std::vector<double>& v, std::array<int, 3> n, double x, double y, double z) {
    const double p[3] = {x, y, z};
    int i0[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        i0[a] = std::max(0, std::min(int(std::floor(p[a])), n[a] - 2));
        t[a] = p[a] - i0[a];
    }
    double s = 0;
    for (int c = 0; c < 8; ++c) {
        double w = 1;
        int idx[3];
        for (int a = 0; a < 3; ++a) {
            const int b = (c >> a) & 1;
            idx[a] = i0[a] + b;
            w *= b ? t[a] : 1 - t[a];
        }
        s += w * v[std::size_t(idx[0] + n[0] * (idx[1] + std::size_t(n[1]) * idx[2]))];
    }
    return s;
}

/// A smooth test field: a few Gaussian blobs of different widths on a soft background.
inline double blobs(double x, double y, double z, double scale) {
    auto g = [&](double cx, double cy, double cz, double w, double a) {
        const double dx = x / scale - cx, dy = y / scale - cy, dz = z / scale - cz;
        return a * std::exp(-(dx * dx + dy * dy + dz * dz) / (w * w));
    };
    return g(0.35, 0.4, 0.5, 0.12, 1.0) + g(0.7, 0.6, 0.45, 0.06, 0.8) + g(0.5, 0.25, 0.7, 0.03, 0.6) +
           0.1 * std::sin(3 * x / scale) * std::cos(2 * y / scale);
}

}  // namespace wavamr::test
