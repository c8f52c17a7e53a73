#pragma once
// Runs the wavamr binary from tests and captures its output and exit status.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_env.h"

struct RunResult {
    int status = -1;
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

inline std::string wavamrBinary() { return wavamr::test::binary(); }

/// The bytes of file @p path ("" when it cannot be read).
inline std::string readFileBytes(const std::string& path) {
    std::string s;
    if (FILE* f = std::fopen(path.c_str(), "rb")) {
        char buf[4096];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
        std::fclose(f);
    }
    return s;
}

/// Runs `wavamr ARGS` through the shell; stdout and stderr captured apart.
inline RunResult runWavamr(const std::string& args) {
    namespace fs = std::filesystem;
    static int counter = 0;
    const fs::path dir = fs::temp_directory_path();
    const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const std::string outFile = (dir / ("wavamr_out_" + tag)).string();
    const std::string errFile = (dir / ("wavamr_err_" + tag)).string();
    const std::string cmd = wavamrBinary() + " " + args + " >" + outFile + " 2>" + errFile;
    RunResult r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = readFileBytes(outFile);
    r.err = readFileBytes(errFile);
    fs::remove(outFile);
    fs::remove(errFile);
    return r;
}

/// Files in a folder whose name contains ".tmp" (left-over temporaries).
inline int temporaryFilesIn(const std::filesystem::path& dir) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp") != std::string::npos) ++n;
    return n;
}
