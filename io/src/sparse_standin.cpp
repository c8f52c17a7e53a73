// STAND-IN for h1's sparse inverse (see sparse_standin.h); delete on merge.
#include "sparse_standin.h"

#include <algorithm>
#include <tbb/parallel_sort.h>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr {
namespace {

/// Prediction support of a point along one axis: P coarse fine coordinates and
/// weights, or the point's own coordinate (weight unused) where it is even.
struct AxisSupport {
    bool odd = false;
    int n = 1;
    int coord[6] = {0, 0, 0, 0, 0, 0};
    const double* weights = nullptr;
};

AxisSupport axisSupport(const GridHierarchy& g, int a, int j, int x) {
    AxisSupport s;
    s.coord[0] = x;
    const AxisLayout& ax = g.axis(a);
    if (ax.size <= 1 || !g.refines(a, j)) return s;
    const int sj = g.stride(a, j), sc = g.stride(a, j - 1);
    if (((x / sj) & 1) == 0) return s;
    const int P = g.order(), nc = g.count(a, j - 1);
    const Stencil st = predictionStencil(P, nc, (x / sj - 1) / 2, ax.periodic);
    s.odd = true;
    s.n = P;
    s.weights = st.weights;
    for (int q = 0; q < P; ++q) {
        int c = st.start + q;
        if (ax.periodic) c = ((c % nc) + nc) % nc;
        s.coord[q] = c * sc;
    }
    return s;
}

struct Plan {
    std::vector<std::vector<std::uint64_t>> needed;  ///< per level, sorted unique
    std::int64_t peakBytes = 0;
};

std::vector<std::uint64_t> sortedUnique(std::vector<std::uint64_t> v) {
    tbb::parallel_sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    v.shrink_to_fit();
    return v;
}

Plan makePlan(const GridHierarchy& g, const std::vector<std::uint64_t>& points) {
    const int J = g.maxLevel();
    Plan plan;
    plan.needed.resize(std::size_t(J + 1));
    plan.needed[std::size_t(J)] = sortedUnique(points);
    std::int64_t held = 8 * std::int64_t(plan.needed[std::size_t(J)].size());
    plan.peakBytes = 8 * std::int64_t(points.size()) + held;
    constexpr std::int64_t kChunk = 4096;
    for (int j = J; j >= 1; --j) {
        const std::vector<std::uint64_t>& fine = plan.needed[std::size_t(j)];
        const std::int64_t chunks = (std::int64_t(fine.size()) + kChunk - 1) / kChunk;
        std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(chunks));
        parallelFor(0, chunks, [&](std::int64_t c) {
            std::vector<std::uint64_t>& out = parts[std::size_t(c)];
            const std::size_t b = std::size_t(c * kChunk), e = std::min(fine.size(), b + std::size_t(kChunk));
            for (std::size_t t = b; t < e; ++t) {
                int p[3];
                g.unlinear(std::int64_t(fine[t]), p[0], p[1], p[2]);
                const AxisSupport sx = axisSupport(g, 0, j, p[0]), sy = axisSupport(g, 1, j, p[1]), sz = axisSupport(g, 2, j, p[2]);
                for (int kz = 0; kz < sz.n; ++kz)
                    for (int ky = 0; ky < sy.n; ++ky)
                        for (int kx = 0; kx < sx.n; ++kx)
                            out.push_back(std::uint64_t(g.linear(sx.coord[kx], sy.coord[ky], sz.coord[kz])));
            }
            std::sort(out.begin(), out.end());
            out.erase(std::unique(out.begin(), out.end()), out.end());
            out.shrink_to_fit();
        });
        std::size_t total = 0;
        for (const auto& part : parts) total += part.size();
        std::vector<std::uint64_t> coarse;
        coarse.reserve(total);
        for (auto& part : parts) {
            coarse.insert(coarse.end(), part.begin(), part.end());
            std::vector<std::uint64_t>().swap(part);
        }
        plan.peakBytes = std::max(plan.peakBytes, held + 16 * std::int64_t(total));
        plan.needed[std::size_t(j - 1)] = sortedUnique(std::move(coarse));
        held += 8 * std::int64_t(plan.needed[std::size_t(j - 1)].size());
    }
    // Values phase: every level's keys, two levels' values and the result.
    std::int64_t widest = 0;
    for (int j = 1; j <= J; ++j)
        widest = std::max(widest, 8 * std::int64_t(plan.needed[std::size_t(j)].size() + plan.needed[std::size_t(j - 1)].size()));
    if (J == 0) widest = 8 * std::int64_t(plan.needed[0].size());
    plan.peakBytes = std::max(plan.peakBytes, held + widest + 8 * std::int64_t(points.size()));
    return plan;
}

