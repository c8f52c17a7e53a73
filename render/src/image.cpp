#include "wavamr/render/image.h"

#include <algorithm>
#include <cmath>

namespace wavamr {

namespace {
std::uint8_t quantise(double v) {
    if (!(v > 0)) return 0;  // also NaN
    if (v >= 1) return 255;
    return std::uint8_t(std::lround(v * 255.0));
}
}  // namespace

PixelImage toPixels(const RadianceImage& image, const Rgb& background, bool alpha) {
    PixelImage out;
    out.width = image.width;
    out.height = image.height;
    out.channels = alpha ? 4 : 3;
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    out.pixels.resize(n * std::size_t(out.channels));
    const double bg[3] = {background.r, background.g, background.b};
    for (std::size_t p = 0; p < n; ++p) {
        const double* px = &image.rgba[p * 4];
        std::uint8_t* o = &out.pixels[p * std::size_t(out.channels)];
        const double a = px[3];
        if (alpha) {
            for (int c = 0; c < 3; ++c) o[c] = a > 0 ? quantise(px[c] / a) : 0;
            o[3] = quantise(a);
        } else {
            for (int c = 0; c < 3; ++c) o[c] = quantise(px[c] + (1.0 - a) * bg[c]);
        }
    }
    return out;
}

PixelImage toRgb(const PixelImage& image) {
    if (image.channels == 3) return image;
    PixelImage out;
    out.width = image.width;
    out.height = image.height;
    out.channels = 3;
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    out.pixels.resize(n * 3);
    const int ch = image.channels;
    for (std::size_t p = 0; p < n; ++p) {
        const std::uint8_t* i = &image.pixels[p * std::size_t(ch)];
        std::uint8_t rgb[3];
        if (ch <= 2) rgb[0] = rgb[1] = rgb[2] = i[0];
        else for (int c = 0; c < 3; ++c) rgb[c] = i[c];
        const bool hasAlpha = ch == 2 || ch == 4;
        for (int c = 0; c < 3; ++c) {
            // Over black: v * a / 255, rounded.
            out.pixels[p * 3 + std::size_t(c)] =
                hasAlpha ? std::uint8_t((unsigned(rgb[c]) * unsigned(i[ch - 1]) + 127u) / 255u) : rgb[c];
        }
    }
    return out;
}

}  // namespace wavamr
