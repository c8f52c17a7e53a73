#pragma once
// Shared helpers of the command-line tool: common flags, JSON output, progress
// bar, timing and memory figures, option parsing.
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/parallel.h"
#include "wavamr/pipeline/memory.h"

namespace wavamr::cli {

/// Flags every command that reports figures takes.
struct Common {
    bool json = false;      ///< print one JSON object on stdout
    bool progress = false;  ///< progress bar on stderr even when it is not a terminal
    int threads = 0;        ///< worker threads (0: all cores)
};
void addCommon(CLI::App* cmd, Common& c);

/// Applies the thread count for the lifetime of the object.
class ThreadScope {
public:
    explicit ThreadScope(int threads);
    ~ThreadScope();
private:
    void* control_ = nullptr;
};

/// Prints figures: one JSON object (json) or "key: value" lines.
void emit(const Common& c, const nlohmann::json& figures);

/// A progress bar on stderr, shown only when stderr is a terminal or --progress
/// was given, and only once the run has lasted a second.
class Progress {
public:
    Progress(const Common& c, std::string label);
    ~Progress();
    /// Callback for library functions; never interrupts.
    ProgressCallback callback();
    void update(double percent);
private:
    bool enabled_;
    bool shown_ = false;
    std::string label_;
    std::chrono::steady_clock::time_point start_;
};

class Stopwatch {
public:
    Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
private:
    std::chrono::steady_clock::time_point t0_;
};

// Memory figures (peakRssBytes, availableMemoryBytes, ...): wavamr/pipeline/memory.h.

/// "xyz", "xz", "all", "none" -> per-axis flags. @throws InputError.
std::array<bool, 3> parseAxes(const std::string& s);
/// "X,Y,Z" (or "X,Y", "X") -> dims. @throws InputError.
std::array<int, 3> parseDims(const std::string& s);

}  // namespace wavamr::cli
