#pragma once
/// @file parallel.h
/// The one parallel-for wrapper over TBB (STYLE.md 7): kernels call these and
/// never touch threads. Every kernel writes disjoint outputs or reduces in a
/// fixed order, so results do not depend on the thread count.

#include <cstdint>
#include <functional>

#include "wavamr/error.h"
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace wavamr {

/// Calls body(i) for i in [begin, end), in parallel, in chunks of at least @p grain.
template <class Body>
void parallelFor(std::int64_t begin, std::int64_t end, Body&& body, std::int64_t grain = 1) {
    if (end <= begin) return;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                          for (std::int64_t i = r.begin(); i != r.end(); ++i) body(i);
                      });
}

/// Calls body(lo, hi) on sub-ranges of [begin, end) in parallel.
template <class Body>
void parallelForRange(std::int64_t begin, std::int64_t end, Body&& body, std::int64_t grain = 1) {
    if (end <= begin) return;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::int64_t>& r) { body(r.begin(), r.end()); });
}

/// Progress / interrupt callback (OpenVDB's wasInterrupted): called with a
/// percentage in [0, 100]; returning true asks the operation to stop.
/// An empty function means no reporting.
using ProgressCallback = std::function<bool(double percent)>;

/// The one progress-and-interrupt check of every long operation: reports
/// @p percent to @p progress (if any) and throws RuntimeError("interrupted")
/// when it asks to stop. The command line turns that into exit status 1 with
/// nothing written (docs/reliability.md).
inline void reportProgress(const ProgressCallback& progress, double percent) {
    if (progress && progress(percent)) throw RuntimeError("interrupted");
}

}  // namespace wavamr
