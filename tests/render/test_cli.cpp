// The render and compare commands through the real executable.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "render_test_util.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;
    std::string out;
};

const char* binary() {
    const char* env = std::getenv("WAVAMR_BINARY");
    return env ? env : WAVAMR_BINARY_PATH;
}

Result run(const std::string& args) {
    const char* bin = binary();
    Result r;
    if (!bin) return r;
    const std::string cmd = std::string(bin) + " " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

class RenderCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = fs::path(::testing::TempDir()) / "wavamr_render_cli";
        fs::create_directories(dir_);
        const Volume v = test::sampleVolume({33, 33, 33}, [](double x, double y, double z) { return test::blobs(x, y, z, 32); });
        writeNpy(path("blobs.npy"), v.values, v.dims, true);
        EncodeOptions eo;
        eo.eps = 3e-3;
        writeWaveletFile(path("blobs.wlt.h5"), encode(v, eo));
    }
    static std::string path(const std::string& name) { return (dir_ / name).string(); }
    void SetUp() override {
        if (!fs::exists(binary())) GTEST_FAIL() << "the wavamr executable is not built: " << binary() << " (build the wavamr target)";
    }
    static fs::path dir_;
};
fs::path RenderCli::dir_;

}  // namespace

TEST_F(RenderCli, JsonFiguresOfBothMethods) {
    const Result w = run("render " + path("blobs.wlt.h5") + " -o " + path("w.png") + " --size 64x48 --coarse 9 --json");
    ASSERT_EQ(w.code, 0);
    const auto j = nlohmann::json::parse(w.out);
    for (const char* key : {"seconds", "rays", "samples", "wavelets_summed", "coarse_level", "wavelet_nodes", "samples_per_ray"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["method"], "wavelet");
    EXPECT_GT(j["rays"].get<long>(), 100);
    EXPECT_GT(j["samples"].get<long>(), j["rays"].get<long>());
    EXPECT_GT(j["wavelets_summed"].get<long>(), 0);
    EXPECT_EQ(j["width"], 64);
    EXPECT_EQ(j["height"], 48);
    const Result u = run("render " + path("blobs.npy") + " -o " + path("u.png") + " --size 64x48 --json");
    ASSERT_EQ(u.code, 0);
    EXPECT_EQ(nlohmann::json::parse(u.out)["method"], "uniform");
    // The decoded field through the uniform path, and the comparison.
    ASSERT_EQ(run("render " + path("blobs.wlt.h5") + " --method uniform -o " + path("d.png") + " --size 64x48").code, 0);
    const Result c = run("compare " + path("u.png") + " " + path("w.png") + " --diff " + path("diff.png") + " --json");
    ASSERT_EQ(c.code, 0);
    const auto m = nlohmann::json::parse(c.out);
    EXPECT_GT(m["psnr_db"].get<double>(), 35);
    EXPECT_GT(m["ssim"].get<double>(), 0.95);
    EXPECT_TRUE(fs::exists(path("diff.png")));
    const Result same = run("compare " + path("u.png") + " " + path("u.png") + " --json");
    ASSERT_EQ(same.code, 0);
    const auto s = nlohmann::json::parse(same.out);
    EXPECT_TRUE(s["psnr_db"].is_null());
    EXPECT_EQ(s["rmse"], 0.0);
    EXPECT_EQ(s["identical"], true);
}

// Identical PNG bytes for 1 and 2 threads, both methods, cutoffs and screen space too.
TEST_F(RenderCli, SameBytesForOneAndTwoThreads) {
    const std::string variants[] = {
        path("blobs.wlt.h5") + " --coarse 9",
        path("blobs.wlt.h5") + " --coarse 5 --scaling-cutoff 1 --wavelet-cutoff 2 --screen-space --projection orthographic",
        path("blobs.npy") + " --azimuth 40 --elevation -20 --zoom 1.5 --alpha",
    };
    for (const std::string& v : variants) {
        ASSERT_EQ(run("render " + v + " -o " + path("t1.png") + " --size 61x47 --threads 1").code, 0) << v;
        ASSERT_EQ(run("render " + v + " -o " + path("t2.png") + " --size 61x47 --threads 2").code, 0) << v;
        EXPECT_EQ(readBytes(path("t1.png")), readBytes(path("t2.png"))) << v;
    }
}

TEST_F(RenderCli, BadInputExitsTwoAndWritesNothing) {
    std::ofstream(path("bad_syntax.json")) << "{\"colors\": [[0, 0, 0, 0]], ";
    std::ofstream(path("bad_range.json")) << R"({"range": [0, 1], "colors": [[0, 0, 2, 0]], "opacity": [[0, 1]]})";
    std::ofstream(path("bad_alpha.json")) << R"({"colors": [[0, 0, 0, 0]], "opacity": [[0, -3]]})";
    const std::string field = path("blobs.wlt.h5"), vol = path("blobs.npy");
    const std::string cases[] = {
        field + " --method spectral",
        vol + " --method wavelet",
        vol + " --method amr",  // the AMR method needs a wavelet field
        field + " --tf " + path("bad_syntax.json"),
        field + " --tf " + path("bad_range.json"),
        field + " --tf " + path("bad_alpha.json"),
        field + " --tf nosuchpreset",
        field + " --size 0x100",
        field + " --size 100x0",
        field + " --size 16385x10",
        field + " --size 10x99999",
        field + " --size wide",
        field + " --projection fisheye",
        field + " --zoom 0",
        field + " --background 1,2",
        field + " --range 5,1",
        field + " --scaling-cutoff -1",
        path("missing.wlt.h5"),
    };
    for (const std::string& c : cases) {
        fs::remove(path("never.png"));
        EXPECT_EQ(run("render " + c + " -o " + path("never.png") + " --size 8x8").code, 2) << c;
        EXPECT_FALSE(fs::exists(path("never.png"))) << c;
    }
    EXPECT_EQ(run("render " + field + " -o " + path("x.jpg")).code, 2);
    EXPECT_EQ(run("render " + field + " -o /nonexistent/dir/x.png").code, 2);
    // compare: sizes differ, not a PNG, missing file.
    ASSERT_EQ(run("render " + field + " -o " + path("s1.png") + " --size 8x8").code, 0);
    ASSERT_EQ(run("render " + field + " -o " + path("s2.png") + " --size 9x8").code, 0);
    EXPECT_EQ(run("compare " + path("s1.png") + " " + path("s2.png")).code, 2);
    EXPECT_EQ(run("compare " + path("s1.png") + " " + path("bad_range.json")).code, 2);
    EXPECT_EQ(run("compare " + path("s1.png") + " " + path("nope.png")).code, 2);
    EXPECT_EQ(run("compare " + path("s1.png") + " " + path("s1.png") + " --threshold 300").code, 2);
}
