// Nothing lost (issue 15, docs/reliability.md): a write that fails exits 1
// with a message naming the file and the cause and leaves neither the file nor
// a temporary; no command writes onto one of its inputs; options out of range
// are refused with a message naming the option; the interrupt path leaves
// nothing; library messages stay out of stderr.
//
// Failed writes are simulated without root: the child runs under a file-size
// limit (RLIMIT_FSIZE, SIGXFSZ ignored), so its writes past the limit fail
// with EFBIG ("File too large") as they would with ENOSPC on a full disk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "wavamr/io/volume.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Reliability : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_rel_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }

    /// A smooth 33x29x31 volume (padded sizes) as float64 .npy.
    std::string volume(const std::string& name = "blob.npy", int n = 33) {
        const int nx = n, ny = n - 4 > 0 ? n - 4 : 1, nz = n - 2 > 0 ? n - 2 : 1;
        std::vector<double> v(std::size_t(nx) * ny * nz);
        std::size_t t = 0;
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i)
                    v[t++] = std::exp(-((i - 0.6 * nx) * (i - 0.6 * nx) + (j - 0.4 * ny) * (j - 0.4 * ny) + (k - 0.5 * nz) * (k - 0.5 * nz)) /
                                      (0.05 * nx * nx));
        wavamr::writeNpy(p(name), v, {nx, ny, nz}, true);
        return p(name);
    }
    /// The volume encoded (unlimited run).
    std::string field(const std::string& name = "blob.wlt.h5", int n = 33) {
        const std::string vol = volume(name + ".npy", n);
        const RunResult r = runWavamr("encode '" + vol + "' -o '" + p(name) + "' --eps 1e-3");
        EXPECT_EQ(r.status, 0) << r.err;
        return p(name);
    }
    /// Files in the folder, by name (to see that nothing was added).
    std::vector<std::string> listing() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
};

/// The contract of a failed write: exit 1, one message on stderr that names
/// the output and says why, no output and no temporary in the folder.
void expectFailedWrite(const RunResult& r, const std::string& output, const std::vector<std::string>& before,
                       const std::vector<std::string>& after, const std::string& what) {
    EXPECT_EQ(r.status, 1) << what << "\n" << r.err;
    EXPECT_NE(r.err.find(output), std::string::npos) << what << ": the message names the file\n" << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << what << ": the message gives the cause\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": one line, no library noise\n" << r.err;
    EXPECT_FALSE(fs::exists(output)) << what;
    EXPECT_EQ(before, after) << what << ": a file was left behind";
}

constexpr long long kLimit = 3000;  // bytes: every output below is larger

}  // namespace

/// Two shards of the output formats (each test under 10 s).
struct FullDisk : Reliability, ::testing::WithParamInterface<int> {};
INSTANTIATE_TEST_SUITE_P(Shards, FullDisk, ::testing::Range(0, 2));

