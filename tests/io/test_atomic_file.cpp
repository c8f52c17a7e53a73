// wavamr/atomic_file.h (core): outputs complete or absent (docs/reliability.md).
// Failed writes are simulated in a forked child under a file-size limit
// (RLIMIT_FSIZE, SIGXFSZ ignored): its writes past the limit fail with EFBIG.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <functional>

#include "io_test_util.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/pvd.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using wavamr::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

int leftovers(const ScratchDir& d) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(d.path())) n += e.path().filename().string().find(".tmp") != std::string::npos;
    return n;
}

/// Runs @p body in a child under a file-size limit of @p limit bytes; the
/// child exits 0 when body threw RuntimeError whose message contains
/// @p target and "File too large", 3 when it did not throw, 4 otherwise.
int failedWriteInChild(long long limit, const std::string& target, const std::function<void()>& body) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        const rlimit lim{rlim_t(limit), rlim_t(limit)};
        ::setrlimit(RLIMIT_FSIZE, &lim);
        ::signal(SIGXFSZ, SIG_IGN);
        int rc = 3;
        try {
            body();
        } catch (const RuntimeError& e) {
            const std::string m = e.what();
            rc = m.find(target) != std::string::npos && m.find("File too large") != std::string::npos ? 0 : 4;
            if (rc) std::fprintf(stderr, "message: %s\n", m.c_str());
        } catch (...) {
            rc = 4;
        }
        ::_exit(rc);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(AtomicFile, OutputThatIsAnInputIsRefused) {
    ScratchDir d("atomic");
    const std::string in = d.file("in.wlt.h5");
    test::writeText(in, "data");
    fs::create_hard_link(in, d.file("hard.bin"));
    fs::create_symlink(in, d.file("soft.bin"));
    fs::create_directories(d.file("sub"));
    EXPECT_THROW(checkNotAnInput(in, {in}), InputError);
    EXPECT_THROW(checkNotAnInput(d.file("sub/../in.wlt.h5"), {in}), InputError);
    EXPECT_THROW(checkNotAnInput(d.file("hard.bin"), {in}), InputError);
    EXPECT_THROW(checkNotAnInput(d.file("soft.bin"), {in}), InputError);
    EXPECT_THROW(checkNotAnInput(in, {d.file("soft.bin")}), InputError);
    EXPECT_THROW(checkNotAnInput(in, {"x.npy", in + ":/u"}), InputError);  // a dataset spec names its file
    try {
        checkNotAnInput(d.file("hard.bin"), {in}, "--diff");
        FAIL();
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("--diff"), std::string::npos) << m;
        EXPECT_NE(m.find(in), std::string::npos) << m;
    }
    EXPECT_NO_THROW(checkNotAnInput(d.file("other.vtu"), {in}));
    test::writeText(d.file("copy.bin"), "data");
    EXPECT_NO_THROW(checkNotAnInput(d.file("copy.bin"), {in}));  // same bytes, another file
    EXPECT_EQ(inputFileOf("a/b.h5:/grp/ds"), "a/b.h5");
    EXPECT_EQ(inputFileOf("a/b.hdf5:/ds"), "a/b.hdf5");
    EXPECT_EQ(inputFileOf("a/b.npy"), "a/b.npy");
}

TEST(AtomicFile, TemporariesGoUnlessCommittedAndStepsUnlessKept) {
    ScratchDir d("atomic");
    {
        AtomicOutput out(d.file("a.bin"));
        test::writeText(out.tempPath(), "x");
        EXPECT_EQ(leftovers(d), 1);
    }
    EXPECT_EQ(leftovers(d), 0);
    EXPECT_FALSE(fs::exists(d.file("a.bin")));
    {
        AtomicOutput out(d.file("b.bin"));
        test::writeText(out.tempPath(), "x");
        EXPECT_THROW(out.fail("boom"), RuntimeError);
        EXPECT_EQ(leftovers(d), 0);
    }
    {
        AtomicOutput out(d.file("c.bin"));
        test::writeText(out.tempPath(), "x");
        out.commit();
    }
    EXPECT_TRUE(fs::exists(d.file("c.bin")));
    { RemoveUnlessKept step(d.file("c.bin")); }
    EXPECT_FALSE(fs::exists(d.file("c.bin")));
    test::writeText(d.file("e.bin"), "x");
    {
        RemoveUnlessKept step(d.file("e.bin"));
        step.keep();
    }
    EXPECT_TRUE(fs::exists(d.file("e.bin")));
}

TEST(AtomicFile, FailedWritesNameTheFileAndTheCauseAndLeaveNothing) {
    ScratchDir d("atomic");
    const std::string raw = d.file("v.raw"), npy = d.file("v.npy"), pvd = d.file("s.pvd"), wlt = d.file("f.wlt.h5"), bin = d.file("c.bin");
    const std::vector<double> values(20000, 1.5);
    Volume vol;
    vol.dims = {21, 19, 17};
    vol.values.resize(21 * 19 * 17);
    for (int k = 0, t = 0; k < 17; ++k)
        for (int j = 0; j < 19; ++j)
            for (int i = 0; i < 21; ++i) vol.values[std::size_t(t++)] = std::sin(0.3 * i + 0.5 * j) * std::cos(0.2 * k);
    EncodeOptions eo;
    eo.eps = 1e-6;
    const WaveletField f = encode(vol, eo);
    EXPECT_EQ(failedWriteInChild(4096, bin, [&] {
                  CheckedFile c(bin, bin);
                  c.write(values.data(), values.size() * 8);
                  c.close();
              }),
              0);
    EXPECT_EQ(failedWriteInChild(4096, raw, [&] { writeRaw(raw, values, "float64"); }), 0);
    EXPECT_EQ(failedWriteInChild(4096, npy, [&] { writeNpy(npy, values, {20000, 1, 1}, true); }), 0);
    EXPECT_EQ(failedWriteInChild(4096, wlt, [&] { writeWaveletFile(wlt, f); }), 0);
    std::vector<std::pair<double, std::string>> steps;
    for (int i = 0; i < 400; ++i) steps.emplace_back(i, d.file("step_" + std::to_string(i) + ".vtu"));
    EXPECT_EQ(failedWriteInChild(4096, pvd, [&] { writePvdCollection(pvd, steps); }), 0);
    for (const std::string& p : {raw, npy, pvd, wlt}) EXPECT_FALSE(fs::exists(p)) << p;
    EXPECT_EQ(fs::file_size(bin), 4096u);  // CheckedFile alone is not atomic: cut at the limit, and it said so
    EXPECT_EQ(leftovers(d), 0);
    // Without the limit the same writes succeed.
    writeWaveletFile(wlt, f);
    EXPECT_EQ(readWaveletFile(wlt).detailCount(), f.detailCount());
}

TEST(AtomicFile, SigtermRemovesRegisteredTemporaries) {
    ScratchDir d("atomic");
    const pid_t pid = ::fork();
    if (pid == 0) {
        AtomicOutput out(d.file("x.bin"));
        test::writeText(out.tempPath(), "partial");
        RemoveUnlessKept step(d.file("step.bin"));
        test::writeText(d.file("step.bin"), "done");
        ::raise(SIGTERM);
        ::_exit(0);  // not reached
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
    EXPECT_EQ(leftovers(d), 0);
    EXPECT_FALSE(fs::exists(d.file("step.bin")));
    EXPECT_FALSE(fs::exists(d.file("x.bin")));
}
