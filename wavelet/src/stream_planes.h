#pragma once
// Private helpers of stream_encode.cpp and stream_check.cpp: the finest level's
// planes (separable subdivision in x and y, the z pass, a cache of subdivided
// z-coarse planes) and the level-(J-1) array the coarser levels are done on.
// Every sum is written as its dense counterpart in transform.cpp writes it
// (same operands, same order), which is what makes the results bit-identical.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include "sparse_util.h"
#include "wavamr/error.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/grid.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr {
namespace stream_detail {

using sparse_detail::axisIndexLevel;

/// Prediction stencils of the odd points of one axis from nc coarse points,
/// wrapped (as axisStencils in transform.cpp).
struct AxisTable {
    int nodd = 0;
    std::vector<int> index;
    std::vector<double> weight;
};

inline AxisTable axisTable(int order, int nc, bool periodic) {
    AxisTable t;
    t.nodd = periodic ? nc : nc - 1;
    t.index.resize(std::size_t(t.nodd) * order);
    t.weight.resize(std::size_t(t.nodd) * order);
    for (int k = 0; k < t.nodd; ++k) {
        const Stencil st = predictionStencil(order, nc, k, periodic);
        for (int q = 0; q < order; ++q) {
            int c = st.start + q;
            if (periodic) c = ((c % nc) + nc) % nc;
            t.index[std::size_t(k * order + q)] = c;
            t.weight[std::size_t(k * order + q)] = st.weights[q];
        }
    }
    return t;
}

/// The finest level's geometry and its stencil tables.
struct FineLevel {
    int n[3];        ///< input dims
    int p[3];        ///< padded dims (the level-J grid)
    bool r[3];       ///< axis refined at J
    int n1[3];       ///< level-(J-1) dims
    int order = 4;
    AxisTable st[3];  ///< per refined axis, from the level-(J-1) counts
    std::int64_t plane() const { return std::int64_t(p[0]) * p[1]; }
    std::int64_t plane1() const { return std::int64_t(n1[0]) * n1[1]; }
    std::int64_t count1() const { return plane1() * n1[2]; }
    bool zCoarse(int kz) const { return !(r[2] && (kz & 1)); }

