#include "wavamr/process_memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "wavamr/error.h"

namespace wavamr {

namespace {
long long statusField(const char* key) {
    std::ifstream f("/proc/self/status");
    std::string line;
    const std::size_t n = std::string(key).size();
    while (std::getline(f, line))
        if (line.compare(0, n, key) == 0) return std::atoll(line.c_str() + n) * 1024LL;
    return -1;
}
}  // namespace

long long currentRssBytes() { return std::max(0LL, statusField("VmRSS:")); }

long long peakRssBytes() {
    const long long v = statusField("VmHWM:");
    if (v >= 0) return v;
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    return (long long)ru.ru_maxrss * 1024LL;
}

bool resetPeakRss() {
    // Resetting VmHWM also resets what the kernel reports to the parent
    // (wait4's ru_maxrss, `/usr/bin/time -f %M`): with WAVAMR_KEEP_PEAK set the
    // high-water mark is left alone, so that figure is the whole run's peak
    // (the benchmarks set it; per-stage figures are then running peaks).
    if (const char* keep = std::getenv("WAVAMR_KEEP_PEAK"); keep && *keep) return false;
    FILE* f = std::fopen("/proc/self/clear_refs", "w");
    if (!f) return false;
    const bool ok = std::fputs("5", f) >= 0;
    return std::fclose(f) == 0 && ok;
}

long long availableMemoryBytes() {
    std::ifstream f("/proc/meminfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("MemAvailable:", 0) == 0) return std::atoll(line.c_str() + 13) * 1024LL;
    return (long long)sysconf(_SC_PHYS_PAGES) * sysconf(_SC_PAGE_SIZE);
}

long long parseByteSize(const std::string& s, const std::string& option) {
    if (s.empty()) throw InputError(option + ": empty size");
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    std::string unit(end);
    for (char& c : unit) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!unit.empty() && unit.back() == 'b') unit.pop_back();
    if (!unit.empty() && unit.back() == 'i') unit.pop_back();
    double mult = 1;
    if (unit == "k") mult = 1024.0;
    else if (unit == "m") mult = 1024.0 * 1024;
    else if (unit == "g") mult = 1024.0 * 1024 * 1024;
    else if (unit == "t") mult = 1024.0 * 1024 * 1024 * 1024;
    else if (!unit.empty()) throw InputError(option + ": '" + s + "' is not a size (e.g. 4000000000, 800M, 2G)");
    if (end == s.c_str() || !(v > 0) || !std::isfinite(v)) throw InputError(option + ": '" + s + "' is not a positive size");
    const double bytes = v * mult;
    if (bytes < 1 || bytes > std::ldexp(1.0, 60)) throw InputError(option + ": '" + s + "' is outside 1 byte .. 1 EiB");
    return (long long)bytes;
}

}  // namespace wavamr
