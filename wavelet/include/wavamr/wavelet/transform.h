#pragma once
/// @file transform.h
/// Dense forward and inverse interpolating wavelet transform.
///
/// Coefficient layout ("in place", on the padded fine grid): at level-0 points
/// the sample value c^0, at every other point its detail d = u - P(u) where P is
/// the tensor-product Lagrange prediction from the next coarser level. The
/// tensor prediction is computed as separable subdivision (x, then y, then z).
/// Because there is no update step, every level's details depend only on the
/// input samples, so the forward transform is one pass per level.

#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/grid.h"

namespace wavamr {

/// Copies an input volume (input dims, x fastest) into the padded grid, filling
/// the padding past each bounded axis' end by a smooth extension: Lagrange
/// extrapolation of degree order-1 through the last `order` input points,
/// clamped to the input's range. @return values on the padded grid.
std::vector<double> padVolume(const GridHierarchy& grid, const double* input);

/// Copies the input's extent out of a padded-grid array.
std::vector<double> cropVolume(const GridHierarchy& grid, const double* padded);

/// Forward transform. @param values [in] samples on the padded grid.
/// @return coefficients in the in-place layout.
std::vector<double> forwardTransform(const GridHierarchy& grid, const std::vector<double>& values);

/// Inverse transform in place, up to level @p toLevel (default: all).
/// @param data [in] coefficients; [out] values at points of level <= toLevel,
///             details (unchanged) at points of finer levels.
void inverseTransform(const GridHierarchy& grid, std::vector<double>& data, int toLevel = -1);

/// Subdivision from level j-1 to level j on a compact array of the level-j grid
/// (dims count(a, j)): entries at level-(j-1) positions are read, all others are
/// overwritten by the tensor-product prediction.
void subdivideLevel(const GridHierarchy& grid, int j, std::vector<double>& levelGrid);

}  // namespace wavamr
