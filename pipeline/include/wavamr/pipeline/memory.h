#pragma once
/// @file memory.h
/// The preflight (the probes of memory as the kernel sees it are in
/// wavamr/process_memory.h, of the core): every stage of a job
/// declares the bytes it will allocate (from the *WorkBytes functions beside the
/// code that allocates), the plan adds them to what is resident, and a job whose
/// prediction exceeds its limit is refused before anything large is allocated.

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/process_memory.h"  // currentRssBytes, peakRssBytes, resetPeakRss, availableMemoryBytes, parseByteSize

namespace wavamr {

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
