#pragma once
/// @file lifting.h
/// Prediction weights of the interpolating lifting scheme (Sweldens 1998): the
/// value at an odd point is predicted by Lagrange interpolation of degree
/// order-1 through `order` neighbouring even (coarse) points. Centred in the
/// interior; one-sided near a bounded axis' ends, so the stencil never leaves the
/// grid and polynomials of degree < order are still predicted exactly.
///
/// There is no update step: coarse values are samples of the field, which keeps
/// the AMR node values exact samples too (see docs/algorithms.md).

#include <array>

namespace wavamr {

/// Lagrange weights for target position t through nodes 0..p-1 (constexpr).
template <int P>
constexpr std::array<double, P> lagrangeWeights(double t) {
    std::array<double, P> w{};
    for (int i = 0; i < P; ++i) {
        double num = 1.0, den = 1.0;
        for (int m = 0; m < P; ++m) {
            if (m == i) continue;
            num *= (t - m);
            den *= double(i - m);
        }
        w[i] = num / den;
    }
    return w;
}

/// Table of weights for order P: row r predicts the point half way between
/// stencil nodes r and r+1 (r = 0 .. P-2; r = P/2-1 is the centred stencil).
template <int P>
constexpr std::array<std::array<double, P>, P - 1> predictionTable() {
    std::array<std::array<double, P>, P - 1> t{};
    for (int r = 0; r < P - 1; ++r) t[r] = lagrangeWeights<P>(r + 0.5);
    return t;
}

inline constexpr auto kWeights2 = predictionTable<2>();
inline constexpr auto kWeights4 = predictionTable<4>();
inline constexpr auto kWeights6 = predictionTable<6>();

static_assert(kWeights4[1][0] == -1.0 / 16 && kWeights4[1][1] == 9.0 / 16, "centred order-4 weights");
static_assert(kWeights6[2][2] == 150.0 / 256, "centred order-6 weights");

/// A prediction stencil on a 1-D coarse grid of nc points.
struct Stencil {
    int start = 0;             ///< first coarse index (periodic: may be negative or >= nc; wrap it)
    int size = 0;              ///< number of points (== order unless the coarse grid is smaller)
    const double* weights = nullptr;
};

/// Stencil predicting the odd point between coarse points k and k+1.
/// @pre 0 <= k < nc-1 (bounded) or 0 <= k < nc (periodic); nc >= order.
inline Stencil predictionStencil(int order, int nc, int k, bool periodic) {
    Stencil s;
    s.size = order;
    int start = k - order / 2 + 1;
    if (!periodic) {
        if (start < 0) start = 0;
        if (start > nc - order) start = nc - order;
    }
    s.start = start;
    const int r = k - start;
    switch (order) {
        case 2: s.weights = kWeights2[r].data(); break;
        case 4: s.weights = kWeights4[r].data(); break;
        default: s.weights = kWeights6[r].data(); break;
    }
    return s;
}

}  // namespace wavamr
