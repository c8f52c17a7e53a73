#pragma once
/// @file stages.h
/// Stage timing and memory figures of a job: seconds_<stage> and
/// peak_rss_bytes_<stage>, as the commands' --json prints them.

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

namespace wavamr {

/// Times stages one after another. The kernel's high-water mark is reset when a
/// stage begins and read when it ends (where the reset is refused, the figure is
/// the running peak).
class StageLog {
public:
    explicit StageLog(nlohmann::json* figures) : figures_(figures) {}
    void begin();
    /// Records seconds_<name> and peak_rss_bytes_<name>.
    void end(const std::string& name);
    /// Largest stage peak so far.
    long long maxPeak() const { return maxPeak_; }
    nlohmann::json& figures() { return *figures_; }

private:
    nlohmann::json* figures_;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
    long long maxPeak_ = 0;
};

}  // namespace wavamr