TEST_P(FullDisk, EveryOutputFormatFailsCleanly) {
    const std::string vol = volume();
    const std::string f = field();
    const RunResult shell = runWavamr("sample wabbit-shell -o '" + p("shell.h5") + "' --level 3 --bs 8");
    ASSERT_EQ(shell.status, 0) << shell.err;
    struct Case {
        std::string args, output;
    };
    const std::vector<Case> cases = {
        {"encode '" + vol + "' -o '" + p("out.wlt.h5") + "' --eps 1e-4", p("out.wlt.h5")},
        {"encode '" + vol + "' -o '" + p("mem.wlt.h5") + "' --eps 1e-4 --in-memory", p("mem.wlt.h5")},
        {"sample gaussian --n 33 -o '" + p("s.wlt.h5") + "' --eps 1e-4", p("s.wlt.h5")},
        {"sample gaussian --n 33 -o '" + p("s.npy") + "'", p("s.npy")},
        {"sample gaussian --n 33 -o '" + p("s.raw") + "'", p("s.raw")},
        {"sample wabbit-shell -o '" + p("w.h5") + "' --level 3 --bs 8", p("w.h5")},
        {"decode '" + f + "' -o '" + p("d.npy") + "'", p("d.npy")},
        {"decode '" + f + "' -o '" + p("d1.npy") + "' --level 2", p("d1.npy")},
        {"convert '" + f + "' -o '" + p("o.vtu") + "'", p("o.vtu")},
        {"convert '" + f + "' -o '" + p("o.vtu") + "' --compression none", p("o.vtu")},
        {"convert '" + f + "' -o '" + p("o.vtk") + "'", p("o.vtk")},
        {"convert '" + f + "' -o '" + p("o.vtkhdf") + "'", p("o.vtkhdf")},
        {"convert '" + f + "' -o '" + p("n.vtkhdf") + "' --compression none", p("n.vtkhdf")},
        {"convert '" + f + "' -o '" + p("o.hdf5") + "'", p("o.hdf5")},
        {"convert '" + f + "' -o '" + p("o.vdb") + "'", p("o.vdb")},
        {"convert '" + f + "' -o '" + p("o1.vdb") + "' --vdb single --vdb-resolution 32", p("o1.vdb")},
        {"convert '" + f + "' -o '" + p("o.htg") + "'", p("o.htg")},
        {"convert '" + p("shell.h5") + "' -o '" + p("b.hdf5") + "' --via blocks", p("b.hdf5")},
        {"convert '" + p("shell.h5") + "' -o '" + p("b.vdb") + "' --via blocks", p("b.vdb")},
        {"convert '" + p("shell.h5") + "' -o '" + p("b.htg") + "' --via blocks", p("b.htg")},
        {"render '" + f + "' -o '" + p("r.png") + "' --size 128x128", p("r.png")},
    };
    for (std::size_t k = std::size_t(GetParam()); k < cases.size(); k += 2) {
        const Case& c = cases[k];
        const auto before = listing();
        const RunResult r = runWavamr(c.args, kLimit);
        expectFailedWrite(r, c.output, before, listing(), c.args);
    }
    if (GetParam() == 0) return;
    // compare --diff: a PNG of the difference.
    ASSERT_EQ(runWavamr("render '" + f + "' -o '" + p("a.png") + "' --size 96x96").status, 0);
    ASSERT_EQ(runWavamr("render '" + f + "' -o '" + p("b.png") + "' --size 96x96 --azimuth 30").status, 0);
    const auto before = listing();
    // (a difference image compresses well: a lower limit)
    const RunResult r = runWavamr("compare '" + p("a.png") + "' '" + p("b.png") + "' --diff '" + p("diff.png") + "'", 300);
    expectFailedWrite(r, p("diff.png"), before, listing(), "compare --diff");
    // Without the limit the same commands succeed (the limit is what failed).
    EXPECT_EQ(runWavamr("convert '" + f + "' -o '" + p("o.vdb") + "'").status, 0);
    EXPECT_TRUE(fs::exists(p("o.vdb")));
}

TEST_F(Reliability, ATimeSeriesIsAllOrNothing) {
    const std::string small = field("a.wlt.h5", 9), big = field("b.wlt.h5", 33);
    // The sizes of the two steps alone, to put the limit between them.
    ASSERT_EQ(runWavamr("convert '" + small + "' -o '" + p("small.vtu") + "'").status, 0);
    ASSERT_EQ(runWavamr("convert '" + big + "' -o '" + p("big.vtu") + "'").status, 0);
    const long long s = (long long)fs::file_size(p("small.vtu")), b = (long long)fs::file_size(p("big.vtu"));
    ASSERT_LT(2 * s, b);
    auto before = listing();
    RunResult r = runWavamr("convert '" + small + "' '" + big + "' -o '" + p("ts.vtu") + "'", (s + b) / 2);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("ts_1.vtu"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(p("ts_0.vtu"))) << "the first step stays only when every step is written";
    EXPECT_FALSE(fs::exists(p("ts.pvd")));
    EXPECT_EQ(before, listing());
    // A bad second input (exit 2) removes the first step too.
    {
        std::ofstream bad(p("bad.wlt.h5"), std::ios::binary);
        bad << "not an HDF5 file";
    }
    before = listing();
    r = runWavamr("convert '" + small + "' '" + p("bad.wlt.h5") + "' -o '" + p("ts.vtu") + "'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_FALSE(fs::exists(p("ts_0.vtu")));
    EXPECT_EQ(before, listing());
    // Both good: both steps and the collection.
    r = runWavamr("convert '" + small + "' '" + big + "' -o '" + p("ts.vtu") + "'");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(p("ts_0.vtu")) && fs::exists(p("ts_1.vtu")) && fs::exists(p("ts.pvd")));
}

