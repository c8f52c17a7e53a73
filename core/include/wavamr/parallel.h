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

// Under ThreadSanitizer (scripts/sanitize tsan): Debian's libtbb is not
// instrumented, so TSan cannot see that the loop's chunks start after the
// caller's writes and that the caller continues after all of them ended; the
// fork and the join are told to it here. Two tokens, so that chunks are not
// ordered among themselves (a race between two chunks is still reported).
#if defined(__SANITIZE_THREAD__)
#define WAVAMR_TSAN_ANNOTATE 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define WAVAMR_TSAN_ANNOTATE 1
#endif
#endif
#ifdef WAVAMR_TSAN_ANNOTATE
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace wavamr {

namespace detail {
/// The fork and join of one parallel loop, for ThreadSanitizer; nothing otherwise.
struct ForkJoin {
#ifdef WAVAMR_TSAN_ANNOTATE
    char forked = 0, joined = 0;
    ForkJoin() { __tsan_release(&forked); }
    void chunkBegins() { __tsan_acquire(&forked); }
    void chunkEnds() { __tsan_release(&joined); }
    void join() { __tsan_acquire(&joined); }
#else
    void chunkBegins() {}
    void chunkEnds() {}
    void join() {}
#endif
};
}  // namespace detail

/// Calls body(i) for i in [begin, end), in parallel, in chunks of at least @p grain.
template <class Body>
void parallelFor(std::int64_t begin, std::int64_t end, Body&& body, std::int64_t grain = 1) {
    if (end <= begin) return;
    detail::ForkJoin fj;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                          fj.chunkBegins();
                          for (std::int64_t i = r.begin(); i != r.end(); ++i) body(i);
                          fj.chunkEnds();
                      });
    fj.join();
}

/// Calls body(lo, hi) on sub-ranges of [begin, end) in parallel.
template <class Body>
void parallelForRange(std::int64_t begin, std::int64_t end, Body&& body, std::int64_t grain = 1) {
    if (end <= begin) return;
    detail::ForkJoin fj;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                          fj.chunkBegins();
                          body(r.begin(), r.end());
                          fj.chunkEnds();
                      });
    fj.join();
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
