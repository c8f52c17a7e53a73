#include "wavamr/pipeline/decode.h"

#include <cmath>

#include "wavamr/error.h"
#include "wavamr/wavelet/sparse.h"

namespace wavamr {

DecodeBox decodeBox(const GridHierarchy& g, int level, const std::optional<FineRegion>& region) {
    DecodeBox b;
    b.level = level < 0 || level > g.maxLevel() ? g.maxLevel() : level;
    for (int a = 0; a < 3; ++a) {
        const std::size_t A = std::size_t(a);
        const int s = g.stride(a, b.level);
        const int last = (g.axis(a).size - 1) / s;  // last level point inside the input's extent
        int i0 = 0, i1 = last;
        if (region && g.axis(a).size > 1) {
            // Outward: the level points just outside the region's faces too.
            const double lo = std::floor(region->lo[A] / s), hi = std::ceil(region->hi[A] / s);
            i0 = int(std::max(0.0, std::min(lo, double(last))));
            i1 = int(std::max(0.0, std::min(hi, double(last))));
            if (hi < 0 || lo > last || i1 < i0)
                throw InputError("--region holds no point of the level-" + std::to_string(b.level) + " grid inside the input");
        }
        b.first[A] = i0 * s;
        b.stride[A] = s;
        b.shape[A] = i1 - i0 + 1;
    }
    return b;
}

namespace {
std::vector<std::uint64_t> boxPoints(const GridHierarchy& g, const DecodeBox& b) {
    std::vector<std::uint64_t> pts(std::size_t(b.count()));
    std::size_t t = 0;
    for (int k = 0; k < b.shape[2]; ++k)
        for (int j = 0; j < b.shape[1]; ++j)
            for (int i = 0; i < b.shape[0]; ++i)
                pts[t++] = std::uint64_t(g.linear(b.first[0] + i * b.stride[0], b.first[1] + j * b.stride[1], b.first[2] + k * b.stride[2]));
    return pts;
}
}  // namespace

std::vector<double> decodeRegion(const WaveletField& field, const DecodeBox& box) {
    return valuesAt(field, boxPoints(field.grid, box));
}

std::int64_t decodeRegionWorkBytes(const WaveletField& field, const DecodeBox& box) {
    const std::vector<std::uint64_t> pts = boxPoints(field.grid, box);
    return std::int64_t(pts.size()) * 8 + valuesAtWorkBytes(field.grid, pts);
}

std::int64_t decodeWorkBytes(const GridHierarchy& g, int level) {
    const DecodeBox b = decodeBox(g, level);
    return g.paddedCount() * 8 + b.count() * 8;
}

}  // namespace wavamr
