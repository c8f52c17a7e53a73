#pragma once
/// @file image_metrics.h
/// Differences between two images of the same size, in 8-bit units (0..255),
/// computed on RGB (gray expanded, alpha composited over black; see toRgb).

#include <cstdint>

#include "wavamr/render/image.h"

namespace wavamr {

/// Options of compareImages().
struct CompareOptions {
    /// A pixel "differs" when its largest channel difference exceeds this (0..255). Default 4.
    double threshold = 4.0;
};

struct ImageMetrics {
    double rmse = 0;          ///< root mean square over all pixels and the three channels
    double psnr = 0;          ///< 20 log10(255 / rmse) in dB; +infinity for identical images
    double ssim = 0;          ///< mean SSIM on luminance (see ssimLuminance); NaN below 11x11 pixels
    double maxAbsDiff = 0;    ///< largest channel difference
    std::int64_t differingPixels = 0;  ///< pixels whose largest channel difference exceeds the threshold
    double differingShare = 0;         ///< differingPixels / pixel count
    std::int64_t pixels = 0;
};

/// Compares two images. @throws InputError when the sizes differ.
ImageMetrics compareImages(const PixelImage& a, const PixelImage& b, const CompareOptions& options = {});

/// Mean SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) of the luminance
/// Y = 0.299 R + 0.587 G + 0.114 B (Rec. 601, 0..255): 11x11 Gaussian window
/// with sigma 1.5 (normalised to sum 1), C1 = (0.01*255)^2, C2 = (0.03*255)^2,
/// population (weighted) variances, averaged over every window position fully
/// inside the image (no padding). NaN when either side is below 11 pixels.
double ssimLuminance(const PixelImage& a, const PixelImage& b);

/// False-colour picture of the per-pixel largest channel difference d: d/scale
/// through black -> blue -> magenta -> red -> yellow -> white, scale = the largest
/// difference (at least 1). @param[out] scale the difference shown as white.
PixelImage differenceImage(const PixelImage& a, const PixelImage& b, double* scale = nullptr);

}  // namespace wavamr
