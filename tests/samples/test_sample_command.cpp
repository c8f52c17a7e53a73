// `wavamr sample`: outputs read back (our readers and numpy), figures,
// .wlt.h5 equal to sample -> .npy -> encode, thread-count independence, errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../io/io_test_util.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/samples/samples.h"

using namespace wavamr;
using wavamr::test::runCommand;
using wavamr::test::ScratchDir;

namespace {

class SampleCommand : public ::testing::Test {
protected:
    void SetUp() override {
        bin_ = wavamr::test::wavamrBinary();
        if (bin_.empty() || !std::filesystem::exists(bin_)) GTEST_FAIL() << "the wavamr executable is missing: '" << bin_ << "' (build the wavamr target)";
    }
    /// Runs `wavamr ARGS`, returns the exit status; output in out_.
    int wavamr(const std::string& args) { return runCommand("'" + bin_ + "' " + args, &out_); }
    nlohmann::json figures(const std::string& args) {
        EXPECT_EQ(wavamr(args + " --json"), 0) << out_;
        return nlohmann::json::parse(out_);
    }
    std::string bin_, out_;
};

}  // namespace

TEST_F(SampleCommand, NpyHoldsTheLibrarysValuesAsFloat32) {
    ScratchDir dir("sample");
    const std::string npy = dir.file("h.npy");
    const auto j = figures("sample hydrogen --qn 3,2,1 --dims 20,18,16 -o '" + npy + "'");
    EXPECT_EQ(j["name"], "hydrogen");
    EXPECT_EQ(j["dims"], (std::vector<int>{20, 18, 16}));
    EXPECT_EQ(j["bytes"].get<long long>(), fileBytes(npy));
    EXPECT_GE(j["seconds"].get<double>(), 0.0);
    samples::HydrogenOptions o;
    o.n = 3, o.l = 2, o.m = 1;
    const Volume ref = samples::hydrogen({20, 18, 16}, o);
    const Volume v = readVolume(npy);
    EXPECT_EQ(v.dims, ref.dims);
    EXPECT_EQ(v.dtype, "float32");
    for (std::size_t t = 0; t < v.values.size(); ++t) ASSERT_EQ(v.values[t], double(float(ref.values[t])));
    const auto range = j["range"].get<std::vector<double>>();
    EXPECT_EQ(range[0], *std::min_element(v.values.begin(), v.values.end()));
    EXPECT_EQ(range[1], *std::max_element(v.values.begin(), v.values.end()));
    // numpy sees shape (nz, ny, nx) and the same values.
    wavamr::test::runPython(dir, "import numpy as np\n"
                                 "u = np.load('" + npy + "')\n"
                                 "assert u.shape == (16, 18, 20) and u.dtype == np.float32, (u.shape, u.dtype)\n"
                                 "open('" + dir.file("v.txt") + "', 'w').write(repr(float(u[5, 7, 9])))\n");
    EXPECT_EQ(std::stod(wavamr::test::readText(dir.file("v.txt"))), v.at(9, 7, 5));
}

TEST_F(SampleCommand, RawReadsBackWithTheDimsItPrints) {
    ScratchDir dir("sample");
    const std::string raw = dir.file("c.raw");
    const auto j = figures("sample convection --dims 24,20,17 --dtype float64 -o '" + raw + "'");
    EXPECT_EQ(j["read_with"], "--dims 24,20,17 --dtype float64 --endian little");
    ReadOptions ro;
    ro.dims = {24, 20, 17};
    ro.dtype = "float64";
    const Volume v = readVolume(raw, ro);
    EXPECT_TRUE(v.values == samples::convection({24, 20, 17}).values);
}

TEST_F(SampleCommand, WaveletOutputEqualsSampleThenEncode) {
    ScratchDir dir("sample");
    const std::string direct = dir.file("d.wlt.h5"), npy = dir.file("c.npy"), viaNpy = dir.file("e.wlt.h5");
    const auto j = figures("sample convection --n 32 --eps 2e-2 --order 6 -o '" + direct + "'");
    EXPECT_EQ(j["order"], 6);
    EXPECT_EQ(j["periodic"], (std::vector<bool>{true, true, false}));
    EXPECT_GT(j["sigma"].get<double>(), 0.0);
    EXPECT_LT(j["sigma"].get<double>(), 1.0);
    ASSERT_EQ(wavamr("sample convection --n 32 -o '" + npy + "'"), 0) << out_;
    ASSERT_EQ(wavamr("encode '" + npy + "' --eps 2e-2 --order 6 --periodic xy -o '" + viaNpy + "'"), 0) << out_;
    const WaveletField a = readWaveletFile(direct), b = readWaveletFile(viaNpy);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.value, b.value);
    EXPECT_EQ(a.coarse, b.coarse);
    EXPECT_DOUBLE_EQ(a.spacing[0], 1.0 / 31);  // the sample's geometry travels into the field
}

TEST_F(SampleCommand, SameBytesWhateverTheThreadCount) {
    ScratchDir dir("sample");
    for (const char* name : {"hydrogen", "convection", "gaussian"}) {
        const std::string one = dir.file("1.npy"), two = dir.file("2.npy");
        ASSERT_EQ(wavamr(std::string("sample ") + name + " --n 40 --threads 1 -o '" + one + "'"), 0) << out_;
        ASSERT_EQ(wavamr(std::string("sample ") + name + " --n 40 --threads 2 -o '" + two + "'"), 0) << out_;
        EXPECT_EQ(wavamr::test::readText(one), wavamr::test::readText(two)) << name;
    }
}

TEST_F(SampleCommand, BadArgumentsExitTwoWithoutOutput) {
    ScratchDir dir("sample");
    const std::string out = dir.file("x.npy");
    const std::string cases[] = {
        "sample nosuch -o '" + out + "'",
        "sample hydrogen --qn 2,2,0 -o '" + out + "'",
        "sample hydrogen --qn 2,1 -o '" + out + "'",
        "sample convection --dims 8,8,2 -o '" + out + "'",
        "sample gaussian --dims 8,0,8 -o '" + out + "'",
        "sample ramp --n 0 -o '" + out + "'",
        "sample ramp -o '" + dir.file("x.png") + "'",
        "sample ramp --eps -1 -o '" + dir.file("x.wlt.h5") + "'",
        "sample ramp -o '" + dir.file("nofolder/x.npy") + "'",
    };
    for (const std::string& c : cases) {
        EXPECT_EQ(wavamr(c), 2) << c << "\n" << out_;
        EXPECT_FALSE(out_.empty()) << c;
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));  // no output, no temporary left behind
}
