// The command-line contract of encode / decode / info: figures, exit codes,
// messages that name the file, no partial output, thread-count independence.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "wavamr/io/volume.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
struct CliFixture : ::testing::Test {
    fs::path dir;
    std::string volume;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_cli_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
        volume = (dir / "blob.npy").string();
        std::vector<double> v(40 * 30 * 20);
        std::size_t t = 0;
        for (int k = 0; k < 20; ++k)
            for (int j = 0; j < 30; ++j)
                for (int i = 0; i < 40; ++i)
                    v[t++] = std::exp(-((i - 25.0) * (i - 25.0) + (j - 10.0) * (j - 10.0) + (k - 8.0) * (k - 8.0)) / 20.0);
        wavamr::writeNpy(volume, v, {40, 30, 20}, true);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }
};
}  // namespace

TEST_F(CliFixture, EncodeInfoDecodeRoundTripReportsTheContractFigures) {
    RunResult enc = runWavamr("encode " + volume + " -o " + p("f.wlt.h5") + " --eps 1e-3 --check --json");
    ASSERT_EQ(enc.status, 0) << enc.err;
    const json e = json::parse(enc.out);
    EXPECT_LE(e["error_over_eps_norm"].get<double>(), 5.0);
    RunResult info = runWavamr("info " + p("f.wlt.h5") + " --json");
    ASSERT_EQ(info.status, 0) << info.err;
    const json j = json::parse(info.out);
    for (const char* key : {"dims", "order", "levels", "eps", "norm", "points_total", "points_kept", "sigma", "bytes"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["dims"], json({40, 30, 20}));
    EXPECT_EQ(j["points_total"].get<long long>(), 40 * 30 * 20);
    EXPECT_NEAR(j["sigma"].get<double>(), j["points_kept"].get<double>() / 24000.0, 1e-15);
    EXPECT_EQ(j["bytes"].get<long long>(), (long long)fs::file_size(p("f.wlt.h5")));
    RunResult dec = runWavamr("decode " + p("f.wlt.h5") + " -o " + p("back.npy") + " --dtype float64");
    ASSERT_EQ(dec.status, 0) << dec.err;
    const wavamr::Volume a = wavamr::readVolume(volume), b = wavamr::readVolume(p("back.npy"));
    ASSERT_EQ(a.dims, b.dims);
    double err = 0;
    for (std::size_t t = 0; t < a.values.size(); ++t) err = std::max(err, std::abs(a.values[t] - b.values[t]));
    EXPECT_NEAR(err, e["max_error"].get<double>(), 1e-12);
    EXPECT_LE(err, 5 * 1e-3);
    // A coarser level decodes onto that level's grid.
    RunResult dec1 = runWavamr("decode " + p("f.wlt.h5") + " -o " + p("l1.npy") + " --level 1 --json");
    ASSERT_EQ(dec1.status, 0) << dec1.err;
    EXPECT_LT(json::parse(dec1.out)["shape"][0].get<int>(), 40);
}

TEST_F(CliFixture, ResultsDoNotDependOnTheThreadCount) {
    ASSERT_EQ(runWavamr("encode " + volume + " -o " + p("t1.wlt.h5") + " --threads 1").status, 0);
    ASSERT_EQ(runWavamr("encode " + volume + " -o " + p("t2.wlt.h5") + " --threads 2").status, 0);
    ASSERT_EQ(runWavamr("decode " + p("t1.wlt.h5") + " -o " + p("d1.npy") + " --threads 1").status, 0);
    ASSERT_EQ(runWavamr("decode " + p("t1.wlt.h5") + " -o " + p("d2.npy") + " --threads 2").status, 0);
    auto bytes = [](const std::string& f) {
        std::ifstream in(f, std::ios::binary);
        return std::string((std::istreambuf_iterator<char>(in)), {});
    };
    // HDF5 files carry no timestamps by default: identical bytes.
    EXPECT_EQ(bytes(p("t1.wlt.h5")), bytes(p("t2.wlt.h5")));
    EXPECT_EQ(bytes(p("d1.npy")), bytes(p("d2.npy")));
}

TEST_F(CliFixture, BadInputExitsTwoNamingTheFileAndLeavesNoOutput) {
    struct Case {
        std::string args, needle;
    };
    // A NaN volume, a truncated npy, a zero-size axis.
    {
        std::vector<double> v(27, 1.0);
        v[13] = std::nan("");
        wavamr::writeNpy(p("nan.npy"), v, {3, 3, 3}, true);
        std::ifstream in(volume, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(p("trunc.npy"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() - 100));
        std::ofstream(p("zero.npy"), std::ios::binary)
            << std::string("\x93NUMPY\x01\x00", 8) << char(118) << char(0)
            << "{'descr': '<f8', 'fortran_order': False, 'shape': (0, 4), }" + std::string(58, ' ') + "\n";
    }
    const std::vector<Case> cases = {
        {"encode " + p("missing.npy") + " -o " + p("o.wlt.h5"), "missing.npy"},
        {"encode " + p("nan.npy") + " -o " + p("o.wlt.h5"), "NaN"},
        {"encode " + p("trunc.npy") + " -o " + p("o.wlt.h5"), "truncated"},
        {"encode " + p("zero.npy") + " -o " + p("o.wlt.h5"), "zero-size"},
        {"encode " + volume + " -o " + p("o.wlt.h5") + " --eps 0", "eps"},
        {"encode " + volume + " -o " + p("o.wlt.h5") + " --eps nan", "eps"},
        {"encode " + volume + " -o " + p("o.vtu"), "wlt.h5"},
        {"encode " + volume + " -o " + p("nofolder/o.wlt.h5"), "does not exist"},
        {"encode " + volume + " -o " + p("o.wlt.h5") + " --order 3", "order"},
        {"decode " + volume + " -o " + p("o.npy"), "blob.npy"},
        {"decode " + p("missing.wlt.h5") + " -o " + p("o.npy"), "missing.wlt.h5"},
        {"info " + p("missing.wlt.h5"), "missing.wlt.h5"},
        {"encode", "required"},
    };
    for (const Case& c : cases) {
        const RunResult r = runWavamr(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_FALSE(fs::exists(p("o.wlt.h5")));
        EXPECT_FALSE(fs::exists(p("o.npy")));
        EXPECT_EQ(temporaryFilesIn(dir), 0);
    }
    // An existing output is not touched by a failing run.
    std::ofstream(p("keep.wlt.h5")) << "precious";
    EXPECT_EQ(runWavamr("encode " + p("nan.npy") + " -o " + p("keep.wlt.h5")).status, 2);
    std::ifstream in(p("keep.wlt.h5"));
    std::string s;
    in >> s;
    EXPECT_EQ(s, "precious");
}

TEST_F(CliFixture, HelpExitsZero) {
    for (const char* cmd : {"--help", "encode --help", "decode --help", "info --help"}) {
        const RunResult r = runWavamr(cmd);
        EXPECT_EQ(r.status, 0) << cmd;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
    }
}