    explicit FineLevel(const GridHierarchy& g) {
        const int J = g.maxLevel();
        order = g.order();
        for (int a = 0; a < 3; ++a) {
            n[a] = g.axis(a).size;
            p[a] = g.axis(a).paddedSize;
            r[a] = g.refines(a, J);
            n1[a] = J >= 1 ? g.count(a, J - 1) : p[a];
            if (r[a]) st[a] = axisTable(order, n1[a], g.axis(a).periodic);
        }
    }
};

/// Subdivision of a z-coarse level-J plane in x then y (subdivideKernel's x and
/// y passes restricted to one plane): entries at level-(J-1) positions are read,
/// the others overwritten by the prediction.
template <int P>
void subdividePlane(const FineLevel& L, double* data) {
    const std::int64_t nx = L.p[0], ny = L.p[1];
    if (L.r[0]) {
        const AxisTable& st = L.st[0];
        parallelFor(0, ny, [&](std::int64_t ky) {
            if (L.r[1] && (ky & 1)) return;
            double* line = data + ky * nx;
            for (int k = 0; k < st.nodd; ++k) {
                const int* idx = &st.index[std::size_t(k * P)];
                const double* wt = &st.weight[std::size_t(k * P)];
                double acc = 0.0;
                for (int q = 0; q < P; ++q) acc += wt[q] * line[2 * idx[q]];
                line[2 * k + 1] = acc;
            }
        }, 8);
    }
    if (L.r[1]) {
        const AxisTable& st = L.st[1];
        parallelFor(0, st.nodd, [&](std::int64_t k) {
            double* out = data + (2 * k + 1) * nx;
            const double* in[P];
            double wt[P];
            for (int q = 0; q < P; ++q) {
                in[q] = data + std::int64_t(2 * st.index[std::size_t(k * P + q)]) * nx;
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

inline void subdividePlane(const FineLevel& L, double* data) {
    switch (L.order) {
        case 2: subdividePlane<2>(L, data); break;
        case 4: subdividePlane<4>(L, data); break;
        default: subdividePlane<6>(L, data); break;
    }
}

/// The z pass of subdivideKernel for one odd plane 2k+1 from the subdivided
/// z-even planes of its stencil.
template <int P>
void zPredict(const FineLevel& L, int k, const double* const* in, double* out) {
    const AxisTable& st = L.st[2];
    double wt[P];
    for (int q = 0; q < P; ++q) wt[q] = st.weight[std::size_t(k * P + q)];
    const std::int64_t nx = L.p[0];
    parallelFor(0, L.p[1], [&](std::int64_t ky) {
        const std::int64_t o = ky * nx;
        for (std::int64_t i = o; i < o + nx; ++i) {
            double acc = 0.0;
            for (int q = 0; q < P; ++q) acc += wt[q] * in[q][i];
            out[i] = acc;
        }
    }, 16);
}

inline void zPredict(const FineLevel& L, int k, const double* const* in, double* out) {
    switch (L.order) {
        case 2: zPredict<2>(L, k, in, out); break;
        case 4: zPredict<4>(L, k, in, out); break;
        default: zPredict<6>(L, k, in, out); break;
    }
}

/// Subdivided z-coarse planes, least recently used out. Capacity order+1: the
/// `order` planes of one z stencil are never evicted while they are fetched.
class SubdividedPlanes {
public:
    using Fill = std::function<void(int z, double* plane)>;
    SubdividedPlanes(const FineLevel& L, Fill fill, bool keepSource)
        : L_(L), fill_(std::move(fill)), keepSource_(keepSource), slots_(std::size_t(L.order + 1)) {}
    /// Planes held at most: slots are filled as planes are asked for, and there
    /// are no more distinct z-coarse planes than the level-(J-1) grid has.
    static int planesHeld(const FineLevel& L, bool keepSource) {
        const int zCoarse = L.r[2] ? L.n1[2] : L.p[2];
        return std::min(L.order + 1, zCoarse) * (keepSource ? 2 : 1);
    }

    /// The subdivided plane z; *source (if asked) the plane before subdivision.
    const double* get(int z, const double** source = nullptr) {
        Slot* hit = nullptr;
        for (Slot& s : slots_)
            if (s.z == z) hit = &s;
        if (!hit) {
            hit = &slots_[0];
            for (Slot& s : slots_)
                if (s.used < hit->used) hit = &s;
            hit->s.resize(std::size_t(L_.plane()));
            fill_(z, hit->s.data());
            if (keepSource_) hit->u = hit->s;
            subdividePlane(L_, hit->s.data());
            hit->z = z;
        }
        hit->used = ++clock_;
        if (source) *source = hit->u.data();
        return hit->s.data();
    }

private:
    struct Slot {
        int z = -1;
        std::uint64_t used = 0;
        std::vector<double> s, u;
    };
    const FineLevel& L_;
    Fill fill_;
    bool keepSource_;
    std::vector<Slot> slots_;
    std::uint64_t clock_ = 0;
};

/// The z prediction of odd plane kz (or the subdivided plane when kz is
/// z-coarse): the pointer stays valid until the next call.
class FinePrediction {
public:
    FinePrediction(const FineLevel& L, SubdividedPlanes& cache) : L_(L), cache_(cache), z_(L.r[2] ? std::size_t(L.plane()) : 0) {}
    static int planesHeld(const FineLevel& L) { return L.r[2] ? 1 : 0; }
    const double* at(int kz, const double** source = nullptr) {
        if (L_.zCoarse(kz)) return cache_.get(kz, source);
        const int k = kz / 2;
        const double* in[6];
        for (int q = 0; q < L_.order; ++q) in[q] = cache_.get(2 * L_.st[2].index[std::size_t(k * L_.order + q)]);
        zPredict(L_, k, in, z_.data());
        return z_.data();
    }

private:
    const FineLevel& L_;
    SubdividedPlanes& cache_;
    std::vector<double> z_;
};

/// Level-(J-1) grid geometry for the coarser levels: compact arrays of the
/// level-(J-1) grid, x fastest; level-j grids are sub-grids with ratio
/// stride(a, j) / stride(a, J-1).
struct CoarseGrid {
    const GridHierarchy& g;
    int n1[3];
    int s1[3];  ///< stride(a, J-1) in fine cells
    std::vector<std::uint8_t> axisLevel[3];  ///< global level of each level-(J-1) index per axis
    explicit CoarseGrid(const GridHierarchy& grid) : g(grid) {
        const int J = g.maxLevel();
        for (int a = 0; a < 3; ++a) {
            n1[a] = g.count(a, J - 1);
            s1[a] = g.stride(a, J - 1);
            axisLevel[a].resize(std::size_t(n1[a]));
            for (int c = 0; c < n1[a]; ++c) axisLevel[a][std::size_t(c)] = std::uint8_t(axisIndexLevel(g, a, c * s1[a]));
        }
    }
    std::int64_t at(std::int64_t x, std::int64_t y, std::int64_t z) const { return x + n1[0] * (y + std::int64_t(n1[1]) * z); }
    std::int64_t count() const { return std::int64_t(n1[0]) * n1[1] * n1[2]; }
    int ratio(int a, int j) const { return g.stride(a, j) / s1[a]; }
};

/// Copies the level-j sub-grid of the level-(J-1) array (gatherLevel).
inline std::vector<double> gatherFrom(const CoarseGrid& C, int j, const std::vector<double>& v) {
    const int n[3] = {C.g.count(0, j), C.g.count(1, j), C.g.count(2, j)};
    const int rs[3] = {C.ratio(0, j), C.ratio(1, j), C.ratio(2, j)};
    std::vector<double> out(std::size_t(std::int64_t(n[0]) * n[1] * n[2]));
    parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
        const int ky = int(row % n[1]), kz = int(row / n[1]);
        const double* src = v.data() + C.at(0, std::int64_t(ky) * rs[1], std::int64_t(kz) * rs[2]);
        double* dst = out.data() + row * n[0];
        for (int i = 0; i < n[0]; ++i) dst[i] = src[std::int64_t(i) * rs[0]];
    }, 16);
    return out;
}

/// op(value at a level-j point of the level-(J-1) array, prediction) for every
/// level-j point not on level j-1 (applyAtLevel).
template <class Op>
void applyAt(const CoarseGrid& C, int j, const std::vector<double>& pred, std::vector<double>& v, Op op) {
    const GridHierarchy& g = C.g;
    const int n[3] = {g.count(0, j), g.count(1, j), g.count(2, j)};
    const int rs[3] = {C.ratio(0, j), C.ratio(1, j), C.ratio(2, j)};
    const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
    parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
        const int ky = int(row % n[1]), kz = int(row / n[1]);
        const bool rowCoarse = !(r[1] && (ky & 1)) && !(r[2] && (kz & 1));
        double* dst = v.data() + C.at(0, std::int64_t(ky) * rs[1], std::int64_t(kz) * rs[2]);
        const double* p = pred.data() + row * n[0];
        if (rowCoarse) {
            if (!r[0]) return;
            for (int i = 1; i < n[0]; i += 2) op(dst[std::int64_t(i) * rs[0]], p[i]);
        } else {
            for (int i = 0; i < n[0]; ++i) op(dst[std::int64_t(i) * rs[0]], p[i]);
        }
    }, 16);
}

inline void checkInterrupt(const ProgressCallback& progress, double pct) {
    reportProgress(progress, pct);
}

}  // namespace stream_detail
}  // namespace wavamr
