#include "wavamr/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "wavamr/error.h"

namespace fs = std::filesystem;

namespace wavamr {

namespace {

// Paths the signal handler removes. Fixed storage, so that the handler only
// reads memory and calls unlink (async-signal-safe). A slot is claimed with a
// compare-exchange (0 free -> 1 filling), its path copied, then published (2).
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
struct Slot {
    std::atomic<int> state{0};
    char path[kPathMax];
};
Slot gSlots[kSlots];

int registerPath(const std::string& path) {
    if (path.size() + 1 > kPathMax) return -1;  // not registered: still removed by the destructor
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (gSlots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
            gSlots[i].state.store(2);
            return i;
        }
    }
    return -1;
}

void unregisterPath(int slot) {
    if (slot >= 0) gSlots[slot].state.store(0);
}

const int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

extern "C" void removeTemporariesAndReraise(int sig) {
    const int saved = errno;
    for (Slot& s : gSlots)
        if (s.state.load() == 2) ::unlink(s.path);
    errno = saved;
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    ::raise(sig);  // delivered when the handler returns (the signal is blocked in it)
}

}  // namespace

void installTemporaryCleanup() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : kSignals) {
            struct sigaction old {};
            if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;
            if (old.sa_handler != SIG_DFL) continue;  // someone else's handler: leave it
            struct sigaction sa {};
            sa.sa_handler = removeTemporariesAndReraise;
            sigemptyset(&sa.sa_mask);
            for (int other : kSignals) sigaddset(&sa.sa_mask, other);
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

void checkOutputPath(const std::string& path) {
    if (path.empty()) throw InputError("no output path given");
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(fileMessage(path, "output folder '" + dir.string() + "' does not exist"));
    if (fs::is_directory(p, ec)) throw InputError(fileMessage(path, "output path is a folder"));
}

std::string inputFileOf(const std::string& input) {
    for (const char* tag : {".h5:", ".hdf5:", ".H5:", ".HDF5:"}) {
        const auto at = input.find(tag);
        if (at != std::string::npos) return input.substr(0, at + std::strlen(tag) - 1);
    }
    return input;
}

void checkNotAnInput(const std::string& output, const std::vector<std::string>& inputs, const std::string& option) {
    if (output.empty()) return;
    std::error_code ec;
    const fs::path out = fs::weakly_canonical(fs::absolute(output, ec), ec);
    struct stat so {};
    const bool outExists = ::stat(output.c_str(), &so) == 0;
    for (const std::string& spec : inputs) {
        const std::string in = inputFileOf(spec);
        if (in.empty()) continue;
        std::error_code ec2;
        const fs::path ip = fs::weakly_canonical(fs::absolute(in, ec2), ec2);
        bool same = !ec && !ec2 && out == ip;
        struct stat si {};
        if (!same && outExists && ::stat(in.c_str(), &si) == 0) same = so.st_dev == si.st_dev && so.st_ino == si.st_ino;
        if (same)
            throw InputError(fileMessage(output, option + " names the input " + in +
                                                     (in == output ? "" : " (the same file)") + ": refusing to overwrite an input"));
    }
}

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
    checkOutputPath(target_);
    installTemporaryCleanup();
    static std::atomic<unsigned> counter{0};
    const fs::path p(target_);
    // Same folder, hidden name, unique per process and call; keeps the extension
    // so that writers that dispatch on it (VTK, OpenVDB) still work.
    const std::string name = "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                             std::to_string(counter++) + p.extension().string();
    temp_ = (p.has_parent_path() ? p.parent_path() / name : fs::path(name)).string();
    slot_ = registerPath(temp_);
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) ::unlink(temp_.c_str());
    unregisterPath(slot_);
}

void AtomicOutput::fail(const std::string& what) {
    ::unlink(temp_.c_str());
    throw RuntimeError(fileMessage(target_, what));
}

void AtomicOutput::commit() {
    struct stat st {};
    if (::stat(temp_.c_str(), &st) != 0) fail("the writer produced no file");
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
        const int err = errno;
        fail(std::string("cannot rename the finished file into place: ") + std::strerror(err));
    }
    committed_ = true;
    unregisterPath(slot_);
    slot_ = -1;
}

RemoveUnlessKept::RemoveUnlessKept(std::string path) : path_(std::move(path)) {
    installTemporaryCleanup();
    slot_ = registerPath(path_);
}
RemoveUnlessKept::RemoveUnlessKept(RemoveUnlessKept&& o) noexcept : path_(std::move(o.path_)), slot_(o.slot_), kept_(o.kept_) {
    o.slot_ = -1;
    o.kept_ = true;
}
RemoveUnlessKept::~RemoveUnlessKept() {
    if (!kept_) ::unlink(path_.c_str());
    unregisterPath(slot_);
}
void RemoveUnlessKept::keep() {
    kept_ = true;
    unregisterPath(slot_);
    slot_ = -1;
}

std::string writeFailureMessage(const std::string& path, int err) {
    return fileMessage(path, std::string("cannot write the file: ") + std::strerror(err ? err : EIO));
}

CheckedFile::CheckedFile(const std::string& path, std::string shownAs) : shownAs_(std::move(shownAs)), buffer_(std::size_t(1) << 20) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) {
        const int err = errno;
        throw RuntimeError(fileMessage(shownAs_, std::string("cannot create the file: ") + std::strerror(err)));
    }
}

CheckedFile::~CheckedFile() {
    if (fd_ >= 0) ::close(fd_);
}

void CheckedFile::flush() {
    std::size_t done = 0;
    while (done < used_) {
        const ssize_t n = ::write(fd_, buffer_.data() + done, used_ - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : ENOSPC;
            throw RuntimeError(writeFailureMessage(shownAs_, err));
        }
        done += std::size_t(n);
    }
    used_ = 0;
}

void CheckedFile::write(const void* data, std::size_t n) {
    if (fd_ < 0) throw RuntimeError(fileMessage(shownAs_, "write after close"));
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const std::size_t take = std::min(n, buffer_.size() - used_);
        std::memcpy(buffer_.data() + used_, p, take);
        used_ += take;
        p += take;
        n -= take;
        if (used_ == buffer_.size()) flush();
    }
}

void CheckedFile::close() {
    if (fd_ < 0) return;
    flush();
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw RuntimeError(writeFailureMessage(shownAs_, errno));
}

long long fileBytes(const std::string& path) {
    std::error_code ec;
    const auto n = fs::file_size(path, ec);
    return ec ? 0 : (long long)n;
}

std::string extensionOf(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

}  // namespace wavamr
