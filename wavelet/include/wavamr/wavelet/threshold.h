#pragma once
/// @file threshold.h
/// Encoding: forward transform, thresholding and stencil closure.

#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr {

/// Options of encode().
struct EncodeOptions {
    int order = 4;                 ///< wavelet order: 2, 4 or 6. Default 4.
    double eps = 1e-2;             ///< relative threshold (> 0). Default 1e-2.
    NormKind norm = NormKind::Max; ///< scale of the threshold. Default max norm.
    std::array<bool, 3> periodic{false, false, false};  ///< per axis. Default bounded.
    int maxLevels = -1;            ///< cap on levels per axis; negative: as many as fit. Default -1.
    ProgressCallback progress;     ///< optional progress / interrupt.
};

/// ||u|| of the input samples.
double fieldNorm(const double* values, std::int64_t count, NormKind norm);

/// Marks the points whose detail is kept: |d| > threshold, then closes the set
/// under the prediction stencils (every kept point's stencil points are kept,
/// recursively down to level 0), so the kept points alone reconstruct the
/// thresholded field. Level-0 points are always marked.
/// @param dense coefficients in the in-place layout.
std::vector<std::uint8_t> keepMask(const GridHierarchy& grid, const std::vector<double>& dense, double threshold);

/// Closes a keep mask under the prediction stencils in place (the closure step
/// of keepMask), and marks every level-0 point.
/// @param mask [in,out] one byte per padded fine point; nonzero = kept.
void closeKeepMask(const GridHierarchy& grid, std::vector<std::uint8_t>& mask);

/// Encodes a volume keeping exactly the points of @p keep (closed under the
/// stencils first), whatever their details: for inputs whose adaptive grid is
/// given (solver output) rather than found by thresholding. eps is recorded as 0.
WaveletField encodeWithMask(const Volume& volume, std::vector<std::uint8_t> keep, const EncodeOptions& options);

/// Encodes a volume. @param values input samples (dims x fastest).
/// @throws InputError for NaN/Inf values or a non-positive eps.
WaveletField encode(const double* values, std::array<int, 3> dims, const EncodeOptions& options);

/// Encodes a volume, carrying its geometry, name and sample type into the field.
WaveletField encode(const Volume& volume, const EncodeOptions& options);

/// Peak bytes encode() allocates beyond the input samples: the padded copy
/// and the coefficients (8 + 8 bytes a padded point, both held to the end),
/// the keep marks and the mask (1 + 1), or the level-(J-1) gather of the
/// transform where that is larger, plus @p keptDetails kept details at 24
/// bytes each (their bucket lists and the field). About 18 bytes a padded
/// point: this is the in-memory path that encodeStream (stream_encode.h)
/// replaces for inputs read by planes.
std::int64_t encodeWorkBytes(const GridHierarchy& grid, std::int64_t keptDetails = 0);

/// The field without the details of levels finer than @p maxLevel: what a view
/// that cannot show cells finer than that level needs. The kept set stays closed
/// (every remaining point's stencils lie on coarser levels), so the result's
/// inverse transform on the level-maxLevel grid equals decode(field, maxLevel).
/// @param maxLevel 0..grid.maxLevel(); at or past the finest level the field is returned unchanged.
/// @throws InputError for a negative maxLevel.
WaveletField truncateLevels(const WaveletField& field, int maxLevel);

/// Re-thresholds a field with a larger eps (relative to the same ||u||): drops
/// details with |d| <= eps*||u|| unless a kept point's stencil needs them.
/// An eps at or below the field's own returns it unchanged. Works on the
/// detail lists (closeUnderStencils): memory follows the kept details, never
/// the fine grid. Same result as keepMask + fieldFromDense on field.toDense().
WaveletField rethreshold(const WaveletField& field, double eps);

}  // namespace wavamr
