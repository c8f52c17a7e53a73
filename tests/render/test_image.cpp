#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "wavamr/error.h"
#include "wavamr/render/image_metrics.h"
#include "wavamr/render/png.h"

using namespace wavamr;

namespace {
PixelImage randomImage(int w, int h, int channels, unsigned seed) {
    PixelImage im;
    im.width = w;
    im.height = h;
    im.channels = channels;
    im.pixels.resize(std::size_t(w) * h * channels);
    std::mt19937 rng(seed);
    for (auto& p : im.pixels) p = std::uint8_t(rng() & 255);
    return im;
}
std::string temp(const std::string& name) { return ::testing::TempDir() + "/" + name; }
}  // namespace

TEST(Png, RoundTripForEveryChannelCountAndSameBytesTwice) {
    for (int ch = 1; ch <= 4; ++ch) {
        const PixelImage im = randomImage(37, 23, ch, unsigned(ch));
        const std::string p = temp("rt" + std::to_string(ch) + ".png");
        writePng(p, im);
        const PixelImage back = readPng(p);
        EXPECT_EQ(back.width, 37);
        EXPECT_EQ(back.height, 23);
        EXPECT_EQ(back.channels, ch);
        EXPECT_EQ(back.pixels, im.pixels);
        std::ifstream a(p, std::ios::binary);
        const std::string first((std::istreambuf_iterator<char>(a)), {});
        writePng(p, im);
        std::ifstream b(p, std::ios::binary);
        EXPECT_EQ(first, std::string((std::istreambuf_iterator<char>(b)), {}));
    }
}

TEST(Png, BadFilesAreInputErrorsAndFailedWritesLeaveNoFile) {
    const std::string notPng = temp("not.png");
    std::ofstream(notPng) << "hello, not a png";
    EXPECT_THROW(readPng(notPng), InputError);
    EXPECT_THROW(readPng(temp("missing.png")), InputError);
    // Truncated: a valid file cut in half.
    const std::string full = temp("full.png"), cut = temp("cut.png");
    writePng(full, randomImage(64, 64, 3, 9));
    std::ifstream in(full, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_THROW(readPng(cut), InputError);
    EXPECT_THROW(writePng("/nonexistent/folder/x.png", randomImage(4, 4, 3, 1)), InputError);
    PixelImage empty;
    EXPECT_THROW(writePng(temp("empty.png"), empty), InputError);
    EXPECT_FALSE(std::filesystem::exists(temp("empty.png")));
}

namespace {
/// A PNG of a signature, an IHDR chunk (CRC computed here) claiming w x h RGBA and an empty IDAT.
std::string pngHeaderOnly(std::uint32_t w, std::uint32_t h) {
    auto be32 = [](std::uint32_t v) {
        return std::string{char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
    };
    const std::string body = "IHDR" + be32(w) + be32(h) + std::string("\x08\x06\x00\x00\x00", 5);
    const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()));
    // An empty IDAT after it: libpng's png_read_info stops at the first IDAT.
    const uLong idat = crc32(0, reinterpret_cast<const Bytef*>("IDAT"), 4);
    return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + body + be32(std::uint32_t(crc)) + be32(0) + "IDAT" + be32(std::uint32_t(idat));
}
}  // namespace

