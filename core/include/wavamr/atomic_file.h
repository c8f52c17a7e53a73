#pragma once
/// @file atomic_file.h
/// Output files are written to a temporary name beside the target and renamed
/// when complete, so a failed run leaves no partial file behind
/// (docs/reliability.md states what is guaranteed):
/// - every write is checked, and a failure is a RuntimeError naming the target
///   and the cause ("out.vtu: cannot write the file: File too large");
/// - the temporary is removed when the write fails, when the AtomicOutput is
///   destroyed without commit(), and on SIGINT, SIGTERM, SIGHUP and SIGQUIT
///   (installTemporaryCleanup, installed by the first AtomicOutput);
/// - no output may be one of the command's inputs (checkNotAnInput).

#include <cstddef>
#include <string>
#include <vector>

namespace wavamr {

/// Checks that @p path can be written: its folder exists and it is not a folder.
/// @throws InputError naming the path otherwise.
void checkOutputPath(const std::string& path);

/// The file an input argument names: "FILE.h5:/dataset" -> "FILE.h5", else the argument.
std::string inputFileOf(const std::string& input);

/// Refuses to write onto an input: @p output is the same path as one of
/// @p inputs (after resolving symbolic links and "..") or, where both exist,
/// the same file (device and inode: hard links, symbolic links).
/// Inputs may be dataset specs ("FILE.h5:/ds", see inputFileOf).
/// @param option how the output was given, for the message (e.g. "-o", "--diff")
/// @throws InputError naming the output and the input (exit status 2).
void checkNotAnInput(const std::string& output, const std::vector<std::string>& inputs, const std::string& option = "-o");

/// Installs, once per process, handlers for SIGINT, SIGTERM, SIGHUP and SIGQUIT
/// that remove every registered temporary (async-signal-safe: unlink only) and
/// then re-raise the signal with its default action. Signals that are ignored
/// when this is called (nohup) stay ignored. Called by AtomicOutput.
void installTemporaryCleanup();

/// A temporary file beside the target; commit() renames it onto the target.
/// Destroyed without commit(), it removes the temporary file. While it exists
/// the temporary is registered for removal on SIGINT/SIGTERM.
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
    /// Renames the temporary file onto the target. @throws RuntimeError on failure
    /// (the temporary is then removed).
    void commit();
    /// Removes the temporary now and throws RuntimeError(target: @p what).
    [[noreturn]] void fail(const std::string& what);

private:
    std::string target_, temp_;
    int slot_ = -1;
    bool committed_ = false;
};

/// A finished output that is removed again unless keep() is called: the steps
/// of a time series, all or nothing. Registered for removal on SIGINT/SIGTERM
/// like a temporary until keep() or destruction.
class RemoveUnlessKept {
public:
    explicit RemoveUnlessKept(std::string path);
    ~RemoveUnlessKept();
    RemoveUnlessKept(RemoveUnlessKept&& o) noexcept;
    RemoveUnlessKept(const RemoveUnlessKept&) = delete;
    RemoveUnlessKept& operator=(const RemoveUnlessKept&) = delete;
    RemoveUnlessKept& operator=(RemoveUnlessKept&&) = delete;
    void keep();

private:
    std::string path_;
    int slot_ = -1;
    bool kept_ = false;
};

/// A file written with checked POSIX writes, for the writers that produce the
/// bytes themselves (.npy, .raw, .pvd, .png, .htg from blocks). Every failed
/// or short write and a failed close throws RuntimeError naming @p shownAs and
/// the system's cause (strerror), e.g. "No space left on device".
class CheckedFile {
public:
    /// Creates (truncates) @p path. @param shownAs the name in messages (the target of an AtomicOutput).
    CheckedFile(const std::string& path, std::string shownAs);
    ~CheckedFile();
    CheckedFile(const CheckedFile&) = delete;
    CheckedFile& operator=(const CheckedFile&) = delete;
    /// Writes all @p n bytes (buffered; 1 MiB).
    void write(const void* data, std::size_t n);
    void write(const std::string& s) { write(s.data(), s.size()); }
    /// Flushes the buffer and closes the file, checking both.
    void close();

private:
    void flush();
    int fd_ = -1;
    std::string shownAs_;
    std::vector<char> buffer_;
    std::size_t used_ = 0;
};

/// "PATH: cannot write the file: CAUSE", CAUSE = strerror(@p err) (EIO when 0).
std::string writeFailureMessage(const std::string& path, int err);

/// Size of a file in bytes (0 if it does not exist).
long long fileBytes(const std::string& path);

/// Lower-case extension of @p path with the dot (".vtu"), "" if none.
std::string extensionOf(const std::string& path);

}  // namespace wavamr
