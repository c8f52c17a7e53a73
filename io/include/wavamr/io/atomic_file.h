#pragma once
/// @file atomic_file.h
/// Output files are written to a temporary name beside the target and renamed
/// when complete, so a failed run leaves no partial file behind.

#include <string>

namespace wavamr {

/// Checks that @p path can be written: its folder exists and it is not a folder.
/// @throws InputError naming the path otherwise.
void checkOutputPath(const std::string& path);

/// A temporary file beside the target; commit() renames it onto the target.
/// Destroyed without commit(), it removes the temporary file.
class AtomicOutput {
public:
    /// @throws InputError if the target's folder does not exist.
    explicit AtomicOutput(std::string target);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    /// Where to write (same folder as the target, so the rename is atomic).
    const std::string& tempPath() const { return temp_; }
    const std::string& target() const { return target_; }
    /// Renames the temporary file onto the target. @throws RuntimeError on failure.
    void commit();

private:
    std::string target_, temp_;
    bool committed_ = false;
};

/// Size of a file in bytes (0 if it does not exist).
long long fileBytes(const std::string& path);

/// Lower-case extension of @p path with the dot (".vtu"), "" if none.
std::string extensionOf(const std::string& path);

}  // namespace wavamr
