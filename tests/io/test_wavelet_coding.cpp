// Wavelet file version 2 (coded details): round trips against version 1 and
// the in-memory field, the point-wise bound with quantisation, sparse fields
// far larger than memory could hold densely, and corrupt coded payloads.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../../io/src/detail_code.h"
#include "sparse_field_util.h"
#include "test_env.h"
#include "wavamr/error.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {
fs::path tempDir() {
    fs::path d = fs::temp_directory_path() / ("wavamr_coding_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

// The field of the wavelet core's bound test (tests/wavelet/test_threshold.cpp):
// a sharp feature near a corner over a broad background.
std::vector<double> featureGrid(std::array<int, 3> n) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double X = double(i) / n[0], Y = double(j) / std::max(1, n[1] - 1), Z = double(k) / std::max(1, n[2] - 1);
                const double r2 = (X - 0.9) * (X - 0.9) + (Y - 0.85) * (Y - 0.85) + (Z - 0.1) * (Z - 0.1);
                v[t++] = std::exp(-r2 / 0.004) + 0.3 * std::cos(3 * X + 2 * Y) * (1 + Z);
            }
    return v;
}

WaveletField encodeFeature(std::array<int, 3> n, int order, bool periodic, double eps) {
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.periodic = {periodic, periodic, periodic};
    const std::vector<double> v = featureGrid(n);
    WaveletField f = encode(v.data(), n, opt);
    f.sourceType = "float32";
    return f;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
    EXPECT_EQ(a.size(), b.size());
    double m = 0;
    for (std::size_t t = 0; t < a.size() && t < b.size(); ++t) m = std::max(m, std::abs(a[t] - b[t]));
    return m;
}

void expectSameField(const WaveletField& g, const WaveletField& f) {
    EXPECT_EQ(g.coarse, f.coarse);
    EXPECT_EQ(g.index, f.index);
    EXPECT_EQ(g.value, f.value);
    EXPECT_EQ(g.groupOffset, f.groupOffset);
    EXPECT_EQ(g.grid.paddedDims(), f.grid.paddedDims());
    EXPECT_EQ(g.eps, f.eps);
    EXPECT_EQ(g.normValue, f.normValue);
    EXPECT_EQ(g.origin, f.origin);
    EXPECT_EQ(g.spacing, f.spacing);
}

// Version 2 (this file's layout; version 3 has test_progressive.cpp).
WaveletFileOptions quantised(double theta) {
    WaveletFileOptions o;
    o.version = 2;
    o.quantisation = theta;
    return o;
}

}  // namespace

TEST(WaveletCoding, LosslessVersion2EqualsVersion1AndTheField) {
    const fs::path dir = tempDir();
    const std::string v1 = (dir / "v1.wlt.h5").string(), v2 = (dir / "v2.wlt.h5").string();
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{33, 20, 17}, std::array<int, 3>{37, 29, 31}, std::array<int, 3>{40, 24, 1}})
            for (bool periodic : {false, true}) {
                if (periodic && n[0] == 37) continue;  // odd periodic sizes get no levels: covered by 33
                const WaveletField f = encodeFeature(n, order, periodic, 1e-3);
                WaveletFileOptions o1;
                o1.version = 1;
                writeWaveletFile(v1, f, o1);
                WaveletFileOptions o2;
                o2.version = 2;
                writeWaveletFile(v2, f, o2);  // values exact
                EXPECT_EQ(waveletFileSizes(v1).version, 1);
                EXPECT_EQ(waveletFileSizes(v2).version, 2);
                EXPECT_EQ(waveletFileSizes(v2).details, f.detailCount());
                const WaveletField a = readWaveletFile(v1), b = readWaveletFile(v2);
                expectSameField(a, f);
                expectSameField(b, f);
                EXPECT_LT(fs::file_size(v2), fs::file_size(v1)) << f.grid.describe();
                // float32 values: each rounded to nearest, nothing else changes.
                WaveletFileOptions o32 = o2;
                o32.float32Values = true;
                writeWaveletFile(v2, f, o32);
                const WaveletField c = readWaveletFile(v2);
                EXPECT_EQ(c.index, f.index);
                ASSERT_EQ(c.value.size(), f.value.size());
                for (std::size_t t = 0; t < f.value.size(); ++t) ASSERT_EQ(c.value[t], double(float(f.value[t])));
                expectSameField(c, codedField(f, o32));
            }
    fs::remove_all(dir);
}

