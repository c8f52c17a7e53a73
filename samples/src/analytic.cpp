// Simple analytic fields for tests (a gaussian, a linear ramp, a step), the
// dense sampling of any analytic sample, and the catalogue.
#include <cmath>

#include "geometry.h"
#include "wavamr/samples/samples.h"

namespace wavamr::samples {

namespace {

/// The grid of makeGrid, without its values.
AnalyticSample gridOf(const std::string& sample, std::array<int, 3> dims, double edge, bool centred) {
    const Volume g = detail::makeGrid(sample, dims, edge, centred, /*allocate=*/false);
    AnalyticSample s;  // named "u", as the volumes of these samples always were
    s.dims = g.dims;
    s.origin = g.origin;
    s.spacing = g.spacing;
    return s;
}

}  // namespace

Volume detail::denseVolume(const std::string& label, const AnalyticSample& s) {
    Volume v = makeGrid(label, s.dims, 1.0, false);
    v.origin = s.origin;
    v.spacing = s.spacing;
    v.name = s.name;
    fillGrid(v, s.value);
    return v;
}

Volume sampleVolume(const AnalyticSample& s) { return detail::denseVolume("sample '" + s.name + "'", s); }

AnalyticSample gaussianSample(std::array<int, 3> dims, double width) {
    if (!(width > 0) || !std::isfinite(width)) throw InputError("gaussian: the width must be a positive number");
    AnalyticSample v = gridOf("gaussian", dims, 1.0, false);
    std::array<double, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = 0.5 * (dims[a] - 1) * v.spacing[a];
    const double s = 1.0 / (2.0 * width * width);
    v.value = [c, s](double x, double y, double z) {
        const double r2 = (x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) + (z - c[2]) * (z - c[2]);
        return std::exp(-r2 * s);
    };
    return v;
}

Volume gaussian(std::array<int, 3> dims, double width) { return detail::denseVolume("gaussian", gaussianSample(dims, width)); }

AnalyticSample rampSample(std::array<int, 3> dims) {
    AnalyticSample v = gridOf("ramp", dims, 1.0, false);
    v.value = [](double x, double y, double z) { return x + 2.0 * y + 3.0 * z; };
    return v;
}

Volume ramp(std::array<int, 3> dims) { return detail::denseVolume("ramp", rampSample(dims)); }

AnalyticSample stepSample(std::array<int, 3> dims) {
    AnalyticSample v = gridOf("step", dims, 1.0, false);
    // Half-way between samples (nx-1)/2 rounded down and up: never on a sample.
    const double x0 = ((dims[0] - 1) / 2 + 0.5) * v.spacing[0];
    v.value = [x0](double x, double, double) { return x > x0 ? 1.0 : 0.0; };
    return v;
}

Volume step(std::array<int, 3> dims) { return detail::denseVolume("step", stepSample(dims)); }

AnalyticSample analyticSample(const std::string& name, std::array<int, 3> dims) {
    if (name == "hydrogen") return hydrogenSample(dims);
    if (name == "convection") return convectionSample(dims);
    if (name == "gaussian") return gaussianSample(dims);
    if (name == "ramp") return rampSample(dims);
    if (name == "step") return stepSample(dims);
    throw InputError("no analytic sample named '" + name + "'");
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
