#pragma once
// Private helper of transform.cpp and stream_encode.cpp: the weights padVolume
// extends a bounded axis with, shared so that the streaming encoder pads with
// the same numbers, summed in the same order.

#include <vector>

namespace wavamr {
namespace pad_detail {

/// Lagrange weights through the last @p p input points (nodes 0..p-1) at the
/// positions p .. p+extra-1 past them: row e extrapolates padded point n+e.
inline std::vector<std::vector<double>> paddingWeights(int p, int extra) {
    std::vector<std::vector<double>> w(static_cast<std::size_t>(extra));
    for (int e = 0; e < extra; ++e) {
        const double t = double(p - 1 + e + 1);
        w[std::size_t(e)].resize(std::size_t(p));
        for (int i = 0; i < p; ++i) {
            double num = 1, den = 1;
            for (int m = 0; m < p; ++m)
                if (m != i) {
                    num *= t - m;
                    den *= double(i - m);
                }
            w[std::size_t(e)][std::size_t(i)] = num / den;
        }
    }
    return w;
}

}  // namespace pad_detail
}  // namespace wavamr
