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
/// Memory: O(input + result), about 16 to 48 bytes per point of the result
/// (per-level hash sets at load <= 1/2, the per-level sorted lists and the
/// output) plus a copy of the input; nothing sized by the fine grid.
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

/// Options of valuesAt().
struct SparseInverseOptions {
    /// log2 of a brick's edge, in points of its level's grid (1..6). Bricks are
    /// the dense tiles the sparse inverse computes in. Default 3 (8^3 points).
    int brickLog2 = 3;
    /// Optional progress / interrupt, called once per level. Default none.
    ProgressCallback progress;
};

/// Values of the inverse transform at the given points: the values that
/// decode(field) has on the padded fine grid (before cropping), bit for bit.
///
/// Only what the requested points need is evaluated: each level's grid is
/// covered by bricks (dense tiles of 2^brickLog2 points per axis) where a
/// requested point of that level lies or where a finer brick's prediction
/// stencils reach; a brick is computed from the coarser level's bricks by the
/// transform's own separable subdivision (x, then y, then z pass, each stencil
/// summed from q = 0 up) plus the level's details, so every value is the same
/// sum in the same order as in inverseTransform. At most two consecutive
/// levels' bricks are held; a brick that no finer brick needs is not kept, and
/// one with few requested points is evaluated point by point instead.
/// @param field [in] the field (stencil-closed or not: missing details are 0).
/// @param points [in] padded linear fine indices, any order, duplicates allowed.
/// @param options [in] see SparseInverseOptions.
/// @pre points.size() < 2^32.
/// @return one value per point, in the order of @p points.
/// @throws InputError for a point outside the padded grid.
/// @throws RuntimeError if the progress callback asks to stop.
std::vector<double> valuesAt(const WaveletField& field, const std::vector<std::uint64_t>& points,
                             const SparseInverseOptions& options = {});

/// Peak bytes that valuesAt(field, points, options) allocates: its plan (brick
/// lists per level), the point-to-brick index (8 bytes a point), two levels of
/// bricks, per-thread scratch and the result (8 bytes a point). Computed by
/// building the plan alone, which costs O(points + bricks), never the fine grid.
std::int64_t valuesAtWorkBytes(const WaveletField& field, const std::vector<std::uint64_t>& points,
                               const SparseInverseOptions& options = {});

/// The same from the grid alone (the work does not depend on the detail values).
std::int64_t valuesAtWorkBytes(const GridHierarchy& grid, const std::vector<std::uint64_t>& points,
                               const SparseInverseOptions& options = {});

}  // namespace wavamr