// max |u - u_eps| <= 5 eps ||u|| still holds with the details quantised to the
// step 2*theta*eps*||u|| (theta = 0.5, encode's default): the bound test of the
// wavelet core, run on what the file gives back, and on the field of report's
// stability section (where theta = 1 reached C = 6.5, order 6, 33^3).
TEST(WaveletCoding, QuantisedFileKeepsThePointwiseBound) {
    const fs::path dir = tempDir();
    const std::string v1 = (dir / "v1.wlt.h5").string(), v2 = (dir / "v2.wlt.h5").string();
    const std::vector<std::array<int, 3>> sizes = {{33, 33, 33}, {32, 32, 32}, {37, 29, 31}, {40, 24, 1}, {64, 1, 1}};
    double worst = 0;
    for (int order : {2, 4, 6})
        for (const auto& n : sizes)
            for (bool periodic : {false, true}) {
                const std::vector<double> u = featureGrid(n);
                for (double eps : {1e-1, 1e-2, 1e-3, 1e-4}) {
                    const WaveletField f = encodeFeature(n, order, periodic, eps);
                    const double tol = eps * f.normValue;
                    const WaveletFileOptions o = quantised(0.5);
                    EXPECT_DOUBLE_EQ(quantisationStep(f, o), tol);
                    writeWaveletFile(v2, f, o);
                    const WaveletField g = readWaveletFile(v2);
                    expectSameField(g, codedField(f, o));
                    // Each stored value is off by at most q/2 = eps ||u|| / 2.
                    ASSERT_EQ(g.value.size(), f.value.size());
                    for (std::size_t t = 0; t < f.value.size(); ++t) ASSERT_LE(std::abs(g.value[t] - f.value[t]), 0.5 * tol * (1 + 1e-12));
                    const std::vector<double> back = decode(g);
                    const double err = maxAbsDiff(back, u);
                    worst = std::max(worst, err / tol);
                    EXPECT_LE(err, 5 * tol) << "order " << order << " " << g.grid.describe() << " eps " << eps << " C=" << err / tol;
                    // Against version 1 (values exact): both within the bound of u.
                    if (eps == 1e-2) {
                        WaveletFileOptions o1;
                        o1.version = 1;
                        writeWaveletFile(v1, f, o1);
                        EXPECT_LE(maxAbsDiff(back, decode(readWaveletFile(v1))), 5 * tol);
                    }
                }
            }
    // A coarser quantisation (theta = 2) rounds some kept details to 0: the file
    // leaves them out and the reader closes the set again; the decoded field is
    // that of every kept detail quantised in place, bit for bit.
    {
        const std::array<int, 3> n{37, 29, 31};
        const WaveletField f = encodeFeature(n, 4, false, 1e-3);
        const WaveletFileOptions o = quantised(2.0);
        writeWaveletFile(v2, f, o);
        const WaveletField g = readWaveletFile(v2);
        expectSameField(g, codedField(f, o));
        EXPECT_LT(g.detailCount(), f.detailCount());
        g.validate("theta 2");
        WaveletField inPlace = f;
        const double q = quantisationStep(f, o);
        for (double& v : inPlace.value) v = double(std::llround(v / q)) * q;
        inPlace.coarse = g.coarse;
        EXPECT_EQ(decode(g), decode(inPlace));
    }
    // The stability section's field: x / (n - 1) on every axis.
    for (int order : {2, 4, 6})
        for (int n : {17, 33, 37, 64}) {
            const std::array<int, 3> dims{n, n, n};
            std::vector<double> u(std::size_t(n) * n * n);
            std::size_t t = 0;
            for (int k = 0; k < n; ++k)
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) {
                        const double x = double(i) / (n - 1), y = double(j) / (n - 1), z = double(k) / (n - 1);
                        const double r2 = (x - 0.9) * (x - 0.9) + (y - 0.85) * (y - 0.85) + (z - 0.1) * (z - 0.1);
                        u[t++] = std::exp(-r2 / 0.004) + 0.3 * std::cos(3 * x + 2 * y) * (1 + z);
                    }
            EncodeOptions eo;
            eo.order = order;
            eo.eps = 1e-2;
            const WaveletField f = encode(u.data(), dims, eo);
            writeWaveletFile(v2, f, quantised(0.5));
            const double err = maxAbsDiff(decode(readWaveletFile(v2)), u);
            worst = std::max(worst, err / (1e-2 * f.normValue));
            EXPECT_LE(err, 5 * 1e-2 * f.normValue) << "stability field, order " << order << " n " << n;
        }
    // A constant field: exact (its coarse samples are multiples of the coarse
    // step, a power of two), with quantisation.
    {
        const std::array<int, 3> dims{33, 33, 33};
        const std::vector<double> u(std::size_t(33) * 33 * 33, 3.5);
        EncodeOptions eo;
        eo.eps = 1e-2;
        const WaveletField f = encode(u.data(), dims, eo);
        writeWaveletFile(v2, f, quantised(0.5));
        EXPECT_EQ(maxAbsDiff(decode(readWaveletFile(v2)), u), 0.0);
    }
    RecordProperty("worst_C", std::to_string(worst));
    std::cout << "worst C with quantisation 0.5: " << worst << "\n";
    fs::remove_all(dir);
}

