#pragma once
// Helpers of the io tests: scratch folders, running the real readers' Python
// (/usr/bin/python3) and the wavamr tool, reading whole files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "wavamr/error.h"

namespace wavamr::test {

/// A fresh folder under the system temp dir, removed at the end of the test.
class ScratchDir {
public:
    explicit ScratchDir(const std::string& tag) {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = std::filesystem::temp_directory_path() /
                ("wavamr_" + tag + "_" + (info ? std::string(info->name()) : "x") + "_" + std::to_string(::getpid()));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~ScratchDir() { std::filesystem::remove_all(path_); }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    const std::filesystem::path& path() const { return path_; }
private:
    std::filesystem::path path_;
};

inline void writeText(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
}

inline void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes, bool append = false) {
    std::ofstream f(path, std::ios::binary | (append ? std::ios::app : std::ios::trunc));
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

inline std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Runs a shell command, returns its exit status; stdout+stderr into @p output.
inline int runCommand(const std::string& command, std::string* output = nullptr) {
    const std::string log = std::filesystem::temp_directory_path() / ("wavamr_cmd_" + std::to_string(::getpid()) + ".log");
    const int rc = std::system((command + " > '" + log + "' 2>&1").c_str());
    if (output) *output = readText(log);
    std::filesystem::remove(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// The Debian interpreter that has numpy, h5py and vtk; "" if missing.
inline std::string debianPython() {
    return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "";
}

/// Runs a Python script with the Debian interpreter; fails the test on error.
inline void runPython(const ScratchDir& dir, const std::string& script) {
    const std::string py = dir.file("script.py");
    writeText(py, script);
    std::string out;
    const int rc = runCommand("/usr/bin/python3 '" + py + "'", &out);
    ASSERT_EQ(rc, 0) << "python failed:\n" << out;
}

/// An environment variable, else the value CMake compiled in (see tests/CMakeLists.txt).
inline std::string testSetting(const char* name, const char* compiledIn) {
    const char* v = std::getenv(name);
    return v && *v ? v : compiledIn;
}

inline std::string wavamrBinary() {
#ifdef WAVAMR_TEST_BINARY
    return testSetting("WAVAMR_BINARY", WAVAMR_TEST_BINARY);
#else
    return testSetting("WAVAMR_BINARY", "");
#endif
}

/// The shared sample data folder, or "" when it is missing.
inline std::string sharedVolumes() {
#ifdef WAVAMR_TEST_SHARED_DATA
    const std::string d = testSetting("WAVAMR_SHARED_DATA", WAVAMR_TEST_SHARED_DATA);
#else
    const std::string d = testSetting("WAVAMR_SHARED_DATA", "");
#endif
    if (d.empty()) return "";
    const std::filesystem::path p = std::filesystem::path(d) / "volumes";
    return std::filesystem::is_directory(p) ? p.string() : "";
}

/// Runs f and returns the InputError message; fails if it does not throw one.
inline std::string inputErrorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
        return "";
    }
    ADD_FAILURE() << "expected InputError, nothing was thrown";
    return "";
}

}  // namespace wavamr::test
