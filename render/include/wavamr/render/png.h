#pragma once
/// @file png.h
/// PNG files through libpng.

#include <string>

#include "wavamr/render/image.h"

namespace wavamr {

/// Writes an 8-bit PNG (gray, gray+alpha, RGB or RGBA by channel count),
/// atomically (temporary file beside the target, renamed when complete).
/// Same image, same bytes. @throws InputError for a bad path, RuntimeError on write failure.
void writePng(const std::string& path, const PixelImage& image);

/// Reads a PNG of any colour type and bit depth into 8-bit gray, gray+alpha,
/// RGB or RGBA (palettes expanded, 16-bit reduced, transparency chunks to alpha).
/// @throws InputError naming the file: missing, not a PNG, truncated or corrupt.
PixelImage readPng(const std::string& path);

}  // namespace wavamr
