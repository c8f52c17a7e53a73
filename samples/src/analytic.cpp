// Simple analytic fields for tests: a gaussian, a linear ramp and a step.
#include <cmath>

#include "geometry.h"
#include "wavamr/samples/samples.h"

namespace wavamr::samples {

Volume gaussian(std::array<int, 3> dims, double width) {
    if (!(width > 0) || !std::isfinite(width)) throw InputError("gaussian: the width must be a positive number");
    Volume v = detail::makeGrid("gaussian", dims, 1.0, false);
    std::array<double, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = 0.5 * (dims[a] - 1) * v.spacing[a];
    const double s = 1.0 / (2.0 * width * width);
    detail::fillGrid(v, [&](double x, double y, double z) {
        const double r2 = (x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) + (z - c[2]) * (z - c[2]);
        return std::exp(-r2 * s);
    });
    return v;
}

Volume ramp(std::array<int, 3> dims) {
    Volume v = detail::makeGrid("ramp", dims, 1.0, false);
    detail::fillGrid(v, [](double x, double y, double z) { return x + 2.0 * y + 3.0 * z; });
    return v;
}

Volume step(std::array<int, 3> dims) {
    Volume v = detail::makeGrid("step", dims, 1.0, false);
    // Half-way between samples (nx-1)/2 rounded down and up: never on a sample.
    const double x0 = ((dims[0] - 1) / 2 + 0.5) * v.spacing[0];
    detail::fillGrid(v, [x0](double x, double, double) { return x > x0 ? 1.0 : 0.0; });
    return v;
}

const std::vector<SampleInfo>& sampleCatalogue() {
    static const std::vector<SampleInfo> list{
        {"hydrogen", "electron density |psi_nlm|^2 of a hydrogen orbital (--qn N,L,M, default 4,2,0)"},
        {"convection", "Rayleigh-Benard-like temperature: thin boundary layers, rising and falling mushroom plumes"},
        {"gaussian", "exp(-r^2 / (2 w^2)) centred in the unit cube (--width w, default 0.15)"},
        {"ramp", "the linear field x + 2y + 3z on the unit cube"},
        {"step", "0 for x < 1/2, 1 beyond: a discontinuity between two samples"},
    };
    return list;
}

}  // namespace wavamr::samples
