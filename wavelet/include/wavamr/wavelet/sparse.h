#pragma once
/// @file sparse.h
/// Sparse point sets of the grid hierarchy: stencil closure, WaveletField
/// ordering, and the inverse transform evaluated only where it is asked for.
///
/// Nothing here allocates by the fine grid's size (GridHierarchy::paddedCount):
/// memory follows the points given and the points their stencils reach.
///
/// Points are padded linear fine indices (GridHierarchy::linear, x fastest).
/// On periodic axes they must already be wrapped (index < paddedSize per axis).

#include <cstdint>
#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/grid.h"

namespace wavamr {

/// Closes a set of points under the prediction stencils: for every point of
/// level j >= 1 in the set, every point of level >= 1 of its tensor prediction
/// stencil (on the level-(j-1) grid; one-sided at bounded ends, wrapped on
/// periodic axes) is in the set too, recursively down to level 1. Level-0
/// points are implicit (always kept as the coarse grid) and are not returned.
/// This is the closure step of keepMask/closeKeepMask (threshold.h), done on a
/// list instead of a mask of the whole grid.
///
/// Memory: about 24 bytes per point of the result (per-level hash sets and the
/// sorted output) plus the input; nothing sized by the fine grid.
/// @param grid [in] the hierarchy.
/// @param points [in] padded linear fine indices, any order, duplicates allowed.
/// @pre every index < grid.paddedCount().
/// @return the sorted unique indices of every point of level >= 1 in the closure.
std::vector<std::uint64_t> closeUnderStencils(const GridHierarchy& grid, std::vector<std::uint64_t> points);

/// Sorts points into WaveletField order: by level, then family, then linear
/// index; drops duplicates and level-0 points.
/// @param grid [in] the hierarchy.
/// @param points [in] padded linear fine indices, any order.
/// @param groupOffset [out] WaveletField::groupOffset for the result: size
///        (J+1)*8+1, points of level j and family f at [groupOffset[j*8+f], groupOffset[j*8+f+1]).
/// @return the sorted points.
std::vector<std::uint64_t> sortToFieldOrder(const GridHierarchy& grid, std::vector<std::uint64_t> points,
                                            std::vector<std::int64_t>& groupOffset);

}  // namespace wavamr
