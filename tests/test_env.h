#pragma once
// Where tests find the source tree, the wavamr binary and the shared sample
// data: an environment variable if set, else the path CMake compiled in
// (tests/CMakeLists.txt explains why both exist).
#include <cstdlib>
#include <string>

namespace wavamr::test {

inline std::string setting(const char* name, const char* compiledIn) {
    const char* v = std::getenv(name);
    return v && *v ? v : compiledIn;
}
inline std::string sourceDir() { return setting("WAVAMR_SOURCE_DIR", WAVAMR_TEST_SOURCE_DIR); }
inline std::string binary() { return setting("WAVAMR_BINARY", WAVAMR_TEST_BINARY); }
/// May name a folder that does not exist: tests that need it skip.
inline std::string sharedData() { return setting("WAVAMR_SHARED_DATA", WAVAMR_TEST_SHARED_DATA); }

}  // namespace wavamr::test
