#include "decoded_grid.h"

#include <cmath>

#include "wavamr/wavelet/transform.h"

namespace wavamr::detail {

DecodedGrid::DecodedGrid(const WaveletField& field) : grid_(field.grid), v_(field.toDense()) {
    inverseTransform(grid_, v_);
}

double DecodedGrid::node(int x, int y, int z) const {
    int p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = grid_.axis(a);
        if (ax.size <= 1) p[a] = 0;
        else if (ax.periodic) p[a] = ((p[a] % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
    }
    return v_[std::size_t(grid_.linear(p[0], p[1], p[2]))];
}

double DecodedGrid::at(double x, double y, double z) const {
    const double p[3] = {x, y, z};
    int lo[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        if (grid_.axis(a).size <= 1) {
            lo[a] = 0;
            t[a] = 0;
            continue;
        }
        const double f = std::floor(p[a]);
        lo[a] = int(f);
        t[a] = p[a] - f;
    }
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
        double w = 1;
        int q[3];
        for (int a = 0; a < 3; ++a) {
            const bool up = (c >> a) & 1;
            if (up && t[a] == 0) { w = 0; break; }
            w *= up ? t[a] : 1 - t[a];
            q[a] = lo[a] + (up ? 1 : 0);
        }
        if (w != 0) sum += w * node(q[0], q[1], q[2]);
    }
    return sum;
}

}  // namespace wavamr::detail
