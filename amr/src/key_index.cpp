#include "wavamr/amr/key_index.h"

#include <algorithm>
#include <iterator>
#include <tbb/task_arena.h>

namespace wavamr {

KeyIndex::KeyIndex(std::vector<std::uint64_t> keys) : keys_(std::move(keys)) {
    keys_.shrink_to_fit();
    const std::size_t n = keys_.size();
    size_ = std::int64_t(n);
    if (n == 0) return;
    for (std::size_t r = 0; r < n;) {  // count the blocks
        const std::uint64_t b = keys_[r] >> 6;
        while (r < n && (keys_[r] >> 6) == b) ++r;
        ++blocks_;
    }
    slots_.assign(std::size_t(slotCount(blocks_)), Slot{});
    // Key order, so the layout depends on the keys only.
    for (std::size_t r = 0; r < n;) {
        Slot s;
        s.id = (keys_[r] >> 6) + 1;
        s.rank = r;
        for (; r < n && (keys_[r] >> 6) + 1 == s.id; ++r) s.mask |= std::uint64_t(1) << (keys_[r] & 63);
        std::size_t i = home(s.id);
        while (slots_[i].id != 0)
            if (++i == slots_.size()) i = 0;
        slots_[i] = s;
    }
}

std::int64_t collectKeysWorkBytes(std::int64_t perChunk, std::int64_t chunks, std::int64_t chunkDistinct) {
    const std::int64_t threads = std::min<std::int64_t>(tbb::this_task_arena::max_concurrency(), chunks);
    return 8 * (2 * threads * perChunk + 2 * chunkDistinct);
}

namespace key_index_detail {

void sortUnique(std::vector<std::uint64_t>& v) {
    // Emitters often append a few ascending runs (one per cell corner): merge
    // them; sort anything else.
    constexpr std::size_t kMaxRuns = 64;
    std::vector<std::size_t> start{0};
    for (std::size_t i = 1; i < v.size() && start.size() <= kMaxRuns; ++i)
        if (v[i] < v[i - 1]) start.push_back(i);
    if (start.size() > kMaxRuns) {
        std::sort(v.begin(), v.end());
    } else {
        start.push_back(v.size());
        std::vector<std::uint64_t> buf(v.size());
        while (start.size() > 2) {
            std::vector<std::size_t> next{0};
            for (std::size_t r = 0; r + 1 < start.size(); r += 2) {
                const std::size_t a = start[r], m = start[r + 1], e = r + 2 < start.size() ? start[r + 2] : m;
                std::merge(v.begin() + std::ptrdiff_t(a), v.begin() + std::ptrdiff_t(m), v.begin() + std::ptrdiff_t(m),
                           v.begin() + std::ptrdiff_t(e), buf.begin() + std::ptrdiff_t(a));
                next.push_back(e);
            }
            v.swap(buf);
            start.swap(next);
        }
    }
    v.erase(std::unique(v.begin(), v.end()), v.end());
    v.shrink_to_fit();
}

std::vector<std::uint64_t> mergeAll(std::vector<std::vector<std::uint64_t>>& parts) {
    if (parts.empty()) return {};
    // Pairwise rounds: parts 2i and 2i+1 merge into i; each merge frees its
    // inputs, so a round holds at most its inputs plus one merge's output per
    // thread beyond them.
    while (parts.size() > 1) {
        const std::int64_t pairs = std::int64_t(parts.size() / 2);
        std::vector<std::vector<std::uint64_t>> next(std::size_t(pairs + std::int64_t(parts.size() % 2)));
        parallelFor(0, pairs, [&](std::int64_t i) {
            std::vector<std::uint64_t>& a = parts[std::size_t(2 * i)];
            std::vector<std::uint64_t>& b = parts[std::size_t(2 * i + 1)];
            std::vector<std::uint64_t>& out = next[std::size_t(i)];
            out.reserve(a.size() + b.size());
            std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
            out.shrink_to_fit();
            std::vector<std::uint64_t>().swap(a);
            std::vector<std::uint64_t>().swap(b);
        });
        if (parts.size() % 2) next.back() = std::move(parts.back());
        parts.swap(next);
    }
    std::vector<std::uint64_t> out = std::move(parts.front());
    parts.clear();
    return out;
}

}  // namespace key_index_detail
}  // namespace wavamr
