#include "wavamr/wavelet/transform.h"

#include <algorithm>
#include <cmath>

#include "wavamr/wavelet/lifting.h"

namespace wavamr {
namespace {

struct Dims3 {
    int n[3];
    std::int64_t count() const { return std::int64_t(n[0]) * n[1] * n[2]; }
};

Dims3 levelDims(const GridHierarchy& g, int j) { return {{g.count(0, j), g.count(1, j), g.count(2, j)}}; }

/// Wraps a coarse index on a periodic axis.
inline int wrapIndex(int c, int nc) {
    c %= nc;
    return c < 0 ? c + nc : c;
}

/// Number of odd points on an axis refined from nc coarse points.
inline int oddCount(int nc, bool periodic) { return periodic ? nc : nc - 1; }

/// Copies level-j points of a padded fine-grid array into a compact array.
std::vector<double> gatherLevel(const GridHierarchy& g, int j, const std::vector<double>& fine) {
    const Dims3 d = levelDims(g, j);
    const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
    std::vector<double> out(std::size_t(d.count()));
    parallelFor(0, std::int64_t(d.n[2]) * d.n[1], [&](std::int64_t row) {
        const int ky = int(row % d.n[1]), kz = int(row / d.n[1]);
        const double* src = fine.data() + g.linear(0, ky * s[1], kz * s[2]);
        double* dst = out.data() + row * d.n[0];
        for (int i = 0; i < d.n[0]; ++i) dst[i] = src[std::int64_t(i) * s[0]];
    }, 16);
    return out;
}

/// Calls f(compactRow, ky, kz) for every row of the level-j grid that holds at
/// least one point of level j (as opposed to coarser).
template <class F>
void forFinePoints(const GridHierarchy& g, int j, F&& f) {
    const Dims3 d = levelDims(g, j);
    parallelFor(0, std::int64_t(d.n[2]) * d.n[1], [&](std::int64_t row) {
        const int ky = int(row % d.n[1]), kz = int(row / d.n[1]);
        f(row, ky, kz);
    }, 16);
}

/// Applies op(fineValue&, predicted) at every level-j point that is not on level j-1.
template <class Op>
void applyAtLevel(const GridHierarchy& g, int j, const std::vector<double>& pred, std::vector<double>& fine, Op op) {
    const Dims3 d = levelDims(g, j);
    const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
    const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
    forFinePoints(g, j, [&](std::int64_t row, int ky, int kz) {
        const bool rowCoarse = !(r[1] && (ky & 1)) && !(r[2] && (kz & 1));
        double* dst = fine.data() + g.linear(0, ky * s[1], kz * s[2]);
        const double* p = pred.data() + row * d.n[0];
        if (rowCoarse) {
            if (!r[0]) return;  // the whole row is on level j-1
            for (int i = 1; i < d.n[0]; i += 2) op(dst[std::int64_t(i) * s[0]], p[i]);
        } else {
            for (int i = 0; i < d.n[0]; ++i) op(dst[std::int64_t(i) * s[0]], p[i]);
        }
    });
}

}  // namespace

void subdivideLevel(const GridHierarchy& g, int j, std::vector<double>& w) {
    const Dims3 d = levelDims(g, j);
    const int order = g.order();
    const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
    const std::int64_t nx = d.n[0], ny = d.n[1], nz = d.n[2];

    // x pass: on rows whose y and z are coarse positions.
    if (r[0]) {
        const bool per = g.axis(0).periodic;
        const int nc = g.count(0, j - 1);
        const int nodd = oddCount(nc, per);
        const std::int64_t rows = ny * nz;
        parallelFor(0, rows, [&](std::int64_t row) {
            const std::int64_t ky = row % ny, kz = row / ny;
            if ((r[1] && (ky & 1)) || (r[2] && (kz & 1))) return;
            double* line = w.data() + row * nx;
            for (int k = 0; k < nodd; ++k) {
                const Stencil st = predictionStencil(order, nc, k, per);
                double acc = 0.0;
                for (int q = 0; q < st.size; ++q) {
                    const int c = per ? wrapIndex(st.start + q, nc) : st.start + q;
                    acc += st.weights[q] * line[2 * c];
                }
                line[2 * k + 1] = acc;
            }
        }, 8);
    }
    // y pass: for z at coarse positions, every x.
    if (r[1]) {
        const bool per = g.axis(1).periodic;
        const int nc = g.count(1, j - 1);
        const int nodd = oddCount(nc, per);
        parallelFor(0, std::int64_t(nodd) * nz, [&](std::int64_t t) {
            const int k = int(t % nodd);
            const std::int64_t kz = t / nodd;
            if (r[2] && (kz & 1)) return;
            const Stencil st = predictionStencil(order, nc, k, per);
            double* plane = w.data() + kz * nx * ny;
            double* out = plane + (2 * k + 1) * nx;
            const double* in[6];
            for (int q = 0; q < st.size; ++q) {
                const int c = per ? wrapIndex(st.start + q, nc) : st.start + q;
                in[q] = plane + std::int64_t(2 * c) * nx;
            }
            for (std::int64_t i = 0; i < nx; ++i) {
                double acc = 0.0;
                for (int q = 0; q < st.size; ++q) acc += st.weights[q] * in[q][i];
                out[i] = acc;
            }
        }, 4);
    }
    // z pass: every x and y.
    if (r[2]) {
        const bool per = g.axis(2).periodic;
        const int nc = g.count(2, j - 1);
        const int nodd = oddCount(nc, per);
        const std::int64_t plane = nx * ny;
        parallelFor(0, std::int64_t(nodd) * ny, [&](std::int64_t t) {
            const int k = int(t / ny);
            const std::int64_t ky = t % ny;
            const Stencil st = predictionStencil(order, nc, k, per);
            double* out = w.data() + (2 * k + 1) * plane + ky * nx;
            const double* in[6];
            for (int q = 0; q < st.size; ++q) {
                const int c = per ? wrapIndex(st.start + q, nc) : st.start + q;
                in[q] = w.data() + std::int64_t(2 * c) * plane + ky * nx;
            }
            for (std::int64_t i = 0; i < nx; ++i) {
                double acc = 0.0;
                for (int q = 0; q < st.size; ++q) acc += st.weights[q] * in[q][i];
                out[i] = acc;
            }
        }, 4);
    }
}

std::vector<double> padVolume(const GridHierarchy& g, const double* input) {
    const auto dims = g.dims();
    const auto pd = g.paddedDims();
    std::vector<double> out(std::size_t(g.paddedCount()), 0.0);
    const std::int64_t inCount = g.inputCount();
    double lo = input[0], hi = input[0];
    for (std::int64_t t = 0; t < inCount; ++t) {
        lo = std::min(lo, input[t]);
        hi = std::max(hi, input[t]);
    }
    for (std::int64_t k = 0; k < dims[2]; ++k)
        for (std::int64_t jj = 0; jj < dims[1]; ++jj)
            std::copy_n(input + dims[0] * (jj + dims[1] * k), dims[0], out.data() + g.linear(0, int(jj), int(k)));

    // Extend axis by axis; each pass covers the extent already filled.
    int extent[3] = {dims[0], dims[1], dims[2]};
    for (int a = 0; a < 3; ++a) {
        const int n = dims[a], np = pd[a];
        if (np == n) continue;
        const int p = std::min(g.order(), n);
        std::vector<std::vector<double>> w(std::size_t(np - n));
        for (int e = 0; e < np - n; ++e) {
            // Lagrange weights through nodes 0..p-1 (the last p points) at p-1+e+1.
            const double t = double(p - 1 + e + 1);
            w[std::size_t(e)].resize(std::size_t(p));
            for (int i = 0; i < p; ++i) {
                double num = 1, den = 1;
                for (int m = 0; m < p; ++m)
                    if (m != i) {
                        num *= t - m;
                        den *= double(i - m);
                    }
                w[std::size_t(e)][std::size_t(i)] = num / den;
            }
        }
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const std::int64_t step = a == 0 ? 1 : a == 1 ? pd[0] : std::int64_t(pd[0]) * pd[1];
        parallelFor(0, std::int64_t(extent[b]) * extent[c], [&](std::int64_t t) {
            int idx[3];
            idx[a] = 0;
            idx[b] = int(t % extent[b]);
            idx[c] = int(t / extent[b]);
            double* line = out.data() + g.linear(idx[0], idx[1], idx[2]);
            for (int e = 0; e < np - n; ++e) {
                double acc = 0;
                for (int i = 0; i < p; ++i) acc += w[std::size_t(e)][std::size_t(i)] * line[(n - p + i) * step];
                line[(n + e) * step] = std::clamp(acc, lo, hi);
            }
        }, 16);
        extent[a] = np;
    }
    return out;
}

std::vector<double> cropVolume(const GridHierarchy& g, const double* padded) {
    const auto dims = g.dims();
    std::vector<double> out(std::size_t(g.inputCount()));
    for (std::int64_t k = 0; k < dims[2]; ++k)
        for (std::int64_t jj = 0; jj < dims[1]; ++jj)
            std::copy_n(padded + g.linear(0, int(jj), int(k)), dims[0], out.data() + dims[0] * (jj + dims[1] * k));
    return out;
}

std::vector<double> forwardTransform(const GridHierarchy& g, const std::vector<double>& values) {
    std::vector<double> coeffs = values;  // level-0 points keep their samples
    for (int j = g.maxLevel(); j >= 1; --j) {
        std::vector<double> w = gatherLevel(g, j, values);
        subdivideLevel(g, j, w);
        applyAtLevel(g, j, w, coeffs, [](double& c, double p) { c -= p; });
    }
    return coeffs;
}

void inverseTransform(const GridHierarchy& g, std::vector<double>& data, int toLevel) {
    if (toLevel < 0 || toLevel > g.maxLevel()) toLevel = g.maxLevel();
    for (int j = 1; j <= toLevel; ++j) {
        std::vector<double> w = gatherLevel(g, j, data);
        subdivideLevel(g, j, w);
        applyAtLevel(g, j, w, data, [](double& c, double p) { c += p; });
    }
}

}  // namespace wavamr
