#include "wavamr/wavelet/transform.h"

#include <algorithm>
#include <cmath>

#include "pad_weights.h"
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

namespace {

/// Prediction stencils of every odd point of one axis at one level, with the
/// coarse indices already wrapped, so the kernels below are branch-free.
struct AxisStencils {
    int nodd = 0;
    std::vector<int> index;      ///< nodd * P coarse indices
    std::vector<double> weight;  ///< nodd * P weights
};

AxisStencils axisStencils(const GridHierarchy& g, int a, int j) {
    AxisStencils t;
    const bool per = g.axis(a).periodic;
    const int nc = g.count(a, j - 1);
    const int P = g.order();
    t.nodd = oddCount(nc, per);
    t.index.resize(std::size_t(t.nodd) * P);
    t.weight.resize(std::size_t(t.nodd) * P);
    for (int k = 0; k < t.nodd; ++k) {
        const Stencil st = predictionStencil(P, nc, k, per);
        for (int q = 0; q < P; ++q) {
            t.index[std::size_t(k * P + q)] = per ? wrapIndex(st.start + q, nc) : st.start + q;
            t.weight[std::size_t(k * P + q)] = st.weights[q];
        }
    }
    return t;
}

template <int P>
void subdivideKernel(const GridHierarchy& g, int j, std::vector<double>& w) {
    const Dims3 d = levelDims(g, j);
    const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
    const std::int64_t nx = d.n[0], ny = d.n[1], nz = d.n[2];
    double* data = w.data();

    // x pass: on rows whose y and z are coarse positions.
    if (r[0]) {
        const AxisStencils st = axisStencils(g, 0, j);
        parallelFor(0, ny * nz, [&](std::int64_t row) {
            const std::int64_t ky = row % ny, kz = row / ny;
            if ((r[1] && (ky & 1)) || (r[2] && (kz & 1))) return;
            double* line = data + row * nx;
            for (int k = 0; k < st.nodd; ++k) {
                const int* idx = &st.index[std::size_t(k * P)];
                const double* wt = &st.weight[std::size_t(k * P)];
                double acc = 0.0;
                for (int q = 0; q < P; ++q) acc += wt[q] * line[2 * idx[q]];
                line[2 * k + 1] = acc;
            }
        }, 8);
    }
    // y pass: for z at coarse positions, every x (contiguous inner loop).
    if (r[1]) {
        const AxisStencils st = axisStencils(g, 1, j);
        parallelFor(0, std::int64_t(st.nodd) * nz, [&](std::int64_t t) {
            const int k = int(t % st.nodd);
            const std::int64_t kz = t / st.nodd;
            if (r[2] && (kz & 1)) return;
            double* plane = data + kz * nx * ny;
            double* out = plane + (2 * k + 1) * nx;
            const double* in[P];
            double wt[P];
            for (int q = 0; q < P; ++q) {
                in[q] = plane + std::int64_t(2 * st.index[std::size_t(k * P + q)]) * nx;
                wt[q] = st.weight[std::size_t(k * P + q)];
            }
            for (std::int64_t i = 0; i < nx; ++i) {
                double acc = 0.0;
                for (int q = 0; q < P; ++q) acc += wt[q] * in[q][i];
                out[i] = acc;
            }
        }, 4);
    }
    // z pass: every x and y.
    if (r[2]) {
        const AxisStencils st = axisStencils(g, 2, j);
        const std::int64_t plane = nx * ny;
        parallelFor(0, std::int64_t(st.nodd) * ny, [&](std::int64_t t) {
            const int k = int(t / ny);
            const std::int64_t ky = t % ny;
            double* out = data + (2 * k + 1) * plane + ky * nx;
            const double* in[P];
            double wt[P];
            for (int q = 0; q < P; ++q) {
                in[q] = data + std::int64_t(2 * st.index[std::size_t(k * P + q)]) * plane + ky * nx;
                wt[q] = st.weight[std::size_t(k * P + q)];
            }
            for (std::int64_t i = 0; i < nx; ++i) {
                double acc = 0.0;
                for (int q = 0; q < P; ++q) acc += wt[q] * in[q][i];
                out[i] = acc;
            }
        }, 4);
    }
}

}  // namespace

void subdivideLevel(const GridHierarchy& g, int j, std::vector<double>& w) {
    switch (g.order()) {
        case 2: subdivideKernel<2>(g, j, w); break;
        case 4: subdivideKernel<4>(g, j, w); break;
        default: subdivideKernel<6>(g, j, w); break;
    }
}

std::vector<double> padVolume(const GridHierarchy& g, const double* input) {
    const auto dims = g.dims();
    const auto pd = g.paddedDims();
    std::vector<double> out(std::size_t(g.paddedCount()), 0.0);
    const std::int64_t inCount = g.inputCount();
    const std::int64_t chunk = 1 << 18;
    const std::int64_t nChunks = (inCount + chunk - 1) / chunk;
    std::vector<double> los(static_cast<std::size_t>(nChunks)), his(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t c) {
        const std::int64_t b = c * chunk, e = std::min(inCount, b + chunk);
        double l = input[b], h = input[b];
        for (std::int64_t t = b; t < e; ++t) {
            l = std::min(l, input[t]);
            h = std::max(h, input[t]);
        }
        los[std::size_t(c)] = l;
        his[std::size_t(c)] = h;
    });
    const double lo = *std::min_element(los.begin(), los.end());
    const double hi = *std::max_element(his.begin(), his.end());
    parallelFor(0, std::int64_t(dims[1]) * dims[2], [&](std::int64_t row) {
        const int jj = int(row % dims[1]), k = int(row / dims[1]);
        std::copy_n(input + row * dims[0], dims[0], out.data() + g.linear(0, jj, k));
    }, 16);

    // Extend axis by axis; each pass covers the extent already filled.
    int extent[3] = {dims[0], dims[1], dims[2]};
    for (int a = 0; a < 3; ++a) {
        const int n = dims[a], np = pd[a];
        if (np == n) continue;
        const int p = std::min(g.order(), n);
        const std::vector<std::vector<double>> w = pad_detail::paddingWeights(p, np - n);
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
    const int J = g.maxLevel();
    if (J == 0) return values;
    // Finest level in place: the level-J grid is the whole padded grid, and
    // subdivision leaves the level-(J-1) entries untouched, so predictions can be
    // formed in the output array and turned into details there.
    std::vector<double> coeffs = values;
    subdivideLevel(g, J, coeffs);
    applyAtLevel(g, J, values, coeffs, [](double& c, double u) { c = u - c; });
    for (int j = J - 1; j >= 1; --j) {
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