// 2049^3 (P ~ 8.6e9 points) with a few hundred details: the file and its
// reading follow the details (the lattice positions are gaps, not bitmaps).
TEST(WaveletCoding, LargeSparseFieldRoundTripsAndStaysSmall) {
    const fs::path dir = tempDir();
    const std::string v2 = (dir / "big.wlt.h5").string();
    for (bool periodic : {false, true}) {
        const std::array<int, 3> dims = periodic ? std::array<int, 3>{2048, 2048, 2048} : std::array<int, 3>{2049, 2049, 2049};
        WaveletField f = sparsetest::spotField(dims, 4, {1500, 700, 33}, 3, {periodic, periodic, periodic});
        f.eps = 1e-3;
        f.normValue = 1.5;
        ASSERT_GT(f.detailCount(), 100);
        ASSERT_LT(f.detailCount(), 5000);
        writeWaveletFile(v2, f);
        expectSameField(readWaveletFile(v2), f);
        const WaveletFileOptions o = quantised(0.5);
        writeWaveletFile(v2, f, o);
        expectSameField(readWaveletFile(v2), codedField(f, o));
        EXPECT_LT(fs::file_size(v2), 64 * 1024u);
    }
    fs::remove_all(dir);
}

TEST(WaveletCoding, RejectsBadOptions) {
    const fs::path dir = tempDir();
    const WaveletField f = encodeFeature({17, 17, 1}, 4, false, 1e-2);
    const std::string out = (dir / "x.wlt.h5").string();
    WaveletFileOptions o;
    o.version = 4;
    EXPECT_THROW(writeWaveletFile(out, f, o), InputError);
    o.version = 1;
    o.quantisation = 1;
    EXPECT_THROW(writeWaveletFile(out, f, o), InputError);
    o.version = 2;
    o.quantisation = -1;
    EXPECT_THROW(writeWaveletFile(out, f, o), InputError);
    EXPECT_FALSE(fs::exists(out));
    fs::remove_all(dir);
}

