#pragma once
// Private helpers of sparse.cpp: fast per-axis levels and open-addressing
// hash tables keyed by 64-bit indices (std::unordered_set costs ~40 bytes an
// entry; these cost 8-12 at load <= 1/2).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "wavamr/wavelet/grid.h"

namespace wavamr {
namespace sparse_detail {

/// Global level of index i along axis a (GridHierarchy::indexLevel without the loop).
inline int axisIndexLevel(const GridHierarchy& g, int a, int i) {
    const int L = g.axis(a).levels;
    if (L == 0) return 0;
    const int tz = i == 0 ? L : std::min(__builtin_ctz(unsigned(i)), L);
    const int la = L - tz;
    return la == 0 ? 0 : g.maxLevel() - L + la;
}

inline int pointLevelOf(const GridHierarchy& g, int x, int y, int z) {
    return std::max({axisIndexLevel(g, 0, x), axisIndexLevel(g, 1, y), axisIndexLevel(g, 2, z)});
}

/// GridHierarchy::unlinear without hardware 64-bit division: a double
/// reciprocal gives the quotient to within one, then one correction step
/// (exact for indices below 2^52, hardware division above).
class Unlinear {
public:
    explicit Unlinear(const GridHierarchy& g)
        : nx_(std::uint64_t(g.axis(0).paddedSize)), ny_(std::uint64_t(g.axis(1).paddedSize)),
          ix_(1.0 / double(nx_)), iy_(1.0 / double(ny_)) {}
    void operator()(std::uint64_t idx, int c[3]) const {
        const std::uint64_t q = div(idx, nx_, ix_);
        const std::uint64_t q2 = div(q, ny_, iy_);
        c[0] = int(idx - q * nx_);
        c[1] = int(q - q2 * ny_);
        c[2] = int(q2);
    }

private:
    static std::uint64_t div(std::uint64_t n, std::uint64_t d, double inv) {
        if (n >= (std::uint64_t(1) << 52)) return n / d;
        std::uint64_t q = std::uint64_t(double(n) * inv);
        if (q * d > n) --q;
        else if (n - q * d >= d) ++q;
        return q;
    }
    std::uint64_t nx_, ny_;
    double ix_, iy_;
};

/// log2 of GridHierarchy::stride(a, j).
inline int strideShift(const GridHierarchy& g, int a, int j) { return g.axis(a).levels - g.axisLevel(a, j); }

inline std::uint64_t mixHash(std::uint64_t k) {
    k ^= k >> 31;
    k *= 0x9E3779B97F4A7C15ull;
    k ^= k >> 29;
    return k;
}

constexpr std::uint64_t kEmptyKey = ~std::uint64_t(0);

/// Set of 64-bit keys (never kEmptyKey), linear probing.
class KeySet {
public:
    explicit KeySet(std::size_t expected = 16) { rehash(capacityFor(expected)); }
    void insert(std::uint64_t k) {
        if ((size_ + 1) * 2 > slots_.size()) rehash(slots_.size() * 2);
        std::size_t h = std::size_t(mixHash(k)) & mask_;
        while (slots_[h] != kEmptyKey) {
            if (slots_[h] == k) return;
            h = (h + 1) & mask_;
        }
        slots_[h] = k;
        ++size_;
    }
    std::size_t size() const { return size_; }
    std::int64_t bytes() const { return std::int64_t(slots_.size() * sizeof(std::uint64_t)); }
    /// The keys, sorted; empties the set.
    std::vector<std::uint64_t> takeSorted() {
        std::vector<std::uint64_t> out;
        out.reserve(size_);
        for (std::uint64_t k : slots_)
            if (k != kEmptyKey) out.push_back(k);
        std::vector<std::uint64_t>().swap(slots_);
        size_ = 0;
        rehash(16);
        std::sort(out.begin(), out.end());
        return out;
    }
    static std::size_t capacityFor(std::size_t n) {
        std::size_t c = 16;
        while (c < 2 * n) c *= 2;
        return c;
    }

private:
    void rehash(std::size_t cap) {
        std::vector<std::uint64_t> old;
        old.swap(slots_);
        slots_.assign(cap, kEmptyKey);
        mask_ = cap - 1;
        size_ = 0;
        for (std::uint64_t k : old)
            if (k != kEmptyKey) insert(k);
    }
    std::vector<std::uint64_t> slots_;
    std::size_t mask_ = 0, size_ = 0;
};

/// Rank of a key in a sorted unique key list, by hashing (built once).
class KeyIndex {
public:
    KeyIndex() = default;
    explicit KeyIndex(const std::vector<std::uint64_t>& sortedKeys) {
        const std::size_t cap = KeySet::capacityFor(sortedKeys.size());
        keys_.assign(cap, kEmptyKey);
        rank_.assign(cap, 0);
        mask_ = cap - 1;
        for (std::size_t r = 0; r < sortedKeys.size(); ++r) {
            std::size_t h = std::size_t(mixHash(sortedKeys[r])) & mask_;
            while (keys_[h] != kEmptyKey) h = (h + 1) & mask_;
            keys_[h] = sortedKeys[r];
            rank_[h] = std::uint32_t(r);
        }
    }
    /// Rank of @p k, or -1 when absent.
    std::int64_t find(std::uint64_t k) const {
        if (keys_.empty()) return -1;
        std::size_t h = std::size_t(mixHash(k)) & mask_;
        while (keys_[h] != kEmptyKey) {
            if (keys_[h] == k) return rank_[h];
            h = (h + 1) & mask_;
        }
        return -1;
    }
    /// Bytes a KeyIndex over n keys holds.
    static std::int64_t bytesFor(std::size_t n) {
        return std::int64_t(KeySet::capacityFor(n) * (sizeof(std::uint64_t) + sizeof(std::uint32_t)));
    }

private:
    std::vector<std::uint64_t> keys_;
    std::vector<std::uint32_t> rank_;
    std::size_t mask_ = 0;
};

}  // namespace sparse_detail
}  // namespace wavamr
