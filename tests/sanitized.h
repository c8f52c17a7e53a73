#pragma once
// Whether this test executable is built with a sanitizer (scripts/sanitize:
// AddressSanitizer or ThreadSanitizer). Under one, the peak resident memory a
// test measures of itself or of the tool includes the sanitizer's shadow
// memory and quarantine (ASan: freed blocks are held back, about 256 MB), so
// the tests that compare a measured peak with a prediction or a bound skip
// those comparisons there (docs/reliability.md "Sanitizers and fuzzing in CI");
// every other check of theirs still runs.
#include <gtest/gtest.h>

namespace wavamr::test {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif
}  // namespace wavamr::test

/// Skips the rest of a test that measures peak memory when built with a sanitizer (a reported skip).
#define WAVAMR_SKIP_PEAK_MEASUREMENT_WHEN_SANITIZED()                                                   \
    do {                                                                                                \
        if (wavamr::test::kSanitized)                                                                   \
            GTEST_SKIP() << "measures peak memory, which the sanitizer's shadow memory and quarantine inflate"; \
    } while (0)