// Corrupt coded payloads: each an InputError naming the file and the problem
// (the command line turns it into exit status 2).
TEST(WaveletCoding, RejectsCorruptCodedPayloads) {
    const fs::path dir = tempDir();
    const std::string good = (dir / "good.wlt.h5").string();
    const WaveletField f = encodeFeature({33, 17, 9}, 4, false, 1e-3);
    writeWaveletFile(good, f, quantised(1.0));
    ASSERT_GT(f.detailCount(), 50);
    auto expectInputError = [](const std::string& path, const std::string& needle) {
        try {
            readWaveletFile(path);
            ADD_FAILURE() << "no error for " << path;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(needle), std::string::npos) << msg;
        }
    };
    struct Case {
        const char* name;
        const char* edit;  // python on h5py file g
        const char* needle;
    };
    const Case cases[] = {
        {"trunc_index", "a=int(g.attrs['index_code_bytes']);d=g['code'][...];del g['code'];g['code']=np.concatenate([d[:a*2//3],d[a:]])\n"
                        "g.attrs['index_code_bytes']=a*2//3", "truncated zstd frame"},
        {"trunc_value", "d=g['code'][...];del g['code'];g['code']=d[:len(d)-3]", "value stream"},
        {"garbage_index", "d=g['code'][...];d[:4]=[1,2,3,4];g['code'][...]=d", "not a zstd frame"},
        {"flipped_value", "d=g['code'][...];d[len(d)-8]^=0x55;g['code'][...]=d", "value stream"},
        {"count_up", "g.attrs['detail_count']=g.attrs['detail_count']+1", ""},
        {"count_down", "g.attrs['detail_count']=g.attrs['detail_count']-1", ""},
        {"count_huge", "g.attrs['detail_count']=10**15", "detail_count 1000000000000000 is outside"},
        {"kept_huge", "g.attrs['kept_count']=10**15", "kept_count 1000000000000000 is outside"},
        {"kept_small", "g.attrs['kept_count']=g.attrs['detail_count']", "kept_count says at most"},
        {"coarse_count", "g.attrs['coarse_count']=7", "coarse_count 7"},
        {"index_bytes", "g.attrs['index_bytes']=g.attrs['index_bytes']+1", "the file's counts say"},
        {"value_bytes_huge", "g.attrs['value_bytes']=10**12", "value_bytes"},
        {"split", "g.attrs['index_code_bytes']=len(g['code'])", "does not split"},
        {"coding", "g.attrs['value_coding']=b'bogus'", "unknown value coding"},
        {"step", "g.attrs['quant_step']=0.0", "quant_step"},
        {"version", "g.attrs['version']=7", "version 7 is not supported"},
    };
    // One interpreter for every edit (each copy of the good file edited apart).
    std::string py = "import h5py,numpy as np,shutil\n";
    for (const Case& c : cases) {
        const std::string path = (dir / (std::string(c.name) + ".wlt.h5")).string();
        py += "shutil.copyfile('" + good + "','" + path + "')\ng=h5py.File('" + path + "','r+')\n" + c.edit + "\ng.close()\n";
    }
    const std::string script = (dir / "edit.py").string();
    std::ofstream(script) << py;
    ASSERT_EQ(std::system(("/usr/bin/python3 " + script).c_str()), 0) << "needs /usr/bin/python3 with h5py";
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        expectInputError((dir / (std::string(c.name) + ".wlt.h5")).string(), c.needle);
    }
    // The command line: exit status 2, the file and the stream named, no output.
    for (const char* name : {"trunc_index", "flipped_value", "garbage_index"}) {
        const std::string bad = (dir / (std::string(name) + ".wlt.h5")).string(), out = (dir / "out.npy").string();
        const std::string err = (dir / "err.txt").string();
        const int status = std::system((wavamr::test::binary() + " decode " + bad + " -o " + out + " 2> " + err).c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << name << " " << status;
        std::ifstream in(err);
        const std::string msg((std::istreambuf_iterator<char>(in)), {});
        EXPECT_NE(msg.find(bad), std::string::npos) << msg;
        EXPECT_NE(msg.find("corrupt"), std::string::npos) << msg;
        EXPECT_FALSE(fs::exists(out)) << name;
    }
    fs::remove_all(dir);
}

// Wrong counts inside the index stream (the file's own sizes agreeing): each
// group's count against its lattice and against detail_count.
TEST(WaveletCoding, RejectsWrongCountsInTheIndexStream) {
    const WaveletField f = encodeFeature({33, 17, 9}, 4, false, 1e-3);
    const std::vector<std::uint8_t> good = code::encodeIndices(f);
    WaveletField g;
    g.grid = f.grid;
    code::decodeIndices("x.wlt.h5", f.detailCount(), good, g);
    EXPECT_EQ(g.index, f.index);
    EXPECT_EQ(g.groupOffset, f.groupOffset);
    auto expectError = [&](const std::vector<std::uint8_t>& bytes, std::int64_t total, const std::string& needle) {
        WaveletField h;
        h.grid = f.grid;
        try {
            code::decodeIndices("x.wlt.h5", total, bytes, h);
            ADD_FAILURE() << "no error for " << needle;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("x.wlt.h5"), std::string::npos) << e.what();
        }
    };
    // The first group (level 1, family 1): a count past its lattice.
    std::vector<std::uint8_t> bad = good;
    bad[0] = 0x7f;
    expectError(bad, f.detailCount(), "its lattice holds");
    // More points in the stream than detail_count, and fewer.
    expectError(good, f.detailCount() - 1, "add up to more than detail_count");
    expectError(good, f.detailCount() + 1, "detail_count says");
    // Truncated stream: a gap or count cut off.
    expectError(std::vector<std::uint8_t>(good.begin(), good.end() - 1), f.detailCount(), "");
}
