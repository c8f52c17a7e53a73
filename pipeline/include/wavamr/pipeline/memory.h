#pragma once
/// @file memory.h
/// Memory as the kernel sees it, and the preflight: every stage of a job
/// declares the bytes it will allocate (from the *WorkBytes functions beside the
/// code that allocates), the plan adds them to what is resident, and a job whose
/// prediction exceeds its limit is refused before anything large is allocated.

#include <cstdint>
#include <string>
#include <vector>

namespace wavamr {

/// Resident memory of this process now (VmRSS), in bytes.
long long currentRssBytes();
/// Peak resident memory of this process (VmHWM, or since the last resetPeakRss), in bytes.
long long peakRssBytes();
/// Resets the kernel's high-water mark to the current RSS (Linux: 5 into
/// /proc/self/clear_refs), which also resets what the parent sees as the
/// process's peak (wait4's ru_maxrss, `/usr/bin/time -f %M`). Does nothing
/// when the environment variable WAVAMR_KEEP_PEAK is set (benchmarks: the
/// kernel's figure is then the whole run's peak).
/// @return false where the kernel refuses it or WAVAMR_KEEP_PEAK is set.
bool resetPeakRss();
/// Memory the machine has available now (MemAvailable), in bytes.
long long availableMemoryBytes();

/// "123", "1.5G", "800M", "64k", "2GiB" (powers of 1024) in bytes.
/// @param option named in the message ("--max-memory").
/// @throws InputError for anything else, zero, negative, or more than 2^60 bytes.
long long parseByteSize(const std::string& text, const std::string& option = "--max-memory");

/// "12.3 MB" (decimal megabytes, as the figures are printed).
std::string megabytesText(long long bytes);

/// The preflight of one job: stages and their bytes beyond what is held.
///
/// Stages that run one after another each add their own peak on top of what
/// earlier stages leave behind (`kept`): the predicted peak is the largest of
/// held + kept(earlier stages) + bytes(stage).
class MemoryPlan {
public:
    struct Stage {
        std::string name;
        std::int64_t bytes = 0;  ///< peak allocation of the stage, freed or not
        std::int64_t kept = 0;   ///< of which still held when the stage ends
    };
    /// @param held bytes resident when the plan is made (default: the resident
    ///        bytes after freed heap is handed back to the system, malloc_trim).
    explicit MemoryPlan(std::int64_t held = -1);
    /// Adds a stage. @pre 0 <= kept <= bytes (kept is clamped to bytes).
    void add(const std::string& name, std::int64_t bytes, std::int64_t kept = 0);
    std::int64_t held() const { return held_; }
    const std::vector<Stage>& stages() const { return stages_; }
    /// Predicted peak resident bytes of the job.
    std::int64_t peak() const;
    /// The stage at which the peak is reached ("" for an empty plan).
    std::string peakStage() const;
    /// Refuses the job when limit > 0 and peak() > limit (limit <= 0: no limit): InputError "TARGET: WHAT needs about
    /// X (stage S: ...), more than the L allowed by --max-memory; REMEDY".
    /// @param target the file named in the message; @param what "the conversion".
    /// @param remedy what would lower it ("raise --eps, ...").
    void require(long long limit, const std::string& target, const std::string& what, const std::string& remedy) const;

private:
    std::int64_t held_ = 0;
    std::vector<Stage> stages_;
};

}  // namespace wavamr
