#include "wavamr/wavelet/field.h"

#include <algorithm>
#include <cmath>

#include "wavamr/error.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

const char* normName(NormKind n) { return n == NormKind::Max ? "max" : "l2"; }

NormKind parseNorm(const std::string& s) {
    if (s == "max") return NormKind::Max;
    if (s == "l2") return NormKind::L2;
    throw InputError("unknown norm '" + s + "' (expected max or l2)");
}

std::vector<double> WaveletField::toDense() const {
    std::vector<double> dense(std::size_t(grid.paddedCount()), 0.0);
    const int n0 = grid.count(0, 0), n1 = grid.count(1, 0), n2 = grid.count(2, 0);
    const int s0 = grid.stride(0, 0), s1 = grid.stride(1, 0), s2 = grid.stride(2, 0);
    for (int k = 0; k < n2; ++k)
        for (int j = 0; j < n1; ++j)
            for (int i = 0; i < n0; ++i)
                dense[std::size_t(grid.linear(i * s0, j * s1, k * s2))] =
                    coarse[std::size_t(i + std::int64_t(n0) * (j + std::int64_t(n1) * k))];
    parallelFor(0, detailCount(), [&](std::int64_t t) { dense[index[std::size_t(t)]] = value[std::size_t(t)]; }, 4096);
    return dense;
}

void WaveletField::validate(const std::string& source) const {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(source, "inconsistent wavelet field: " + what)); };
    const int J = grid.maxLevel();
    if (coarse.size() != std::size_t(grid.levelCount(0))) fail("coarse values do not match the level-0 grid");
    if (index.size() != value.size()) fail("detail index and value counts differ");
    if (groupOffset.size() != std::size_t((J + 1) * 8 + 1)) fail("group offsets do not match the level count");
    if (groupOffset.front() != 0 || groupOffset.back() != std::int64_t(index.size())) fail("group offsets do not cover the details");
    const std::uint64_t total = std::uint64_t(grid.paddedCount());
    for (int j = 0; j <= J; ++j)
        for (int f = 0; f < 8; ++f) {
            const std::int64_t b = groupOffset[std::size_t(j * 8 + f)], e = groupOffset[std::size_t(j * 8 + f + 1)];
            if (e < b) fail("group offsets decrease");
            if ((j == 0 || f == 0) && e != b) fail("details on level 0 or family 0");
            for (std::int64_t t = b; t < e; ++t) {
                const std::uint64_t idx = index[std::size_t(t)];
                if (idx >= total) fail("detail index out of range");
                if (t > b && idx <= index[std::size_t(t - 1)]) fail("detail indices not sorted or repeated");
                int x, y, z;
                grid.unlinear(std::int64_t(idx), x, y, z);
                if (grid.pointLevel(x, y, z) != j || grid.family(x, y, z) != f)
                    fail("detail at index " + std::to_string(idx) + " is not of level " + std::to_string(j) +
                         " family " + std::to_string(f));
            }
        }
    for (double v : value)
        if (!std::isfinite(v)) fail("non-finite detail value");
    for (double v : coarse)
        if (!std::isfinite(v)) fail("non-finite coarse value");
}

WaveletField fieldFromDense(const GridHierarchy& grid, const std::vector<double>& dense,
                            const std::vector<std::uint8_t>& keep) {
    WaveletField f;
    f.grid = grid;
    const int J = grid.maxLevel();
    // Coarse values.
    const int n0 = grid.count(0, 0), n1 = grid.count(1, 0), n2 = grid.count(2, 0);
    const int s0 = grid.stride(0, 0), s1 = grid.stride(1, 0), s2 = grid.stride(2, 0);
    f.coarse.resize(std::size_t(grid.levelCount(0)));
    for (int k = 0; k < n2; ++k)
        for (int j = 0; j < n1; ++j)
            for (int i = 0; i < n0; ++i)
                f.coarse[std::size_t(i + std::int64_t(n0) * (j + std::int64_t(n1) * k))] =
                    dense[std::size_t(grid.linear(i * s0, j * s1, k * s2))];

    // Kept details, bucketed by (level, family); chunks are concatenated in index
    // order so each bucket stays sorted and the result is thread-count independent.
    const std::int64_t total = grid.paddedCount();
    const std::int64_t chunk = 1 << 16;
    const std::int64_t nChunks = (total + chunk - 1) / chunk;
    const int groups = (J + 1) * 8;
    std::vector<std::vector<std::vector<std::uint64_t>>> parts(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t c) {
        auto& buckets = parts[std::size_t(c)];
        buckets.assign(std::size_t(groups), {});
        const std::int64_t end = std::min(total, (c + 1) * chunk);
        for (std::int64_t t = c * chunk; t < end; ++t) {
            if (!keep[std::size_t(t)]) continue;
            int x, y, z;
            grid.unlinear(t, x, y, z);
            const int lv = grid.pointLevel(x, y, z);
            if (lv == 0) continue;
            buckets[std::size_t(lv * 8 + grid.family(x, y, z))].push_back(std::uint64_t(t));
        }
    });
    f.groupOffset.assign(std::size_t(groups + 1), 0);
    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t n = 0;
        for (const auto& b : parts) n += std::int64_t(b[std::size_t(gi)].size());
        f.groupOffset[std::size_t(gi + 1)] = f.groupOffset[std::size_t(gi)] + n;
    }
    f.index.resize(std::size_t(f.groupOffset.back()));
    f.value.resize(f.index.size());
    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t at = f.groupOffset[std::size_t(gi)];
        for (const auto& b : parts)
            for (std::uint64_t idx : b[std::size_t(gi)]) {
                f.index[std::size_t(at)] = idx;
                f.value[std::size_t(at)] = dense[idx];
                ++at;
            }
    }
    return f;
}

std::vector<double> decode(const WaveletField& field, int level, std::array<int, 3>* shape) {
    const GridHierarchy& g = field.grid;
    if (level < 0 || level > g.maxLevel()) level = g.maxLevel();
    std::vector<double> data = field.toDense();
    inverseTransform(g, data, level);
    int n[3], s[3];
    for (int a = 0; a < 3; ++a) {
        s[a] = g.stride(a, level);
        n[a] = (g.axis(a).size - 1) / s[a] + 1;  // level points inside the input's extent
    }
    if (shape) *shape = {n[0], n[1], n[2]};
    std::vector<double> out(std::size_t(std::int64_t(n[0]) * n[1] * n[2]));
    parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
        const int j = int(row % n[1]), k = int(row / n[1]);
        const double* src = data.data() + g.linear(0, j * s[1], k * s[2]);
        double* dst = out.data() + row * n[0];
        for (int i = 0; i < n[0]; ++i) dst[i] = src[std::int64_t(i) * s[0]];
    }, 16);
    return out;
}

}  // namespace wavamr
