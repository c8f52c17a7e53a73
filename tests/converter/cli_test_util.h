#pragma once
// Runs the wavamr binary from tests and captures its output and exit status.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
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
/// @param fileSizeLimit where > 0, the child runs under RLIMIT_FSIZE of this
///        many bytes with SIGXFSZ ignored: its writes past it fail with EFBIG,
///        as on a full disk (set between fork and exec, so no root is needed).
/// A missing binary is a test failure, not a skip.
inline RunResult runWavamr(const std::string& args, long long fileSizeLimit = 0) {
    namespace fs = std::filesystem;
    if (!fs::exists(wavamrBinary())) {
        ADD_FAILURE() << "the wavamr executable is missing: '" << wavamrBinary() << "' (build the wavamr target)";
        return RunResult{};
    }
    static int counter = 0;
    const fs::path dir = fs::temp_directory_path();
    const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const std::string outFile = (dir / ("wavamr_out_" + tag)).string();
    const std::string errFile = (dir / ("wavamr_err_" + tag)).string();
    const std::string cmd = wavamrBinary() + " " + args + " >" + outFile + " 2>" + errFile;
    RunResult r;
    int raw = -1;
    if (fileSizeLimit <= 0) {
        raw = std::system(cmd.c_str());
    } else {
        const pid_t pid = ::fork();
        if (pid == 0) {
            const rlimit lim{rlim_t(fileSizeLimit), rlim_t(fileSizeLimit)};
            ::setrlimit(RLIMIT_FSIZE, &lim);
            ::signal(SIGXFSZ, SIG_IGN);
            ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
        if (pid > 0) ::waitpid(pid, &raw, 0);
    }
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
