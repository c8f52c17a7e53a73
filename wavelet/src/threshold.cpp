#include "wavamr/wavelet/threshold.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>

#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/sparse.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

double fieldNorm(const double* values, std::int64_t count, NormKind norm) {
    if (count <= 0) return 0.0;
    if (norm == NormKind::Max) {
        double m = 0.0;
        for (std::int64_t t = 0; t < count; ++t) m = std::max(m, std::abs(values[t]));
        return m;
    }
    // Summed in a fixed order: deterministic whatever the thread count.
    long double s = 0.0;
    for (std::int64_t t = 0; t < count; ++t) s += (long double)values[t] * values[t];
    return double(std::sqrt(s / (long double)count));
}

namespace {

using MarkArray = std::unique_ptr<std::atomic<std::uint8_t>[]>;

/// Fine to coarse: the stencil points of a marked level-j point lie on level
/// j-1's grid, so one descending pass closes the set.
void closeMarks(const GridHierarchy& g, MarkArray& mark) {
    const int order = g.order();
    for (int j = g.maxLevel(); j >= 1; --j) {
        const int n[3] = {g.count(0, j), g.count(1, j), g.count(2, j)};
        const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
        const int sc[3] = {g.stride(0, j - 1), g.stride(1, j - 1), g.stride(2, j - 1)};
        const int nc[3] = {g.count(0, j - 1), g.count(1, j - 1), g.count(2, j - 1)};
        const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
        parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
            const int cy = int(row % n[1]), cz = int(row / n[1]);
            for (int cx = 0; cx < n[0]; ++cx) {
                const int c[3] = {cx, cy, cz};
                bool odd[3];
                bool any = false;
                for (int a = 0; a < 3; ++a) {
                    odd[a] = r[a] && (c[a] & 1);
                    any |= odd[a];
                }
                if (!any) continue;  // on level j-1
                const std::int64_t self = g.linear(cx * s[0], cy * s[1], cz * s[2]);
                if (!mark[self].load(std::memory_order_relaxed)) continue;
                // Per-axis lists of fine coordinates of the stencil.
                int list[3][6];
                int len[3];
                for (int a = 0; a < 3; ++a) {
                    if (!odd[a]) {
                        list[a][0] = c[a] * s[a];
                        len[a] = 1;
                        continue;
                    }
                    const bool per = g.axis(a).periodic;
                    const Stencil st = predictionStencil(order, nc[a], c[a] / 2, per);
                    len[a] = st.size;
                    for (int q = 0; q < st.size; ++q) {
                        int ci = st.start + q;
                        if (per) ci = ((ci % nc[a]) + nc[a]) % nc[a];
                        list[a][q] = ci * sc[a];
                    }
                }
                for (int qz = 0; qz < len[2]; ++qz)
                    for (int qy = 0; qy < len[1]; ++qy)
                        for (int qx = 0; qx < len[0]; ++qx)
                            mark[g.linear(list[0][qx], list[1][qy], list[2][qz])].store(1, std::memory_order_relaxed);
            }
        }, 4);
    }
}

/// Marks from a per-point predicate, level-0 points always.
template <class Pred>
MarkArray initialMarks(const GridHierarchy& g, Pred keep) {
    const std::int64_t total = g.paddedCount();
    MarkArray mark(new std::atomic<std::uint8_t>[std::size_t(total)]);
    parallelForRange(0, total, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t) {
            int x, y, z;
            g.unlinear(t, x, y, z);
            const bool coarse = g.pointLevel(x, y, z) == 0;
            mark[t].store(coarse || keep(t), std::memory_order_relaxed);
        }
    }, 1 << 14);
    return mark;
}

std::vector<std::uint8_t> toMask(const GridHierarchy& g, const MarkArray& mark) {
    const std::int64_t total = g.paddedCount();
    std::vector<std::uint8_t> out(static_cast<std::size_t>(total));
    parallelForRange(0, total, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t) out[std::size_t(t)] = mark[t].load(std::memory_order_relaxed);
    }, 1 << 16);
    return out;
}

}  // namespace

std::vector<std::uint8_t> keepMask(const GridHierarchy& g, const std::vector<double>& dense, double threshold) {
    MarkArray mark = initialMarks(g, [&](std::int64_t t) { return std::abs(dense[std::size_t(t)]) > threshold; });
    closeMarks(g, mark);
    return toMask(g, mark);
}

void closeKeepMask(const GridHierarchy& g, std::vector<std::uint8_t>& mask) {
    MarkArray mark = initialMarks(g, [&](std::int64_t t) { return mask[std::size_t(t)] != 0; });
    closeMarks(g, mark);
    mask = toMask(g, mark);
}