// Issue 15: a header claiming 30000 x 30000 cost 2.7 GB before the error.
TEST(Png, HeaderSizeIsCheckedBeforeAllocating) {
    const std::string p = temp("huge.png");
    std::ofstream(p, std::ios::binary) << pngHeaderOnly(30000, 30000);
    try {
        readPng(p);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(p), std::string::npos) << m;
        EXPECT_NE(m.find("30000 x 30000"), std::string::npos) << m;
    }
    // Within the pixel limit but more than the file's few bytes could inflate to.
    std::ofstream(p, std::ios::binary) << pngHeaderOnly(4000, 4000);
    try {
        readPng(p);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    const std::string fifo = temp("fifo.png");
    std::filesystem::remove(fifo);
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    try {
        readPng(fifo);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
    std::filesystem::remove(fifo);
}

TEST(Png, RadianceQuantisationWithAndWithoutAlpha) {
    RadianceImage r;
    r.width = 2;
    r.height = 1;
    r.rgba = {0.25, 0.5, 0.1, 0.5, /**/ 0, 0, 0, 0};
    const PixelImage rgb = toPixels(r, {0, 0, 1}, false);
    EXPECT_EQ(rgb.channels, 3);
    EXPECT_EQ(rgb.at(0, 0, 0), std::lround(0.25 * 255));
    EXPECT_EQ(rgb.at(0, 0, 2), std::lround((0.1 + 0.5) * 255));
    EXPECT_EQ(rgb.at(1, 0, 2), 255);  // background
    const PixelImage rgba = toPixels(r, {0, 0, 1}, true);
    EXPECT_EQ(rgba.channels, 4);
    EXPECT_EQ(rgba.at(0, 0, 0), std::lround(0.5 * 255));  // straight colour I / alpha
    EXPECT_EQ(rgba.at(0, 0, 1), 255);
    EXPECT_EQ(rgba.at(0, 0, 3), std::lround(0.5 * 255));
    EXPECT_EQ(rgba.at(1, 0, 3), 0);
}

// Closed forms: one channel off by d everywhere gives RMSE d / sqrt(3) and
// PSNR 20 log10(255 sqrt(3) / d); identical images give SSIM 1, PSNR infinity.
TEST(ImageMetrics, ClosedFormsForSimpleDifferences) {
    PixelImage a = randomImage(40, 30, 3, 4);
    for (std::size_t i = 0; i < a.pixels.size(); i += 3) a.pixels[i] = std::uint8_t(std::min<int>(a.pixels[i], 200));
    PixelImage b = a;
    const int d = 6;
    for (std::size_t i = 0; i < b.pixels.size(); i += 3) b.pixels[i] = std::uint8_t(b.pixels[i] + d);
    const ImageMetrics m = compareImages(a, b);
    EXPECT_NEAR(m.rmse, d / std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(m.psnr, 20 * std::log10(255 * std::sqrt(3.0) / d), 1e-9);
    EXPECT_DOUBLE_EQ(m.maxAbsDiff, d);
    EXPECT_EQ(m.differingPixels, 40 * 30);  // threshold 4 < 6
    EXPECT_DOUBLE_EQ(m.differingShare, 1.0);
    CompareOptions strict;
    strict.threshold = 6;
    EXPECT_EQ(compareImages(a, b, strict).differingPixels, 0);
    EXPECT_LT(m.ssim, 1.0);
    const ImageMetrics same = compareImages(a, a);
    EXPECT_EQ(same.rmse, 0);
    EXPECT_TRUE(std::isinf(same.psnr));
    EXPECT_NEAR(same.ssim, 1.0, 1e-12);
    EXPECT_THROW(compareImages(a, randomImage(40, 31, 3, 1)), InputError);
    EXPECT_TRUE(std::isnan(compareImages(randomImage(10, 20, 3, 1), randomImage(10, 20, 3, 2)).ssim));
    // Gray images are compared as RGB.
    PixelImage g = randomImage(16, 16, 1, 3), g3 = toRgb(g);
    EXPECT_EQ(compareImages(g, g3).rmse, 0);
}

TEST(ImageMetrics, DifferenceImageIsBlackWhereEqualAndWhiteAtTheLargestDifference) {
    PixelImage a = randomImage(20, 10, 3, 8), b = a;
    b.pixels[0] = std::uint8_t(b.pixels[0] ^ 0x40);  // one pixel, difference 64
    double scale = 0;
    const PixelImage d = differenceImage(a, b, &scale);
    EXPECT_DOUBLE_EQ(scale, 64);
    EXPECT_EQ(d.at(0, 0, 0), 255);
    EXPECT_EQ(d.at(0, 0, 1), 255);
    EXPECT_EQ(d.at(0, 0, 2), 255);
    EXPECT_EQ(d.at(5, 5, 0), 0);
    EXPECT_EQ(d.at(5, 5, 2), 0);
}
