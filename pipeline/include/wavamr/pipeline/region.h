#pragma once
/// @file region.h
/// `--region X0,X1,Y0,Y1,Z0,Z1`: a box of the domain, in world coordinates,
/// that restricts a job (convert, render, report) to the part of the field a
/// scene needs, so that memory and time follow the region, not the file.

#include <array>
#include <string>

#include "wavamr/amr/restrict.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// A box in world coordinates (the input's origin and spacing: fine index i of
/// axis a lies at origin[a] + spacing[a] * i).
struct Region {
    std::array<double, 3> lo{0, 0, 0};
    std::array<double, 3> hi{0, 0, 0};
    /// False when only X and Y were given: the z axis is not restricted (2-D inputs).
    bool hasZ = true;
};

/// Parses "X0,X1,Y0,Y1,Z0,Z1" or "X0,X1,Y0,Y1" (world coordinates).
/// @throws InputError naming --region for anything else, or X0 >= X1 (etc.),
///         or a number that is not finite.
Region parseRegion(const std::string& text);

/// "X0,X1,Y0,Y1,Z0,Z1" as parseRegion reads it (shortest round-trip numbers).
std::string regionText(const Region& region);

/// The region on the fine index space of @p grid placed at @p origin with
/// @p spacing (the unit axes of 1-D and 2-D grids are not restricted).
/// @throws InputError naming --region when it does not meet the domain (the
///         node extent: 0..size-1 on bounded axes, 0..paddedSize on periodic
///         ones) with positive length on every axis of size > 1, or when a
///         3-D grid gets no Z range.
FineRegion fineRegion(const Region& region, const GridHierarchy& grid, const std::array<double, 3>& origin,
                      const std::array<double, 3>& spacing);

/// fineRegion over a field's grid, origin and spacing.
FineRegion fineRegion(const Region& region, const WaveletField& field);

/// The world box of the domain (the node extent, see fineRegion) clipped to
/// @p region, per axis: lo[a], hi[a].
Region clippedDomain(const Region& region, const WaveletField& field);

}  // namespace wavamr