WaveletField encode(const double* values, std::array<int, 3> dims, const EncodeOptions& opt) {
    if (!(opt.eps > 0) || !std::isfinite(opt.eps))
        throw InputError("eps must be a positive number (got " + std::to_string(opt.eps) + ")");
    GridHierarchy g(dims, opt.periodic, opt.order, opt.maxLevels);
    const std::int64_t count = g.inputCount();
    double lo = values[0], hi = values[0];
    for (std::int64_t t = 0; t < count; ++t) {
        const double v = values[t];
        if (!std::isfinite(v))
            throw InputError("the input holds a " + std::string(std::isnan(v) ? "NaN" : "infinite") +
                             " value at index " + std::to_string(t));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    reportProgress(opt.progress, 0.0);
    const std::vector<double> padded = padVolume(g, values);
    reportProgress(opt.progress, 20.0);
    const std::vector<double> dense = forwardTransform(g, padded);
    reportProgress(opt.progress, 60.0);
    const double norm = fieldNorm(values, count, opt.norm);
    const std::vector<std::uint8_t> keep = keepMask(g, dense, opt.eps * norm);
    reportProgress(opt.progress, 85.0);
    WaveletField f = fieldFromDense(g, dense, keep);
    f.eps = opt.eps;
    f.norm = opt.norm;
    f.normValue = norm;
    f.inputMin = lo;
    f.inputMax = hi;
    if (opt.progress) opt.progress(100.0);
    return f;
}

std::int64_t encodeWorkBytes(const GridHierarchy& g, std::int64_t keptDetails) {
    const std::int64_t P = g.paddedCount();
    const std::int64_t gather = g.maxLevel() >= 1 ? g.levelCount(g.maxLevel() - 1) * 8 : 0;
    return 16 * P + std::max(2 * P, gather) + 24 * keptDetails;
}

WaveletField encode(const Volume& v, const EncodeOptions& opt) {
    if (std::int64_t(v.values.size()) != v.count() || v.count() == 0)
        throw InputError("volume '" + v.name + "' has " + std::to_string(v.values.size()) + " samples for its dims");
    WaveletField f = encode(v.values.data(), v.dims, opt);
    f.origin = v.origin;
    f.spacing = v.spacing;
    f.name = v.name;
    f.sourceType = v.dtype;
    return f;
}

WaveletField encodeWithMask(const Volume& v, std::vector<std::uint8_t> keep, const EncodeOptions& opt) {
    if (std::int64_t(v.values.size()) != v.count() || v.count() == 0)
        throw InputError("volume '" + v.name + "' has " + std::to_string(v.values.size()) + " samples for its dims");
    GridHierarchy g(v.dims, opt.periodic, opt.order, opt.maxLevels);
    if (std::int64_t(keep.size()) != g.paddedCount()) throw InputError("keep mask does not match the padded grid");
    const std::vector<double> padded = padVolume(g, v.values.data());
    const std::vector<double> dense = forwardTransform(g, padded);
    closeKeepMask(g, keep);
    WaveletField f = fieldFromDense(g, dense, keep);
    f.origin = v.origin;
    f.spacing = v.spacing;
    f.name = v.name;
    f.sourceType = v.dtype;
    f.eps = 0.0;
    f.norm = opt.norm;
    f.normValue = fieldNorm(v.values.data(), v.count(), opt.norm);
    const auto mm = std::minmax_element(v.values.begin(), v.values.end());
    f.inputMin = *mm.first;
    f.inputMax = *mm.second;
    return f;
}

WaveletField rethreshold(const WaveletField& field, double eps) {
    if (!(eps > 0) || !std::isfinite(eps))
        throw InputError("eps must be a positive number (got " + std::to_string(eps) + ")");
    if (eps <= field.eps) return field;
    // On the detail lists (no dense grid): the survivors, their stencil
    // closure, and the original value of every point in it (0 where the input
    // kept none), as keepMask + fieldFromDense on toDense() would give.
    const GridHierarchy& g = field.grid;
    const double threshold = eps * field.normValue;
    std::vector<std::uint64_t> survivors;
    for (std::size_t t = 0; t < field.index.size(); ++t)
        if (std::abs(field.value[t]) > threshold) survivors.push_back(field.index[t]);
    WaveletField f;
    f.grid = g;
    f.index = sortToFieldOrder(g, closeUnderStencils(g, std::move(survivors)), f.groupOffset);
    f.value.assign(f.index.size(), 0.0);
    const std::size_t groups = f.groupOffset.size() - 1;
    parallelFor(0, std::int64_t(groups), [&](std::int64_t gi) {
        std::int64_t at = field.groupOffset[std::size_t(gi)];
        const std::int64_t end = field.groupOffset[std::size_t(gi) + 1];
        for (std::int64_t t = f.groupOffset[std::size_t(gi)]; t < f.groupOffset[std::size_t(gi) + 1]; ++t) {
            const std::uint64_t idx = f.index[std::size_t(t)];
            while (at < end && field.index[std::size_t(at)] < idx) ++at;
            if (at < end && field.index[std::size_t(at)] == idx) f.value[std::size_t(t)] = field.value[std::size_t(at)];
        }
    });
    f.coarse = field.coarse;
    f.origin = field.origin;
    f.spacing = field.spacing;
    f.name = field.name;
    f.eps = eps;
    f.norm = field.norm;
    f.normValue = field.normValue;
    f.inputMin = field.inputMin;
    f.inputMax = field.inputMax;
    f.sourceType = field.sourceType;
    return f;
}

WaveletField truncateLevels(const WaveletField& field, int maxLevel) {
    if (maxLevel < 0) throw InputError("--max-level must be 0 or more (got " + std::to_string(maxLevel) + ")");
    if (maxLevel >= field.grid.maxLevel()) return field;
    WaveletField f = field;
    const std::int64_t end = f.groupOffset[std::size_t(maxLevel * 8 + 8)];
    f.index.resize(std::size_t(end));
    f.index.shrink_to_fit();
    f.value.resize(std::size_t(end));
    f.value.shrink_to_fit();
    for (std::size_t k = std::size_t(maxLevel * 8 + 8); k < f.groupOffset.size(); ++k) f.groupOffset[k] = end;
    return f;
}

}  // namespace wavamr
