#include "wavamr/io/atomic_file.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <random>
#include <system_error>

#include "wavamr/error.h"

namespace fs = std::filesystem;

namespace wavamr {

void checkOutputPath(const std::string& path) {
    if (path.empty()) throw InputError("no output path given");
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(fileMessage(path, "output folder '" + dir.string() + "' does not exist"));
    if (fs::is_directory(p, ec)) throw InputError(fileMessage(path, "output path is a folder"));
}

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
    checkOutputPath(target_);
    static std::atomic<unsigned> counter{0};
    const fs::path p(target_);
    // Same folder, hidden name, unique per process and call; keeps the extension
    // so that writers that dispatch on it (VTK, OpenVDB) still work.
    const std::string name = "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                             std::to_string(counter++) + p.extension().string();
    temp_ = (p.has_parent_path() ? p.parent_path() / name : fs::path(name)).string();
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) {
        std::error_code ec;
        fs::remove(temp_, ec);
    }
}

void AtomicOutput::commit() {
    std::error_code ec;
    if (!fs::exists(temp_, ec)) throw RuntimeError(fileMessage(target_, "the writer produced no file"));
    fs::rename(temp_, target_, ec);
    if (ec) throw RuntimeError(fileMessage(target_, "cannot rename the finished file into place: " + ec.message()));
    committed_ = true;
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
