#include "decoded_grid.h"

#include <algorithm>
#include <atomic>
#include <tbb/task_arena.h>
#include <tbb/parallel_sort.h>

#include "wavamr/wavelet/sparse.h"
#include "wavamr/error.h"
#include "wavamr/io/detail/dense_oracle.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr::detail {

namespace {
thread_local bool oracleActive = false;
}

DenseExportOracle::DenseExportOracle() : previous_(oracleActive) { oracleActive = true; }
DenseExportOracle::~DenseExportOracle() { oracleActive = previous_; }
bool denseOracleActive() { return oracleActive; }

std::uint64_t wrappedLinear(const GridHierarchy& g, int x, int y, int z) {
    int p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1) p[a] = 0;
        else if (ax.periodic) p[a] = ((p[a] % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
    }
    return std::uint64_t(g.linear(p[0], p[1], p[2]));
}

DecodedGrid::DecodedGrid(const WaveletField& field) : grid_(field.grid), v_(field.toDense()) {
    inverseTransform(grid_, v_);
}

FieldSamples::FieldSamples(const WaveletField& field) : field_(field), g_(field.grid) {}
FieldSamples::~FieldSamples() = default;

void FieldSamples::evaluate(std::vector<std::uint64_t> points) {
    if (denseOracleActive()) {
        if (!dense_) dense_ = std::make_unique<DecodedGrid>(field_);
        return;
    }
    if (!std::is_sorted(points.begin(), points.end())) tbb::parallel_sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    points.shrink_to_fit();
    keys_ = std::move(points);
    values_ = valuesAt(field_, keys_);
}

double FieldSamples::node(int x, int y, int z) const {
    if (dense_) return dense_->node(x, y, z);
    const std::uint64_t k = wrappedLinear(g_, x, y, z);
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
    if (it == keys_.end() || *it != k) throw RuntimeError("export: internal error, a value was read that was not listed");
    return values_[std::size_t(it - keys_.begin())];
}

std::int64_t FieldSamples::workBytes(const WaveletField& field, const std::vector<std::uint64_t>& points) {
    // Held after evaluate: the keys and their values; during it, the keys and valuesAt's work (its result included).
    return 8 * std::int64_t(points.size()) + valuesAtWorkBytes(field, points);
}

std::vector<std::uint64_t> collectPoints(std::int64_t n, std::int64_t grain,
                                         const std::function<void(std::int64_t, std::vector<std::uint64_t>&)>& need,
                                         std::int64_t* peakBytes) {
    grain = std::max<std::int64_t>(1, grain);
    const std::int64_t chunks = (n + grain - 1) / grain;
    std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(chunks));
    std::atomic<std::size_t> widest{0};  // most points one chunk listed before de-duplication
    parallelFor(0, chunks, [&](std::int64_t c) {
        std::vector<std::uint64_t>& out = parts[std::size_t(c)];
        for (std::int64_t i = c * grain, e = std::min(n, i + grain); i < e; ++i) need(i, out);
        for (std::size_t w = widest.load(); out.capacity() > w && !widest.compare_exchange_weak(w, out.capacity());) {
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        out.shrink_to_fit();
    });
    std::size_t total = 0;
    for (const auto& p : parts) total += p.size();
    std::vector<std::uint64_t> all;
    all.reserve(total);
    for (auto& p : parts) {
        all.insert(all.end(), p.begin(), p.end());
        std::vector<std::uint64_t>().swap(p);
    }
    tbb::parallel_sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    // Chunks in flight hold their raw lists; the kept parts and their join 16 bytes per point.
    if (peakBytes)
        *peakBytes = 16 * std::int64_t(total) + 24 * std::int64_t(parts.size()) +
                     8 * std::int64_t(widest.load()) * std::int64_t(tbb::this_task_arena::max_concurrency());
    all.shrink_to_fit();  // a copy: the unique points beside the joined ones, within the 16 per point above
    return all;
}

}  // namespace wavamr::detail