TEST_F(Reliability, NoCommandWritesOntoItsInput) {
    const std::string vol = volume();
    const std::string f = field();
    const std::string original = readFileBytes(f);
    fs::create_hard_link(f, p("hard.wlt.h5"));
    fs::create_symlink(f, p("soft.wlt.h5"));
    fs::create_symlink(f, p("soft.npy"));
    fs::create_symlink(f, p("soft.png"));
    ASSERT_EQ(runWavamr("render '" + f + "' -o '" + p("a.png") + "' --size 32x32").status, 0);
    ASSERT_EQ(runWavamr("render '" + f + "' -o '" + p("b.png") + "' --size 32x32 --azimuth 40").status, 0);
    const std::string a = readFileBytes(p("a.png")), b = readFileBytes(p("b.png"));
    const std::vector<std::string> cases = {
        "convert '" + f + "' -o '" + f + "' --format chombo",
        "convert '" + f + "' -o '" + f + "' --format vdb",
        "convert '" + f + "' -o '" + f + "' --format htg",
        "convert '" + f + "' -o '" + p("hard.wlt.h5") + "' --format chombo",
        "convert '" + f + "' -o '" + p("soft.wlt.h5") + "' --format vdb",
        "convert '" + f + "' -o '" + dir.string() + "/../" + dir.filename().string() + "/blob.wlt.h5' --format htg",
        "encode '" + f + "' -o '" + f + "'",
        "encode '" + f + "' -o '" + p("hard.wlt.h5") + "'",
        "decode '" + f + "' -o '" + p("soft.npy") + "'",
        "render '" + f + "' -o '" + p("soft.png") + "'",
        "compare '" + p("a.png") + "' '" + p("b.png") + "' --diff '" + p("b.png") + "'",
        "compare '" + p("a.png") + "' '" + p("b.png") + "' --diff '" + p("a.png") + "'",
        "report '" + f + "' -o '" + f + "'",
    };
    for (const std::string& c : cases) {
        const auto before = listing();
        const RunResult r = runWavamr(c);
        EXPECT_EQ(r.status, 2) << c << "\n" << r.err;
        EXPECT_TRUE(r.err.find("input") != std::string::npos || r.err.find("not a folder") != std::string::npos) << c << "\n" << r.err;
        EXPECT_EQ(before, listing()) << c;
        EXPECT_EQ(readFileBytes(f), original) << c << ": the input changed";
    }
    EXPECT_EQ(readFileBytes(p("a.png")), a);
    EXPECT_EQ(readFileBytes(p("b.png")), b);
    // Time series: a step's output named like an input.
    // (a wavelet file is known by its content: ts_0.hdf5 is one, and step 0 of ts.hdf5 would be it)
    fs::copy_file(f, p("ts_0.hdf5"));
    const std::string ts0 = readFileBytes(p("ts_0.hdf5"));
    RunResult r = runWavamr("convert '" + p("ts_0.hdf5") + "' '" + f + "' -o '" + p("ts.hdf5") + "'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("input"), std::string::npos) << r.err;
    EXPECT_EQ(readFileBytes(p("ts_0.hdf5")), ts0);
    // A different output beside them is fine.
    r = runWavamr("convert '" + f + "' -o '" + p("fine.hdf5") + "'");
    EXPECT_EQ(r.status, 0) << r.err;
}

/// Three shards of the option cases (each test under 10 s).
struct OptionRanges : Reliability, ::testing::WithParamInterface<int> {};
INSTANTIATE_TEST_SUITE_P(Shards, OptionRanges, ::testing::Range(0, 3));

TEST_P(OptionRanges, OutOfRangeIsRefusedByName) {
    const std::string vol = volume();
    const std::string f = field();
    const std::string out = " -o '" + p("x.wlt.h5") + "'";
    struct Case {
        std::string args, option;
    };
    const std::vector<Case> cases = {
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --threads -1", "--threads"},
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --threads nan", "--threads"},
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --max-memory 1e30", "--max-memory"},
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --max-memory -5", "--max-memory"},
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --eps nan", "--eps"},
        {"convert '" + f + "' -o '" + p("x.vtu") + "' --eps 2", "--eps"},
        {"convert '" + f + "' -o '" + p("x.hdf5") + "' --box-efficiency 0", "--box-efficiency"},
        {"convert '" + f + "' -o '" + p("x.hdf5") + "' --box-efficiency nan", "--box-efficiency"},
        {"convert '" + f + "' -o '" + p("x.vdb") + "' --vdb single --vdb-resolution 0", "--vdb-resolution"},
        {"convert '" + f + "' -o '" + p("x.vdb") + "' --vdb single --vdb-threshold inf", "--vdb-threshold"},
        {"convert '" + vol + "' -o '" + p("x.vtu") + "' --levels -1", "--levels"},
        {"convert '" + vol + "' -o '" + p("x.vtu") + "' --periodic xxxx", "--periodic"},
        {"encode '" + vol + "'" + out + " --levels -1", "--levels"},
        {"encode '" + vol + "'" + out + " --levels 0", "--levels"},
        {"encode '" + vol + "'" + out + " --periodic xxxx", "--periodic"},
        {"encode '" + vol + "'" + out + " --periodic q", "--periodic"},
        {"encode '" + vol + "'" + out + " --eps inf", "--eps"},
        {"encode '" + vol + "'" + out + " --norm l3", "--norm"},
        {"encode '" + vol + "'" + out + " --max-memory 1e30", "--max-memory"},
        {"decode '" + f + "' -o '" + p("x.npy") + "' --level -1", "--level"},
        {"sample hydrogen --n 17" + out + " --box 0", "--box"},
        {"sample hydrogen --n 17" + out + " --box -1", "--box"},
        {"sample hydrogen --n 17" + out + " --box nan", "--box"},
        {"sample gaussian --n 17" + out + " --width 0", "--width"},
        {"sample gaussian --n 17" + out + " --eps nan", "--eps"},
        {"sample convection --n 17" + out + " --edge-width -1", "--edge-width"},
        {"sample wabbit-shell -o '" + p("w.h5") + "' --radius nan", "--radius"},
        {"render '" + f + "' -o '" + p("x.png") + "' --step 1e-9", "--step"},
        {"render '" + f + "' -o '" + p("x.png") + "' --step nan", "--step"},
        {"render '" + f + "' -o '" + p("x.png") + "' --zoom nan", "--zoom"},
        {"render '" + f + "' -o '" + p("x.png") + "' --view-angle 0", "--view-angle"},
        {"render '" + f + "' -o '" + p("x.png") + "' --density inf", "--density"},
        {"render '" + f + "' -o '" + p("x.png") + "' --azimuth nan", "--azimuth"},
        {"render '" + f + "' -o '" + p("x.png") + "' --min-transmittance -0.5", "--min-transmittance"},
        {"render '" + f + "' -o '" + p("x.png") + "' --coarse 0", "--coarse"},
        {"render '" + f + "' -o '" + p("x.png") + "' --scaling-cutoff nan", "--scaling-cutoff"},
        {"compare '" + f + "' '" + f + "' --threshold nan", "--threshold"},
        {"report '" + vol + "' -o '" + p("rep") + "' --budget 0", "--budget"},
        {"report '" + vol + "' -o '" + p("rep") + "' --order 3", "--order"},
        {"report '" + vol + "' -o '" + p("rep") + "' --eps 1e-3,abc", "--eps"},
        {"report '" + vol + "' -o '" + p("rep") + "' --size 0x40", "--size"},
        {"report '" + vol + "' -o '" + p("rep") + "' --formats tetra,vtx", "--formats"},
        {"report '" + vol + "' -o '" + p("rep") + "' --renderers wavelet,raytrace", "--renderers"},
        {"sample gaussian --n 17 -o '" + p("t.wlt.h5") + "' --sparse --refine-factor nan", "--refine-factor"},
    };
    for (std::size_t k = std::size_t(GetParam()); k < cases.size(); k += 3) {
        const Case& c = cases[k];
        const auto before = listing();
        const RunResult r = runWavamr(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << ": the message names the option\n" << r.err;
        EXPECT_EQ(before, listing()) << c.args;
    }
    // The bounds themselves are accepted.
    if (GetParam() == 0) {
        EXPECT_EQ(runWavamr("render '" + f + "' -o '" + p("ok.png") + "' --size 16x16 --step 0.001 --threads 1").status, 0);
    }
}

TEST_F(Reliability, EncodeRefusesValuesWhoseDetailsOverflow) {
    // Finite float64 samples near the top of the range: a prediction sums
    // several of them, so the details are infinite.
    std::vector<double> v(17 * 17 * 17);
    for (std::size_t t = 0; t < v.size(); ++t) v[t] = (t % 2 ? 1.7e308 : -1.7e308);
    wavamr::writeNpy(p("huge.npy"), v, {17, 17, 17}, true);
    for (const std::string extra : {"", " --in-memory"}) {
        const auto before = listing();
        const RunResult r = runWavamr("encode '" + p("huge.npy") + "' -o '" + p("huge.wlt.h5") + "'" + extra);
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find(p("huge.npy")), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("too large"), std::string::npos) << r.err;
        EXPECT_EQ(before, listing());
    }
    const RunResult c = runWavamr("convert '" + p("huge.npy") + "' -o '" + p("huge.vtu") + "'");
    EXPECT_EQ(c.status, 2) << c.err;
    EXPECT_FALSE(fs::exists(p("huge.vtu")));
    // Values that fit (1e300) still encode, and decode back.
    for (double& x : v) x *= 1e300 / 1.7e308;
    wavamr::writeNpy(p("big.npy"), v, {17, 17, 17}, true);
    ASSERT_EQ(runWavamr("encode '" + p("big.npy") + "' -o '" + p("big.wlt.h5") + "'").status, 0);
    EXPECT_EQ(runWavamr("decode '" + p("big.wlt.h5") + "' -o '" + p("big_back.npy") + "'").status, 0);
}

TEST_F(Reliability, TheInterruptPathExitsOneAndLeavesNothing) {
    const std::string vol = volume();
    // The progress callback asks to stop (WAVAMR_TEST_STOP_AT_PERCENT): the
    // library throws "interrupted" from inside the work.
    for (const std::string& c : {"encode '" + vol + "' -o '" + p("i.wlt.h5") + "'",
                                 "encode '" + vol + "' -o '" + p("i.wlt.h5") + "' --in-memory",
                                 "convert '" + vol + "' -o '" + p("i.vtu") + "'"}) {
        const RunResult s = [&] {
            ::setenv("WAVAMR_TEST_STOP_AT_PERCENT", "5", 1);
            RunResult x = runWavamr(c);
            ::unsetenv("WAVAMR_TEST_STOP_AT_PERCENT");
            return x;
        }();
        EXPECT_EQ(s.status, 1) << c << "\n" << s.err;
        EXPECT_NE(s.err.find("interrupted"), std::string::npos) << c << "\n" << s.err;
        EXPECT_FALSE(fs::exists(p("i.wlt.h5")) || fs::exists(p("i.vtu"))) << c;
        EXPECT_EQ(temporaryFilesIn(dir), 0) << c;
        fs::remove(p("i.wlt.h5"));
        fs::remove(p("i.vtu"));
    }
}

TEST_F(Reliability, SigtermRemovesTheTemporaries) {
    // A WABBIT shell is computed batch by batch while its file is written, so
    // its temporary exists for most of the run: SIGTERM then, and neither the
    // temporary nor the target stays.
    const std::string out = p("shell.h5");
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execl(wavamrBinary().c_str(), "wavamr", "sample", "wabbit-shell", "-o", out.c_str(), "--level", "6", "--bs", "16",
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    bool seen = false;
    for (int i = 0; i < 4000 && !seen; ++i) {
        seen = temporaryFilesIn(dir) > 0;
        if (!seen) ::usleep(2000);
    }
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(seen) << "the temporary never appeared";
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) GTEST_SKIP() << "the sample finished before the signal arrived";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
    EXPECT_EQ(temporaryFilesIn(dir), 0);
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(Reliability, LibraryMessagesStayOutOfStderr) {
    // A broken .vtu for check and a broken .vti for info: VTK's readers would
    // print errors and vtkInformation dumps; only our one line reaches stderr.
    {
        std::ofstream(p("bad.vtu")) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\">\n"
                                       "<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\"><Points>"
                                       "<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0</DataArray>"
                                       "</Points></Piece></UnstructuredGrid></VTKFile>\n";
        std::ofstream(p("bad.vti")) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 3 0 3 0 3\">";
    }
    for (const std::string& c : {"check '" + p("bad.vtu") + "'", "info '" + p("bad.vti") + "'",
                                 "encode '" + p("bad.vti") + "' -o '" + p("x.wlt.h5") + "'"}) {
        const RunResult r = runWavamr(c);
        EXPECT_EQ(r.status, 2) << c << "\n" << r.err;
        EXPECT_EQ(r.err.rfind("wavamr: ", 0), 0u) << c << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c << ": library output on stderr\n" << r.err;
        EXPECT_EQ(r.err.find("vtkInformation"), std::string::npos) << c;
    }
}
