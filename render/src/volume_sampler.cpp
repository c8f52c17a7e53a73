#include "wavamr/render/volume_sampler.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "wavamr/error.h"

namespace wavamr {

VolumeSampler::VolumeSampler(const Volume& volume) : volume_(volume) {
    for (int a = 0; a < 3; ++a) {
        if (volume.dims[std::size_t(a)] < 2)
            throw InputError("rendering needs a 3-D volume with at least 2 points per axis (got " +
                             std::to_string(volume.dims[0]) + "x" + std::to_string(volume.dims[1]) + "x" +
                             std::to_string(volume.dims[2]) + ")");
        if (!(volume.spacing[std::size_t(a)] > 0)) throw InputError("volume spacing must be positive");
    }
    if (volume.values.size() != std::size_t(volume.count())) throw InputError("volume values do not match its dims");
    bounds_.lo = {volume.origin[0], volume.origin[1], volume.origin[2]};
    bounds_.hi = {volume.origin[0] + volume.spacing[0] * (volume.dims[0] - 1),
                  volume.origin[1] + volume.spacing[1] * (volume.dims[1] - 1),
                  volume.origin[2] + volume.spacing[2] * (volume.dims[2] - 1)};
    for (int a = 0; a < 3; ++a) inverseSpacing_[a] = 1.0 / volume.spacing[std::size_t(a)];
    step_ = std::min({volume.spacing[0], volume.spacing[1], volume.spacing[2]});
}

Span VolumeSampler::span(const RayContext&, double) const { return {INFINITY, step_}; }

double VolumeSampler::value(Vec3 p) const {
    int i0[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        const int n = volume_.dims[std::size_t(a)];
        double u = (p[a] - volume_.origin[std::size_t(a)]) * inverseSpacing_[a];
        u = std::clamp(u, 0.0, double(n - 1));
        int i = int(u);
        if (i > n - 2) i = n - 2;
        i0[a] = i;
        t[a] = u - i;
    }
    const std::int64_t sx = 1, sy = volume_.dims[0], sz = std::int64_t(volume_.dims[0]) * volume_.dims[1];
    const double* v = volume_.values.data() + i0[0] + sy * i0[1] + sz * i0[2];
    const double c00 = v[0] + t[0] * (v[sx] - v[0]);
    const double c10 = v[sy] + t[0] * (v[sy + sx] - v[sy]);
    const double c01 = v[sz] + t[0] * (v[sz + sx] - v[sz]);
    const double c11 = v[sz + sy] + t[0] * (v[sz + sy + sx] - v[sz + sy]);
    const double c0 = c00 + t[1] * (c10 - c00);
    const double c1 = c01 + t[1] * (c11 - c01);
    return c0 + t[2] * (c1 - c0);
}

void VolumeSampler::sample(const RayContext& ctx, double t0, double dt, std::int64_t first, int n, double* values,
                           SampleCounters& counters) const {
    for (int i = 0; i < n; ++i) values[i] = value(ctx.ray.at(t0 + double(first + i) * dt));
    counters.samples += n;
}

}  // namespace wavamr
