// encode streams .npy, .raw and HDF5 volumes by planes: the *.wlt.h5 it writes
// is the in-memory path's (--in-memory, the dense encoder) byte for byte, and
// so are the --check figures; its preflight refuses a limit below its
// prediction (exit 2, nothing written) and the prediction is the measured peak
// within 25%.
#include "sanitized.h"
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct EncodeStreamFixture : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_encstream_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }
    void makeVolumes(const std::string& sub, int nx, int ny, int nz) const {
        const std::string cmd = "/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/io/make_volumes.py " + p(sub) + " " +
                                std::to_string(nx) + " " + std::to_string(ny) + " " + std::to_string(nz);
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    static std::string slurp(const std::string& path) {
        std::ifstream f(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    }
    /// Encodes both ways; expects the same file bytes and the same figures.
    void expectSameBytes(const std::string& input, const std::string& options) {
        SCOPED_TRACE(input + " " + options);
        const RunResult s = runWavamr("encode " + input + " -o " + p("s.wlt.h5") + " --json --check " + options);
        ASSERT_EQ(s.status, 0) << s.err;
        const RunResult m = runWavamr("encode " + input + " -o " + p("m.wlt.h5") + " --json --check --in-memory " + options);
        ASSERT_EQ(m.status, 0) << m.err;
        const json js = json::parse(s.out), jm = json::parse(m.out);
        EXPECT_EQ(js["encode_path"], "stream");
        EXPECT_EQ(jm["encode_path"], "memory");
        const std::string a = slurp(p("s.wlt.h5")), b = slurp(p("m.wlt.h5"));
        EXPECT_FALSE(a.empty());
        EXPECT_TRUE(a == b) << "the *.wlt.h5 files differ";
        for (const char* k : {"max_error", "rms_error", "error_over_eps_norm", "points_kept", "details_per_level", "norm_value", "range"})
            EXPECT_EQ(js[k], jm[k]) << k;
        EXPECT_GT(js["points_kept"].get<long long>(), js["coarse_points"].get<long long>()) << "eps keeps no detail";
    }
};

}  // namespace

namespace {
/// Every plane layout of one volume (orders and boundaries taken in turn).
void layouts(EncodeStreamFixture& t, std::array<int, 3> n) {
    t.makeVolumes("v", n[0], n[1], n[2]);
    const std::string dims = " --dims " + std::to_string(n[0]) + "," + std::to_string(n[1]) + "," + std::to_string(n[2]);
    const std::vector<std::string> inputs = {
        t.p("v/f32.npy"), t.p("v/f64.npy"), t.p("v/u8.npy"), t.p("v/f32.raw") + dims + " --dtype float32",
        t.p("v/f64big.raw") + dims + " --dtype float64 --endian big", t.p("v/vol.h5") + ":/u", t.p("v/vol.h5") + ":/grp/c"};
    int turn = n[0];
    for (const std::string& in : inputs) {
        const int order = 2 + 2 * (turn % 3);
        const std::string periodic = turn % 2 ? " --periodic xz" : "";
        const std::string eps = in.find("u8") != std::string::npos ? "1e-2" : "1e-4";
        t.expectSameBytes(in, "--order " + std::to_string(order) + " --eps " + eps + periodic);
        ++turn;
    }
}
}  // namespace

TEST_F(EncodeStreamFixture, SameBytesAsTheInMemoryPathPadded37x29x31) { layouts(*this, {37, 29, 31}); }
TEST_F(EncodeStreamFixture, SameBytesAsTheInMemoryPathPadded65x33x17) { layouts(*this, {65, 33, 17}); }
TEST_F(EncodeStreamFixture, SameBytesAsTheInMemoryPathIn2D) { layouts(*this, {45, 38, 1}); }

TEST_F(EncodeStreamFixture, SameBytesAsTheInMemoryPathOverOrdersBoundedAndPeriodicInXZ) {
    makeVolumes("v", 65, 33, 17);
    for (int order : {2, 4, 6})
        for (const char* per : {"none", "xz"}) expectSameBytes(p("v/f32.npy"), "--order " + std::to_string(order) + " --eps 3e-4 --periodic " + per);
}

TEST_F(EncodeStreamFixture, SameBytesAsTheInMemoryPathPeriodicInYWithL2AndALevelCap) {
    makeVolumes("v", 65, 33, 17);
    for (int order : {2, 4, 6}) expectSameBytes(p("v/f32.npy"), "--order " + std::to_string(order) + " --eps 3e-4 --periodic y");
    expectSameBytes(p("v/f64.npy"), "--norm l2 --eps 1e-3 --levels 2");
}

