// .raw volumes: every sample type in both byte orders, written byte by byte
// here (not by writeRaw), size checks, and the real ironProt / headsq files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "io_test_util.h"
#include "wavamr/io/volume.h"

using namespace wavamr;
using wavamr::test::ScratchDir;

namespace {

// Value of sample (i, j, k) of the test pattern for a type: a mix that uses
// negative values and large magnitudes where the type has them.
double pattern(const std::string& dtype, int i, int j, int k) {
    const int t = i + 3 * j + 7 * k;
    if (dtype == "uint8") return (t * 37) % 256;
    if (dtype == "int8") return (t * 37) % 256 - 128;
    if (dtype == "uint16") return (t * 4099) % 65536;
    if (dtype == "int16") return (t * 4099) % 65536 - 32768;
    if (dtype == "uint32") return double((std::uint64_t(t) * 2654435761ull) % 4294967296ull);
    if (dtype == "int32") return double(std::int64_t((std::uint64_t(t) * 2654435761ull) % 4294967296ull) - 2147483648ll);
    if (dtype == "float32") return double(float(std::sin(0.3 * t) * 1e5));
    return std::sin(0.3 * t) * 1e-7 + t;
}

template <class T>
void appendSample(std::vector<unsigned char>& out, double v, bool big) {
    const T t = T(v);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &t, sizeof(T));
    if (big)
        for (std::size_t a = 0; a < sizeof(T) / 2; ++a) std::swap(b[a], b[sizeof(T) - 1 - a]);
    out.insert(out.end(), b, b + sizeof(T));
}

std::vector<unsigned char> encodePattern(const std::string& dtype, std::array<int, 3> d, bool big) {
    std::vector<unsigned char> out;
    for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j)
            for (int i = 0; i < d[0]; ++i) {
                const double v = pattern(dtype, i, j, k);
                if (dtype == "uint8") appendSample<std::uint8_t>(out, v, big);
                else if (dtype == "int8") appendSample<std::int8_t>(out, v, big);
                else if (dtype == "uint16") appendSample<std::uint16_t>(out, v, big);
                else if (dtype == "int16") appendSample<std::int16_t>(out, v, big);
                else if (dtype == "uint32") appendSample<std::uint32_t>(out, v, big);
                else if (dtype == "int32") appendSample<std::int32_t>(out, v, big);
                else if (dtype == "float32") appendSample<float>(out, v, big);
                else appendSample<double>(out, v, big);
            }
    return out;
}

const char* kTypes[] = {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"};

}  // namespace

TEST(RawReader, EveryTypeAndByteOrder) {
    ScratchDir dir("raw");
    const std::array<int, 3> d{5, 4, 3};
    for (const char* t : kTypes)
        for (bool big : {false, true}) {
            const std::string path = dir.file(std::string(t) + (big ? "_be" : "_le") + ".raw");
            wavamr::test::writeBytes(path, encodePattern(t, d, big));
            ReadOptions ro;
            ro.dims = d;
            ro.dtype = t;
            ro.endian = big ? "big" : "little";
            const Volume v = readVolume(path, ro);
            EXPECT_EQ(v.dims, d);
            EXPECT_EQ(v.dtype, t);
            ASSERT_EQ(v.values.size(), 60u);
            for (int k = 0; k < d[2]; ++k)
                for (int j = 0; j < d[1]; ++j)
                    for (int i = 0; i < d[0]; ++i) ASSERT_EQ(v.at(i, j, k), pattern(t, i, j, k)) << t << " big=" << big;
        }
}

TEST(RawReader, OneAndTwoDimensional) {
    ScratchDir dir("raw");
    const std::string path = dir.file("line.raw");
    wavamr::test::writeBytes(path, encodePattern("int16", {7, 1, 1}, false));
    ReadOptions ro;
    ro.dims = {7, 1, 1};
    ro.dtype = "int16";
    const Volume v = readVolume(path, ro);
    EXPECT_EQ(v.dims, (std::array<int, 3>{7, 1, 1}));
    EXPECT_EQ(v.values[6], pattern("int16", 6, 0, 0));
}

TEST(RawReader, SizeMismatchSaysExpectedAndActualBytes) {
    ScratchDir dir("raw");
    const std::string path = dir.file("short.raw");
    std::vector<unsigned char> bytes = encodePattern("uint16", {4, 4, 4}, false);
    bytes.resize(bytes.size() - 3);
    wavamr::test::writeBytes(path, bytes);
    ReadOptions ro;
    ro.dims = {4, 4, 4};
    ro.dtype = "uint16";
    std::string msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("128 bytes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("125"), std::string::npos) << msg;
    // Too long is an error as well: the dims are wrong.
    bytes.resize(200);
    wavamr::test::writeBytes(path, bytes);
    msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("200"), std::string::npos) << msg;
}