double lookup(const std::vector<std::uint64_t>& keys, const std::vector<double>& values, std::uint64_t k) {
    const auto it = std::lower_bound(keys.begin(), keys.end(), k);
    return values[std::size_t(it - keys.begin())];
}

}  // namespace

std::vector<double> valuesAt(const WaveletField& field, const std::vector<std::uint64_t>& points, const SparseInverseOptions&) {
    const GridHierarchy& g = field.grid;
    const int J = g.maxLevel();
    Plan plan = makePlan(g, points);
    // Level 0: the coarse values.
    std::vector<double> prev(plan.needed[0].size());
    {
        const int s[3] = {g.stride(0, 0), g.stride(1, 0), g.stride(2, 0)};
        const std::int64_t n0 = g.count(0, 0), n1 = g.count(1, 0);
        parallelFor(0, std::int64_t(prev.size()), [&](std::int64_t t) {
            int p[3];
            g.unlinear(std::int64_t(plan.needed[0][std::size_t(t)]), p[0], p[1], p[2]);
            prev[std::size_t(t)] = field.coarse[std::size_t(p[0] / s[0] + n0 * (p[1] / s[1] + n1 * (p[2] / s[2])))];
        }, 1024);
    }
    for (int j = 1; j <= J; ++j) {
        const std::vector<std::uint64_t>& keys = plan.needed[std::size_t(j)];
        const std::vector<std::uint64_t>& ck = plan.needed[std::size_t(j - 1)];
        std::vector<double> cur(keys.size());
        parallelFor(0, std::int64_t(keys.size()), [&](std::int64_t t) {
            const std::uint64_t key = keys[std::size_t(t)];
            int p[3];
            g.unlinear(std::int64_t(key), p[0], p[1], p[2]);
            const AxisSupport sx = axisSupport(g, 0, j, p[0]), sy = axisSupport(g, 1, j, p[1]), sz = axisSupport(g, 2, j, p[2]);
            const int family = (sx.odd ? 1 : 0) | (sy.odd ? 2 : 0) | (sz.odd ? 4 : 0);
            if (family == 0) {
                cur[std::size_t(t)] = lookup(ck, prev, key);
                return;
            }
            // Separable prediction in the dense inverse's order: x innermost, then y, then z.
            auto alongX = [&](int y, int z) {
                if (!sx.odd) return lookup(ck, prev, std::uint64_t(g.linear(p[0], y, z)));
                double acc = 0.0;
                for (int q = 0; q < sx.n; ++q) acc += sx.weights[q] * lookup(ck, prev, std::uint64_t(g.linear(sx.coord[q], y, z)));
                return acc;
            };
            auto alongY = [&](int z) {
                if (!sy.odd) return alongX(p[1], z);
                double acc = 0.0;
                for (int q = 0; q < sy.n; ++q) acc += sy.weights[q] * alongX(sy.coord[q], z);
                return acc;
            };
            double pred;
            if (!sz.odd) pred = alongY(p[2]);
            else {
                pred = 0.0;
                for (int q = 0; q < sz.n; ++q) pred += sz.weights[q] * alongY(sz.coord[q]);
            }
            const auto b = field.index.begin() + field.groupOffset[std::size_t(j * 8 + family)];
            const auto e = field.index.begin() + field.groupOffset[std::size_t(j * 8 + family + 1)];
            const auto it = std::lower_bound(b, e, key);
            const double d = it != e && *it == key ? field.value[std::size_t(it - field.index.begin())] : 0.0;
            double c = d;
            c += pred;
            cur[std::size_t(t)] = c;
        }, 256);
        std::vector<std::uint64_t>().swap(plan.needed[std::size_t(j - 1)]);
        prev.swap(cur);
    }
    std::vector<double> out(points.size());
    const std::vector<std::uint64_t>& top = plan.needed[std::size_t(J)];
    parallelFor(0, std::int64_t(points.size()), [&](std::int64_t t) { out[std::size_t(t)] = lookup(top, prev, points[std::size_t(t)]); }, 4096);
    return out;
}

std::int64_t valuesAtWorkBytes(const WaveletField& field, const std::vector<std::uint64_t>& points) {
    return makePlan(field.grid, points).peakBytes;
}

}  // namespace wavamr
