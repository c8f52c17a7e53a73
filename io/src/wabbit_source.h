#pragma once
// Internal to io/: the WABBIT blocks as a function of the fine point (the value
// V(p) the dense lay-out gives every block node), and the tensor prediction in
// the transform's order. Shared by the sparse field builder (wabbit_field.cpp)
// and the exports straight from the blocks (wabbit_chombo.cpp), which must sum
// the same doubles in the same order.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "wabbit_detail.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr::detail {

/// A block and the position of a fine point among its nodes.
struct NodeRef {
    int block = -1;
    std::int64_t local = 0;  ///< local linear node index (x fastest over Bs+1 per used axis)
};

/// The blocks as a function of the fine point: V(p) (file comment).
class BlockSource {
public:
    BlockSource(const WabbitData& d, const GridHierarchy& g, int component)
        : BlockSource(d, g, d.values[std::size_t(component)], nullptr, nullptr) {}

    /// Over the blocks of @p d (their places; values not needed), with the
    /// values of some of them: block b's nodes at data[slot[b] * nodes per
    /// block ...] (slot null: slot[b] = b). A block with slot -1 has no values
    /// here: reading one is an internal error (a halo too small). With
    /// @p record set, nodeValue() only marks record[b] = 1 and returns 0 (the
    /// dry run that finds which blocks a computation reads).
    BlockSource(const WabbitData& d, const GridHierarchy& g, const std::vector<double>& data, const std::vector<int>* slot,
                std::atomic<std::uint8_t>* record)
        : d_(d), g_(g), data_(data), slot_(slot), record_(record), index_(d) {
        for (int a = 0; a < 3; ++a) n_[a] = a < d.dim ? d.bs[std::size_t(a)] + 1 : 1;
        npb_ = d.nodesPerBlock();
    }

    const GridHierarchy& grid() const { return g_; }
    const WabbitData& data() const { return d_; }
    int nodes(int a) const { return n_[a]; }
    double nodeValue(const NodeRef& r) const {
        if (record_) {
            record_[r.block].store(1, std::memory_order_relaxed);
            return 0.0;
        }
        const std::int64_t b = slot_ ? (*slot_)[std::size_t(r.block)] : r.block;
        if (b < 0) throw std::logic_error("internal error: the values of block " + std::to_string(r.block) + " are not here (halo too small)");
        return data_[std::size_t(b * npb_ + r.local)];
    }

    /// The block whose node p is (the dense lay-out's last write), or block -1.
    /// @param p fine coordinates, periodic axes wrapped into [0, paddedSize).
    NodeRef owner(const std::array<int, 3>& p) const {
        NodeRef best;
        for (int L = d_.maxLevel; L >= d_.minLevel; --L) {
            const int s = 1 << (d_.maxLevel - L);
            bool onGrid = true;
            for (int a = 0; a < d_.dim; ++a) onGrid &= p[std::size_t(a)] % s == 0;
            if (!onGrid) break;  // coarser levels' nodes are a subset of this level's grid
            forCandidates(L, p, [&](int b, const std::array<int, 3>& lp) {
                const std::int64_t local = lp[0] / s + std::int64_t(n_[0]) * (lp[1] / s + std::int64_t(n_[1]) * (lp[2] / s));
                if (b > best.block || (b == best.block && local > best.local)) {
                    best.block = b;
                    best.local = local;
                }
            });
            if (best.block >= 0) return best;
        }
        return best;
    }

    /// The finest block whose closed box holds p (largest index among equals), or -1.
    int covering(const std::array<int, 3>& p) const {
        for (int L = d_.maxLevel; L >= d_.minLevel; --L) {
            int best = -1;
            forCandidates(L, p, [&](int b, const std::array<int, 3>&) { best = std::max(best, b); });
            if (best >= 0) return best;
        }
        return -1;
    }

