#pragma once
/// @file error.h
/// Two error channels (STYLE.md 5): typed exceptions for bad input or I/O, and
/// WAVAMR_ASSERT for broken invariants (checked in debug builds only).

#include <cassert>
#include <stdexcept>
#include <string>

namespace wavamr {

/// Bad input: a file that is missing, truncated or foreign, a value out of range,
/// an option that makes no sense. The command line maps it to exit status 2.
/// The message names the file (where there is one) and what is wrong.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A failure while doing the work on valid input (disk full, out of memory in a
/// backend). The command line maps it to exit status 1.
class RuntimeError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Message helper: "FILE: WHAT", or just WHAT when there is no file.
inline std::string fileMessage(const std::string& file, const std::string& what) {
    return file.empty() ? what : file + ": " + what;
}

}  // namespace wavamr

#ifdef NDEBUG
#define WAVAMR_ASSERT(cond) ((void)0)
#else
#define WAVAMR_ASSERT(cond) assert(cond)
#endif
