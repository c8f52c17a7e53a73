#pragma once
/// @file process_memory.h
/// Memory as the kernel sees it (Linux /proc), for the figures and the
/// preflight of every job: the `wavamr` tool (pipeline/memory.h builds its
/// MemoryPlan on these), wavamr-mpi and the Python module. No library but libc.

#include <string>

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

}  // namespace wavamr
