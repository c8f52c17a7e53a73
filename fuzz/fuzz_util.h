#pragma once
// Shared harness of the libFuzzer targets: each input becomes a file on a
// memory-backed folder (the readers take paths and reopen them), the reader
// runs, and only wavamr's own exceptions for bad input (InputError) or a
// failed read (RuntimeError) count as a normal outcome. Anything else (a crash,
// a sanitizer report, a std::bad_alloc, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "wavamr/error.h"

namespace wavamr::fuzz {

/// A per-process scratch folder: /dev/shm when it exists (no disk writes).
inline const std::string& scratchDir() {
    static const std::string dir = [] {
        const char* env = std::getenv("WAVAMR_FUZZ_TMP");
        std::string base = env && *env ? env : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
        return base + "/wavamr-fuzz-" + std::to_string(getpid());
    }();
    return dir;
}

/// Writes @p size bytes to scratchDir()/name and returns the path.
inline std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
    static bool made = false;
    if (!made) {
        std::system(("mkdir -p '" + scratchDir() + "'").c_str());
        made = true;
    }
    const std::string path = scratchDir() + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

/// Runs @p read; wavamr's exceptions are expected outcomes, others abort.
template <class F>
void expectCleanOutcome(F&& read) {
    try {
        read();
    } catch (const InputError&) {
    } catch (const RuntimeError&) {
    }
}

}  // namespace wavamr::fuzz
