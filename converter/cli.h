#pragma once
// Shared helpers of the command-line tool: common flags, JSON output, progress
// bar, timing and memory figures, option parsing.
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/wavelet/field.h"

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
    /// Callback for library functions: asks them to stop only where the test
    /// hook WAVAMR_TEST_STOP_AT_PERCENT=P is set and the work reached P percent
    /// (the interrupt path: the library throws "interrupted", exit 1, no file left).
    ProgressCallback callback();
    /// Draws the bar; returns true where the work should stop (see callback()).
    bool update(double percent);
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

/// Option validator: a finite number in [lo, hi] (CLI::Range lets NaN through
/// and prints its bounds with six decimals). CLI11 then names the option:
/// "--step: 1e-09 is not in [0.001, 100]" (exit 2).
CLI::Validator finiteIn(double lo, double hi);
/// Option validator: a finite number > lo and <= hi.
CLI::Validator finiteAbove(double lo, double hi);
/// Largest --threads (more than any machine this runs on; TBB's own cap applies below it).
constexpr int kMaxThreads = 4096;

/// Refuses (InputError, exit 2, naming @p input) a field that the wavelet file
/// cannot hold: a finite input whose details overflowed to infinity (values
/// near +-1.8e308: a prediction sums several of them). Encode's own decode
/// would reject the file it wrote otherwise.
void requireRepresentable(const WaveletField& f, const std::string& input);

/// Refuses (InputError, exit 2) an output that is one of the inputs; see wavamr/atomic_file.h.
void refuseOverwrite(const std::string& output, const std::vector<std::string>& inputs, const std::string& option = "-o");

/// "xyz", "xz", "all", "none" -> per-axis flags; an axis named twice is refused. @throws InputError.
std::array<bool, 3> parseAxes(const std::string& s);
/// "X,Y,Z" (or "X,Y", "X") -> dims. @throws InputError.
std::array<int, 3> parseDims(const std::string& s);

}  // namespace wavamr::cli
