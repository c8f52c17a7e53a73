#pragma once
/// @file image.h
/// Images: the renderer's floating-point radiance image and 8-bit pixel images.
/// Rows run from the top of the picture to the bottom (PNG order).

#include <cstdint>
#include <vector>

#include "wavamr/render/transfer_function.h"

namespace wavamr {

/// What the ray caster computes per pixel: the accumulated colour I of Eq. (4)
/// (premultiplied by opacity) and the opacity 1 - T, T the transmittance left.
struct RadianceImage {
    int width = 0, height = 0;
    std::vector<double> rgba;  ///< 4 values per pixel: I_r, I_g, I_b, 1 - T

    const double* pixel(int x, int y) const { return &rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4]; }
};

/// An 8-bit image with 1 (gray), 2 (gray+alpha), 3 (RGB) or 4 (RGBA) channels, interleaved.
struct PixelImage {
    int width = 0, height = 0, channels = 3;
    std::vector<std::uint8_t> pixels;

    std::uint8_t at(int x, int y, int c) const {
        return pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels) + std::size_t(c)];
    }
};

/// Quantises a radiance image. Without alpha: RGB = I + T * background. With
/// alpha: RGBA with straight (non-premultiplied) colour I / (1 - T) and
/// A = 1 - T (transparent where nothing was hit; the background is not used).
/// Each value is rounded to the nearest of 0..255 after clamping to [0, 1].
PixelImage toPixels(const RadianceImage& image, const Rgb& background, bool alpha);

/// The RGB of any pixel image (gray expanded; alpha composited over black).
PixelImage toRgb(const PixelImage& image);

}  // namespace wavamr
