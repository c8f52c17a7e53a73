#pragma once
/// @file key_index.h
/// KeyIndex: a sorted set of distinct 64-bit keys with expected O(1) rank
/// lookup, holding only the keys (no bitmap over the key space). The node set
/// (nodes.h), the conforming split's cell queries and the AMR ray caster's
/// leaf and node registries are built on it.
///
/// Storage: the sorted keys (8 bytes each) and, per occupied block of 64
/// consecutive keys (k >> 6; for linear grid keys, x fastest, a run of 64
/// points along x), a 64-bit occupancy mask and the rank of the block's first
/// key, held in an open-addressing hash table (linear probing, about 2/3 full)
/// keyed by the block. A lookup is one hash probe, usually one cache line,
/// plus a popcount; the keys array is not read. Keys that are close in x share
/// a block, so the corners of a cell and of its x neighbours share cache
/// lines. Bytes: 8 per key plus 36 per occupied block, so between about 9
/// (dense runs) and 44 (isolated keys) per key (bytes(), bytesFor()); the
/// keys array can be dropped where only lookups are needed (dropKeys()).
///
/// The table is built by inserting the blocks in key order, so its layout,
/// like every answer, depends only on the keys (not on the thread count).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "wavamr/parallel.h"

namespace wavamr {

/// A sorted set of distinct 64-bit keys with rank lookup (see the file comment).
class KeyIndex {
public:
    KeyIndex() = default;
    /// @param keys [in] ascending and distinct (moved in). @pre sorted, unique.
    explicit KeyIndex(std::vector<std::uint64_t> keys);

    std::int64_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    /// The keys, ascending (empty after dropKeys()).
    const std::vector<std::uint64_t>& keys() const { return keys_; }
    /// Frees the keys array: find() and contains() do not read it, so a user
    /// that only looks keys up holds the table alone (36 bytes per occupied
    /// block of 64 keys: under a byte per key where keys are dense).
    void dropKeys() { std::vector<std::uint64_t>().swap(keys_); }
    /// Occupied blocks of 64 consecutive keys.
    std::int64_t blockCount() const { return blocks_; }

    /// Rank of @p k (its position in keys()), or -1 if it is not in the set.
    std::int64_t find(std::uint64_t k) const {
        if (slots_.empty()) return -1;
        const std::uint64_t id = (k >> 6) + 1;
        const std::uint64_t bit = std::uint64_t(1) << (k & 63);
        std::size_t i = home(id);
        for (;;) {
            const Slot& s = slots_[i];
            if (s.id == id) {
                if (!(s.mask & bit)) return -1;
                return std::int64_t(s.rank + std::uint64_t(__builtin_popcountll(s.mask & (bit - 1))));
            }
            if (s.id == 0) return -1;
            if (++i == slots_.size()) i = 0;
        }
    }
    bool contains(std::uint64_t k) const { return find(k) >= 0; }

    /// Bytes held (keys and table).
    std::int64_t bytes() const { return std::int64_t(8 * keys_.capacity() + sizeof(Slot) * slots_.size()); }
    /// Bytes a KeyIndex of @p n keys in @p blocks occupied blocks holds.
    static std::int64_t bytesFor(std::int64_t n, std::int64_t blocks) {
        return 8 * n + std::int64_t(sizeof(Slot)) * slotCount(blocks);
    }

private:
    struct Slot {
        std::uint64_t id = 0;    ///< block (k >> 6) + 1; 0: empty
        std::uint64_t mask = 0;  ///< bit b: key block * 64 + b is in the set
        std::uint64_t rank = 0;  ///< rank of the block's first key
    };
    static std::int64_t slotCount(std::int64_t blocks) { return blocks == 0 ? 0 : blocks + blocks / 2 + 1; }
    /// Home slot: splitmix64's finaliser of the block, scaled to the table.
    std::size_t home(std::uint64_t z) const {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        return std::size_t((unsigned __int128)z * slots_.size() >> 64);
    }

    std::vector<std::uint64_t> keys_;
    std::vector<Slot> slots_;
    std::int64_t size_ = 0;
    std::int64_t blocks_ = 0;
};

/// Sorted distinct keys emitted by items 0..n-1: @p emit(begin, end, out)
/// appends the keys of items [begin, end) to out (any order, repeats allowed;
/// a few ascending runs, e.g. one per cell corner, are merged rather than
/// sorted). Chunks of items are sorted and deduplicated in parallel, then
/// merged pairwise; deterministic.
/// @param chunk items per chunk (default 1 << 14).
template <class Emit>
std::vector<std::uint64_t> collectKeys(std::int64_t n, Emit&& emit, std::int64_t chunk = 1 << 14);

/// Work bytes of collectKeys: @p perChunk keys emitted per chunk (held twice
/// while sorting, by as many threads as there are of the @p chunks), and the
/// chunks' distinct keys, @p chunkDistinct in all, held twice while merging.
std::int64_t collectKeysWorkBytes(std::int64_t perChunk, std::int64_t chunks, std::int64_t chunkDistinct);

namespace key_index_detail {
void sortUnique(std::vector<std::uint64_t>& v);
std::vector<std::uint64_t> mergeAll(std::vector<std::vector<std::uint64_t>>& parts);
}  // namespace key_index_detail

template <class Emit>
std::vector<std::uint64_t> collectKeys(std::int64_t n, Emit&& emit, std::int64_t chunk) {
    if (n <= 0) return {};
    const std::int64_t nChunks = (n + chunk - 1) / chunk;
    std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t c) {
        std::vector<std::uint64_t>& out = parts[std::size_t(c)];
        emit(c * chunk, std::min(n, (c + 1) * chunk), out);
        key_index_detail::sortUnique(out);
    });
    return key_index_detail::mergeAll(parts);
}

}  // namespace wavamr