TEST_F(EncodeStreamFixture, SameBytesAtOneAndTwoThreads) {
    makeVolumes("v", 65, 33, 17);
    for (const char* threads : {"1", "2"}) {
        const RunResult r = runWavamr("encode " + p("v/f32.npy") + " -o " + p(std::string("t") + threads + ".wlt.h5") +
                                      " --order 6 --eps 3e-4 --periodic xz --threads " + threads);
        ASSERT_EQ(r.status, 0) << r.err;
    }
    EXPECT_TRUE(slurp(p("t1.wlt.h5")) == slurp(p("t2.wlt.h5")));
}

TEST_F(EncodeStreamFixture, LayoutsReadWholeTakeTheInMemoryPath) {
    makeVolumes("v", 20, 12, 9);
    const RunResult r = runWavamr("encode " + p("v/fortran.npy") + " -o " + p("f.wlt.h5") + " --json --eps 1e-3");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["encode_path"], "memory");
    const RunResult c = runWavamr("encode " + p("v/f32.npy") + " -o " + p("c.wlt.h5") + " --json --eps 1e-3");
    ASSERT_EQ(c.status, 0) << c.err;
    EXPECT_TRUE(slurp(p("f.wlt.h5")) == slurp(p("c.wlt.h5"))) << "Fortran and C order give different fields";
}

TEST_F(EncodeStreamFixture, PreflightRefusesBelowThePredictionAndPredictsThePeak) {
    // 257^3 float32 (67 MB): the streamed encode predicts ~1/8 of the padded
    // points at 16 bytes, a few planes, and what is resident.
    const std::string cmd = "/usr/bin/python3 -c \"import numpy as np; n=257; x=np.linspace(0,1,n); "
                            "z,y,xx=np.meshgrid(x,x,x,indexing='ij'); "
                            "np.save('" + p("b.npy") + "', (np.sin(6*xx)*np.cos(3*y+z)+np.exp(-((xx-.7)**2+(y-.3)**2+(z-.6)**2)/.01)).astype('f4'))\"";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (const std::string& extra : {std::string(""), std::string(" --check")}) {
        SCOPED_TRACE(extra);
        const RunResult r = runWavamr("encode " + p("b.npy") + " -o " + p("out.wlt.h5") + " --eps 1e-3 --json" + extra);
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        ASSERT_EQ(j["encode_path"], "stream");
        const double predicted = j["predicted_peak_bytes"].get<double>(), peak = j["peak_rss_bytes"].get<double>();
        if (!wavamr::test::kSanitized) {  // the sanitizer's own memory is in the peak (tests/sanitized.h)
            EXPECT_LT(std::abs(predicted - peak), 0.25 * peak) << "predicted " << predicted << ", peak " << peak;
            EXPECT_LT(peak, 67e6 * 2) << "the streamed encode of a 67 MB input";
        }
        fs::remove(p("out.wlt.h5"));
        const RunResult below = runWavamr("encode " + p("b.npy") + " -o " + p("out.wlt.h5") + " --eps 1e-3" + extra +
                                          " --max-memory " + std::to_string((long long)(predicted * 0.9)));
        EXPECT_EQ(below.status, 2) << below.err;
        EXPECT_NE(below.err.find("needs about"), std::string::npos) << below.err;
        EXPECT_NE(below.err.find("allowed by --max-memory"), std::string::npos) << below.err;
        EXPECT_FALSE(fs::exists(p("out.wlt.h5")));
        const RunResult above = runWavamr("encode " + p("b.npy") + " -o " + p("out.wlt.h5") + " --eps 1e-3" + extra +
                                          " --max-memory " + std::to_string((long long)(predicted * 1.3)));
        EXPECT_EQ(above.status, 0) << above.err;
        EXPECT_TRUE(fs::exists(p("out.wlt.h5")));
        fs::remove(p("out.wlt.h5"));
    }
    // The in-memory path is refused before its read.
    const RunResult mem = runWavamr("encode " + p("b.npy") + " -o " + p("out.wlt.h5") + " --in-memory --max-memory 200M");
    EXPECT_EQ(mem.status, 2) << mem.err;
    EXPECT_NE(mem.err.find("drop --in-memory"), std::string::npos) << mem.err;
    EXPECT_FALSE(fs::exists(p("out.wlt.h5")));
}
