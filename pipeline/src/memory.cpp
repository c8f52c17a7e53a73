#include "wavamr/pipeline/memory.h"

#include <malloc.h>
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

std::string megabytesText(long long b) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MB", double(b) / 1e6);
    return buf;
}

namespace {
/// Resident bytes that are live: freed heap that the allocator keeps is handed
/// back first (malloc_trim), since later stages reuse it rather than grow.
std::int64_t liveRssBytes() {
    malloc_trim(0);
    return currentRssBytes();
}
}  // namespace

MemoryPlan::MemoryPlan(std::int64_t held) : held_(held < 0 ? liveRssBytes() : held) {}

void MemoryPlan::add(const std::string& name, std::int64_t bytes, std::int64_t kept) {
    bytes = std::max<std::int64_t>(bytes, 0);
    stages_.push_back({name, bytes, std::clamp<std::int64_t>(kept, 0, bytes)});
}

std::int64_t MemoryPlan::peak() const {
    std::int64_t base = held_, best = held_;
    for (const Stage& s : stages_) {
        best = std::max(best, base + s.bytes);
        base += s.kept;
    }
    return best;
}

std::string MemoryPlan::peakStage() const {
    std::int64_t base = held_, best = held_;
    std::string at;
    for (const Stage& s : stages_) {
        if (base + s.bytes > best) {
            best = base + s.bytes;
            at = s.name;
        }
        base += s.kept;
    }
    return at;
}

void MemoryPlan::require(long long limit, const std::string& target, const std::string& what, const std::string& remedy) const {
    const std::int64_t p = peak();
    if (limit <= 0 || p <= limit) return;  // <= 0: no limit (the options' documented default)
    std::string detail = "held " + megabytesText(held_);
    for (const Stage& s : stages_) detail += ", " + s.name + " " + megabytesText(s.bytes);
    throw InputError(fileMessage(target, what + " needs about " + megabytesText(p) + " at its " + peakStage() + " stage (" + detail +
                                             "), more than the " + megabytesText(limit) + " allowed by --max-memory; " + remedy));
}

}  // namespace wavamr
