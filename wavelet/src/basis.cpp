#include "wavamr/wavelet/basis.h"

#include <algorithm>
#include <cmath>

#include "wavamr/wavelet/lifting.h"

namespace wavamr {
namespace {

/// One 1-D subdivision step: nc coarse values to the next level.
std::vector<double> subdivide1D(int order, const std::vector<double>& in, bool periodic) {
    const int nc = int(in.size());
    const int nf = periodic ? 2 * nc : 2 * nc - 1;
    std::vector<double> out(std::size_t(nf), 0.0);
    for (int c = 0; c < nc; ++c) out[std::size_t(2 * c)] = in[std::size_t(c)];
    const int nodd = periodic ? nc : nc - 1;
    for (int k = 0; k < nodd; ++k) {
        const Stencil st = predictionStencil(order, nc, k, periodic);
        double acc = 0.0;
        for (int q = 0; q < st.size; ++q) {
            int ci = st.start + q;
            if (periodic) ci = ((ci % nc) + nc) % nc;
            acc += st.weights[q] * in[std::size_t(ci)];
        }
        out[std::size_t(2 * k + 1)] = acc;
    }
    return out;
}

}  // namespace

AxisBasis::AxisBasis(const GridHierarchy& grid, int a) {
    const AxisLayout& ax = grid.axis(a);
    n_ = ax.paddedSize;
    levels_ = ax.levels;
    periodic_ = ax.periodic;
    const int order = grid.order();
    counts_.resize(std::size_t(levels_ + 1));
    reach_.assign(std::size_t(levels_ + 1), 0);
    levelStart_.resize(std::size_t(levels_ + 2));
    for (int la = 0; la <= levels_; ++la) {
        const int s = stride(la);
        counts_[std::size_t(la)] = periodic_ ? n_ / s : (n_ - 1) / s + 1;
        levelStart_[std::size_t(la + 1)] = levelStart_[std::size_t(la)] + std::size_t(counts_[std::size_t(la)]);
    }
    fns_.resize(levelStart_.back());
    for (int la = 0; la <= levels_; ++la) {
        const int s = stride(la);
        const int nc = counts_[std::size_t(la)];
        for (int k = 0; k < nc; ++k) {
            std::vector<double> v(std::size_t(nc), 0.0);
            v[std::size_t(k)] = 1.0;
            for (int step = la; step < levels_; ++step) v = subdivide1D(order, v, periodic_);
            const int centre = k * s;
            Fn fn;
            std::vector<double> win;
            if (!periodic_) {
                int lo = 0, hi = n_ - 1;
                while (lo < centre && v[std::size_t(lo)] == 0.0) ++lo;
                while (hi > centre && v[std::size_t(hi)] == 0.0) --hi;
                fn.lo = lo;
                win.assign(v.begin() + lo, v.begin() + hi + 1);
            } else {
                const int R = 2 * order * s;
                if (2 * R + 1 >= n_) {
                    fn.lo = 0;
                    win = v;
                } else {
                    int lo = centre - R, hi = centre + R;
                    auto at = [&](int i) { return v[std::size_t(((i % n_) + n_) % n_)]; };
                    while (lo < centre && at(lo) == 0.0) ++lo;
                    while (hi > centre && at(hi) == 0.0) --hi;
                    fn.lo = lo;
                    for (int i = lo; i <= hi; ++i) win.push_back(at(i));
                }
            }
            fn.len = int(win.size());
            fn.offset = values_.size();
            values_.insert(values_.end(), win.begin(), win.end());
            const int r = std::max(centre - fn.lo, fn.lo + fn.len - 1 - centre);
            reach_[std::size_t(la)] = std::max(reach_[std::size_t(la)], std::min(r, n_));
            fns_[levelStart_[std::size_t(la)] + std::size_t(k)] = fn;
        }
    }
}

double AxisBasis::sample(int la, int k, int i) const {
    const Fn& fn = fns_[levelStart_[std::size_t(la)] + std::size_t(k)];
    int d = i - fn.lo;
    if (periodic_) d = ((d % n_) + n_) % n_;
    if (d < 0 || d >= fn.len) return 0.0;
    return values_[fn.offset + std::size_t(d)];
}

double AxisBasis::value(int la, int k, double x) const {
    if (n_ == 1) return sample(la, k, 0);
    int i0 = int(std::floor(x));
    if (!periodic_) i0 = std::clamp(i0, 0, n_ - 2);
    const double t = x - i0;
    const double a = sample(la, k, i0);
    const double b = sample(la, k, periodic_ ? (i0 + 1) % n_ : i0 + 1);
    return a + t * (b - a);
}

}  // namespace wavamr