TEST(RawReader, BadOptionsNameTheFile) {
    ScratchDir dir("raw");
    const std::string path = dir.file("a.raw");
    wavamr::test::writeBytes(path, std::vector<unsigned char>(8, 0));
    ReadOptions ro;
    std::string msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });  // no dims
    EXPECT_NE(msg.find("--dims"), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    ro.dims = {2, 2, 2};
    msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });  // no dtype
    EXPECT_NE(msg.find("--dtype"), std::string::npos) << msg;
    ro.dtype = "complex64";
    msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("complex64"), std::string::npos) << msg;
    ro.dtype = "uint8";
    ro.endian = "middle";
    msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("middle"), std::string::npos) << msg;
    ro.endian = "little";
    ro.dims = {2, 0, 2};
    msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("zero"), std::string::npos) << msg;
    ro.dims = {2, 2, 2};
    msg = wavamr::test::inputErrorOf([&] { readVolume(dir.file("missing.raw"), ro); });
    EXPECT_NE(msg.find("missing.raw"), std::string::npos) << msg;
    EXPECT_NO_THROW(readVolume(path, ro));
}

TEST(RawReader, RejectsNaNAndInf) {
    ScratchDir dir("raw");
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        std::vector<float> f(8, 1.0f);
        f[5] = bad;
        std::vector<unsigned char> bytes(32);
        std::memcpy(bytes.data(), f.data(), 32);
        const std::string path = dir.file("nan.raw");
        wavamr::test::writeBytes(path, bytes);
        ReadOptions ro;
        ro.dims = {2, 2, 2};
        ro.dtype = "float32";
        const std::string msg = wavamr::test::inputErrorOf([&] { readVolume(path, ro); });
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_NE(msg.find("sample 5"), std::string::npos) << msg;
    }
}

TEST(RawWriter, RoundTripAndClamping) {
    ScratchDir dir("raw");
    const std::vector<double> values{-3.6, 0.4, 0.5, 1.5, 254.7, 300.0, 1e9, -1e9};
    for (const char* t : kTypes) {
        const std::string path = dir.file(std::string(t) + ".raw");
        writeRaw(path, values, t);
        ReadOptions ro;
        ro.dims = {8, 1, 1};
        ro.dtype = t;
        const Volume v = readVolume(path, ro);
        for (std::size_t i = 0; i < values.size(); ++i) {
            const std::string type = t;
            if (type == "float64") EXPECT_EQ(v.values[i], values[i]);
            else if (type == "float32") EXPECT_EQ(v.values[i], double(float(values[i])));
            else {
                // Nearest integer (ties to even), clamped to the type's range.
                double lo = 0, hi = 0;
                if (type == "uint8") lo = 0, hi = 255;
                if (type == "int8") lo = -128, hi = 127;
                if (type == "uint16") lo = 0, hi = 65535;
                if (type == "int16") lo = -32768, hi = 32767;
                if (type == "uint32") lo = 0, hi = 4294967295.0;
                if (type == "int32") lo = -2147483648.0, hi = 2147483647.0;
                EXPECT_EQ(v.values[i], std::clamp(std::nearbyint(values[i]), lo, hi)) << t << " " << values[i];
            }
        }
    }
    EXPECT_THROW(writeRaw(dir.file("x.raw"), values, "float16"), InputError);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.raw")));
}

// The real files: compared against numpy reading the same bytes.
TEST(RawReader, IronProtein) {
    const std::string dir = wavamr::test::sharedVolumes();
    if (dir.empty()) GTEST_SKIP() << "WAVAMR_SHARED_DATA/volumes is missing: the real ironProt file is not checked "
                                     "(RawReader.EveryTypeAndByteOrder covers the same code)";
    const std::string path = dir + "/ironProt_68x68x68_uint8.raw";
    ReadOptions ro;
    ro.dims = {68, 68, 68};
    ro.dtype = "uint8";
    const Volume v = readVolume(path, ro);
    ScratchDir scratch("raw");
    wavamr::test::runPython(scratch, "import numpy as np\n"
                                     "u = np.fromfile('" + path + "', dtype=np.uint8).reshape(68, 68, 68)\n"
                                     "with open('" + scratch.file("ref.txt") + "', 'w') as f:\n"
                                     "    f.write('%d %d %d %d %d' % (u.sum(), u.max(), u[10, 20, 30], u[67, 0, 33], u[34, 34, 34]))\n");
    std::stringstream ref(wavamr::test::readText(scratch.file("ref.txt")));
    double sum = 0, mx = 0, a = 0, b = 0, c = 0;
    ref >> sum >> mx >> a >> b >> c;
    double mySum = 0, myMax = 0;
    for (double x : v.values) mySum += x, myMax = std::max(myMax, x);
    EXPECT_EQ(mySum, sum);
    EXPECT_EQ(myMax, mx);
    EXPECT_GT(mx, 0);
    EXPECT_EQ(v.at(30, 20, 10), a);  // numpy (k, j, i) is our (i, j, k)
    EXPECT_EQ(v.at(33, 0, 67), b);
    EXPECT_EQ(v.at(34, 34, 34), c);
}