    /// V(p) for a point that is no block's node: the covering block's
    /// prolongation, or 0 outside every block. Not thread-safe (caches).
    double prolongated(const std::array<int, 3>& p) {
        const int b = covering(p);
        if (b < 0) return 0.0;
        const WabbitBlock& blk = d_.blocks[std::size_t(b)];
        int steps = 0, s = blk.stride;
        auto on = [&](int st) {
            for (int a = 0; a < d_.dim; ++a)
                if (offset(blk, p, a) % st != 0) return false;
            return true;
        };
        while (s > 1 && !on(s)) {
            s >>= 1;
            ++steps;
        }
        auto& cached = prolonged_[{b, steps}];
        std::array<int, 3> n = {n_[0], n_[1], n_[2]};
        if (cached.empty()) {
            cached.assign(data_.begin() + std::int64_t(b) * npb_, data_.begin() + std::int64_t(b + 1) * npb_);
            for (int k = 0; k < steps; ++k)
                for (int a = 0; a < d_.dim; ++a) cached = detail::refineBlockAxis(cached, n, a);
        } else {
            for (int a = 0; a < d_.dim; ++a) n[std::size_t(a)] = ((n_[a] - 1) << steps) + 1;
        }
        std::int64_t at = 0, mul = 1;
        for (int a = 0; a < 3; ++a) {
            const int c = a < d_.dim ? offset(blk, p, a) / s : 0;
            at += c * mul;
            mul *= n[std::size_t(a)];
        }
        return cached[std::size_t(at)];
    }

private:
    /// Fine offset of p from the block's lower corner along a (periodic wrap).
    int offset(const WabbitBlock& b, const std::array<int, 3>& p, int a) const {
        int o = p[std::size_t(a)] - b.lower[std::size_t(a)];
        if (o < 0) o += g_.axis(a).paddedSize;
        return o;
    }

    template <class F>
    void forCandidates(int L, const std::array<int, 3>& p, F&& f) const { index_.forCandidates(L, p, f); }

    const WabbitData& d_;
    const GridHierarchy& g_;
    const std::vector<double>& data_;
    const std::vector<int>* slot_ = nullptr;
    std::atomic<std::uint8_t>* record_ = nullptr;
    detail::BlockLocator index_;
    int n_[3] = {1, 1, 1};
    std::int64_t npb_ = 1;
    std::map<std::pair<int, int>, std::vector<double>> prolonged_;
};

/// Index along axis @p a, in a block's node array with a halo of @p h block
/// cells (n nodes, e = n + 2h entries along the axis), of fine coordinate @p c;
/// -1 when c is off the block's level grid or outside the array. On a
/// periodic axis the copy nearest the block is taken.
inline int haloIndex(const GridHierarchy& g, int dim, const WabbitBlock& b, int a, int n, int h, int e, int c) {
    const int s = b.stride;
    int o = c - b.lower[std::size_t(a)];
    if (a < dim && g.axis(a).periodic) {
        const int P = g.axis(a).paddedSize;
        if (o < -h * s) o += P;
        else if (o > (n - 1 + h) * s) o -= P;
    }
    if (o % s != 0) return -1;
    const int q = o / s + h;
    return q >= 0 && q < e ? q : -1;
}

/// One axis of a tensor stencil: fine coordinates and weights.
struct AxisTerms {
    int len = 1;
    int coord[6] = {0, 0, 0, 0, 0, 0};
    const double* w = nullptr;
};

inline constexpr double kOne = 1.0;

/// The level-(l-1) stencil of fine point p of level l >= 1, per axis.
inline void stencilOf(const GridHierarchy& g, int l, const std::array<int, 3>& p, AxisTerms t[3]) {
    for (int a = 0; a < 3; ++a) {
        const int s = g.stride(a, l - 1);
        AxisTerms& at = t[a];
        if (p[std::size_t(a)] % s == 0) {
            at.len = 1;
            at.coord[0] = p[std::size_t(a)];
            at.w = &kOne;
            continue;
        }
        const int nc = g.count(a, l - 1);
        const bool per = g.axis(a).periodic;
        const Stencil st = predictionStencil(g.order(), nc, p[std::size_t(a)] / s, per);
        at.len = st.size;
        at.w = st.weights;
        for (int q = 0; q < st.size; ++q) {
            int c = st.start + q;
            if (per) c = ((c % nc) + nc) % nc;
            at.coord[q] = c * s;
        }
    }
}

/// The tensor prediction in the transform's order, values from @p value(x, y, z);
/// false (and nothing summed) as soon as @p value reports a point it lacks.
template <class Value>
bool predict(const AxisTerms t[3], Value&& value, double& out) {
    double sz = 0.0;
    for (int qz = 0; qz < t[2].len; ++qz) {
        double sy = 0.0;
        for (int qy = 0; qy < t[1].len; ++qy) {
            double sx = 0.0;
            for (int qx = 0; qx < t[0].len; ++qx) {
                double v;
                if (!value(t[0].coord[qx], t[1].coord[qy], t[2].coord[qz], v)) return false;
                sx += t[0].w[qx] * v;
            }
            sy += t[1].w[qy] * sx;
        }
        sz += t[2].w[qz] * sy;
    }
    out = sz;
    return true;
}

}  // namespace wavamr::detail
