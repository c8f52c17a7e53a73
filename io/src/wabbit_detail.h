#pragma once
// Internal to io/: the block-local prolongation that wabbitToVolume applies to
// blocks coarser than the finest level, shared with the sparse field builder
// (wabbit_field.cpp), which must reproduce it bit for bit where it needs it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/io/wabbit.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr::detail {

/// One 1-D subdivision step along axis a of a block array (dims n, x fastest).
inline std::vector<double> refineBlockAxis(const std::vector<double>& in, std::array<int, 3>& n, int a) {
    std::array<int, 3> m = n;
    m[std::size_t(a)] = 2 * (n[std::size_t(a)] - 1) + 1;
    std::vector<double> out(std::size_t(m[0]) * m[1] * m[2]);
    const int nc = n[std::size_t(a)];
    const int order = std::min(4, nc);
    auto at = [](const std::array<int, 3>& d, int i, int j, int k) { return std::size_t(i + std::int64_t(d[0]) * (j + std::int64_t(d[1]) * k)); };
    for (int k = 0; k < m[2]; ++k)
        for (int j = 0; j < m[1]; ++j)
            for (int i = 0; i < m[0]; ++i) {
                int c[3] = {i, j, k};
                const int ia = c[a];
                if ((ia & 1) == 0) {
                    c[a] = ia / 2;
                    out[at(m, i, j, k)] = in[at(n, c[0], c[1], c[2])];
                    continue;
                }
                const Stencil st = predictionStencil(order == 3 ? 2 : order, nc, ia / 2, false);
                double acc = 0;
                for (int q = 0; q < st.size; ++q) {
                    c[a] = st.start + q;
                    acc += st.weights[q] * in[at(n, c[0], c[1], c[2])];
                }
                out[at(m, i, j, k)] = acc;
            }
    n = m;
    return out;
}

/// Blocks of a WabbitData by (level, index): an open-addressing hash, and the
/// blocks whose closed box holds a fine point.
class BlockLocator {
public:
    explicit BlockLocator(const WabbitData& d) : d_(d) {
        std::size_t cap = 16;
        while (cap < 2 * d.blocks.size() + 16) cap <<= 1;
        key_.assign(cap, kEmpty);
        id_.assign(cap, -1);
        mask_ = cap - 1;
        for (std::size_t b = 0; b < d.blocks.size(); ++b) {
            const WabbitBlock& k = d.blocks[b];
            const std::uint64_t key = pack(k.level, k.index[0], k.index[1], k.index[2]);
            std::size_t h = hash(key);
            while (key_[h] != kEmpty) h = (h + 1) & mask_;
            key_[h] = key;
            id_[h] = std::int32_t(b);
        }
    }
    /// Block of level L at index (x, y, z), or -1.
    int find(int L, int x, int y, int z) const {
        const std::uint64_t key = pack(L, x, y, z);
        std::size_t h = hash(key);
        while (key_[h] != kEmpty) {
            if (key_[h] == key) return id_[h];
            h = (h + 1) & mask_;
        }
        return -1;
    }
    std::int64_t bytes() const { return std::int64_t(key_.size() * 12); }

    /// Calls f(block, fine offsets of p in it) for every level-L block whose
    /// closed box holds fine point p (periodic axes wrapped into [0, fineCells)):
    /// a point on a face shared by two blocks is in both.
    template <class F>
    void forCandidates(int L, const std::array<int, 3>& p, F&& f) const {
        int cand[3][2], off[3][2], cnt[3];
        for (int a = 0; a < 3; ++a) {
            cnt[a] = 1;
            cand[a][0] = 0;
            off[a][0] = 0;
            if (a >= d_.dim) continue;
            const int w = d_.bs[std::size_t(a)] << (d_.maxLevel - L);
            const int nb = 1 << L;
            const int x = p[std::size_t(a)];
            const int i = x / w, r = x % w;
            cnt[a] = 0;
            if (i < nb) {
                cand[a][cnt[a]] = i;
                off[a][cnt[a]++] = r;
            }
            if (r == 0) {
                int im = i - 1;
                if (im < 0 && d_.periodic[std::size_t(a)]) im += nb;
                if (im >= 0 && im < nb) {
                    cand[a][cnt[a]] = im;
                    off[a][cnt[a]++] = w;
                }
            }
            if (cnt[a] == 0) return;
        }
        for (int qz = 0; qz < cnt[2]; ++qz)
            for (int qy = 0; qy < cnt[1]; ++qy)
                for (int qx = 0; qx < cnt[0]; ++qx) {
                    const int b = find(L, cand[0][qx], cand[1][qy], cand[2][qz]);
                    if (b >= 0) f(b, std::array<int, 3>{off[0][qx], off[1][qy], off[2][qz]});
                }
    }

private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    static std::uint64_t pack(int L, int x, int y, int z) {
        return (std::uint64_t(L) << 57) | (std::uint64_t(z) << 38) | (std::uint64_t(y) << 19) | std::uint64_t(x);
    }
    std::size_t hash(std::uint64_t k) const {
        k ^= k >> 33;
        k *= 0xff51afd7ed558ccdULL;
        k ^= k >> 33;
        return std::size_t(k) & mask_;
    }
    const WabbitData& d_;
    std::vector<std::uint64_t> key_;
    std::vector<std::int32_t> id_;
    std::size_t mask_ = 0;
};

}  // namespace wavamr::detail
