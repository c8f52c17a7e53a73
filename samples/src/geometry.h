#pragma once
// Internal: the grid every sample shares (same spacing on all axes) and the
// parallel fill. Each sample is computed point by point, so the values do not
// depend on how the rows are split among threads.
#include <algorithm>
#include <string>

#include "wavamr/error.h"
#include "wavamr/parallel.h"
#include "wavamr/samples/samples.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr::samples::detail {

/// A Volume of @p dims whose longest axis spans @p edge (spacing edge / (max(dims) - 1));
/// centred: the grid's centre at the world origin; else the first sample there.
/// allocate: fill values with zeros (else leave them empty: the geometry only).
inline Volume makeGrid(const std::string& sample, std::array<int, 3> dims, double edge, bool centred, bool allocate = true) {
    // A dense volume is capped at 16384 per axis and 4e9 points; a grid that is
    // only evaluated point by point (top-down sampling) at 2^20 per axis.
    const int most = allocate ? (1 << 14) : (1 << 20);
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 1 || dims[a] > most)
            throw InputError(sample + ": size " + std::to_string(dims[a]) + " along " + char('x' + a) +
                             " (sizes must be in 1.." + std::to_string(most) + ")");
    if (allocate && (double)dims[0] * dims[1] * dims[2] > 4.0e9) throw InputError(sample + ": more than 4e9 points");
    Volume v;
    v.dims = dims;
    v.dtype = "float64";
    const int longest = std::max({dims[0], dims[1], dims[2]});
    const double h = longest > 1 ? edge / (longest - 1) : edge;
    for (int a = 0; a < 3; ++a) {
        v.spacing[a] = h;
        v.origin[a] = centred ? -0.5 * (dims[a] - 1) * h : 0.0;
    }
    if (allocate) v.values.assign(std::size_t(v.count()), 0.0);
    return v;
}

/// values(i, j, k) = f(world x, y, z), rows in parallel.
template <class F>
void fillGrid(Volume& v, const F& f) {
    const int nx = v.dims[0], ny = v.dims[1];
    parallelFor(0, std::int64_t(ny) * v.dims[2], [&](std::int64_t row) {
        const int j = int(row % ny), k = int(row / ny);
        const double y = v.origin[1] + j * v.spacing[1], z = v.origin[2] + k * v.spacing[2];
        double* out = v.values.data() + row * nx;
        for (int i = 0; i < nx; ++i) out[i] = f(v.origin[0] + i * v.spacing[0], y, z);
    });
}

/// The dense volume of an analytic sample; @p label names it in size errors.
Volume denseVolume(const std::string& label, const AnalyticSample& sample);

}  // namespace wavamr::samples::detail
