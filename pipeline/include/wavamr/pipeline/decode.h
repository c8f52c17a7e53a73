#pragma once
/// @file decode.h
/// The field on the grid of one level, over a box of the domain: what
/// `decode --level L --region R` writes and what `report` compares against when
/// its input has no uniform ground truth. Memory follows the points decoded
/// (the sparse inverse, wavelet/sparse.h), never the fine grid.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "wavamr/amr/restrict.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// A box of level-L grid points inside the input's extent.
struct DecodeBox {
    int level = 0;                    ///< the level L whose grid is decoded
    std::array<int, 3> first{0, 0, 0};  ///< fine index of the box's first point, per axis
    std::array<int, 3> stride{1, 1, 1}; ///< spacing of level-L points, in fine cells (GridHierarchy::stride)
    std::array<int, 3> shape{1, 1, 1};  ///< points per axis (x, y, z)
    std::int64_t count() const { return std::int64_t(shape[0]) * shape[1] * shape[2]; }
};

/// The level-@p level points of the smallest box of that grid that holds
/// @p region (fine coordinates, restrict.h) rounded outward, clipped to the
/// input's extent 0..size-1 (so trilinear interpolation of the points covers
/// the whole region inside the domain). Without a region: every level point in
/// the input's extent, the points decode(field, level) returns.
/// @param level 0..grid.maxLevel(); negative: the finest.
/// @throws InputError when the region holds no point of the input's extent.
DecodeBox decodeBox(const GridHierarchy& grid, int level, const std::optional<FineRegion>& region = std::nullopt);

/// Values of @p field at the points of @p box (x fastest): the values that
/// decode(field, box.level) has there, bit for bit (valuesAt: the same sums in
/// the same order; a coarser level's values are not changed by finer levels).
/// @param field [in] the field.
/// @param box [in] from decodeBox over @p field's grid.
/// @return box.count() values, x fastest, then y, then z.
std::vector<double> decodeRegion(const WaveletField& field, const DecodeBox& box);

/// Peak bytes decodeRegion(field, box) allocates: the points' fine indices (8
/// bytes a point) and valuesAtWorkBytes (which holds the result, 8 bytes a point).
std::int64_t decodeRegionWorkBytes(const WaveletField& field, const DecodeBox& box);

/// Peak bytes decode(field, level) allocates: the dense coefficients of the whole
/// padded fine grid (8 bytes a padded point) and the cropped result. This is the
/// dense oracle; it follows the fine grid, not the data.
std::int64_t decodeWorkBytes(const GridHierarchy& grid, int level = -1);

}  // namespace wavamr
