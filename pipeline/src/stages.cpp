#include "wavamr/pipeline/stages.h"

#include <algorithm>

#include "wavamr/pipeline/memory.h"

namespace wavamr {

void StageLog::begin() {
    resetPeakRss();
    t0_ = std::chrono::steady_clock::now();
}

void StageLog::end(const std::string& name) {
    const long long peak = peakRssBytes();
    (*figures_)["seconds_" + name] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    (*figures_)["peak_rss_bytes_" + name] = peak;
    maxPeak_ = std::max(maxPeak_, peak);
}

}  // namespace wavamr
