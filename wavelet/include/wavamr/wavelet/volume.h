#pragma once
/// @file volume.h
/// A uniform volume: the input of encode and the ground truth of every comparison.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wavamr {

/// Samples on a regular grid, x fastest (VTK image order).
struct Volume {
    std::array<int, 3> dims{1, 1, 1};         ///< points per axis (x, y, z); 1 for unused axes
    std::array<double, 3> origin{0, 0, 0};    ///< world position of sample (0,0,0)
    std::array<double, 3> spacing{1, 1, 1};   ///< world distance between samples
    std::vector<double> values;               ///< dims[0]*dims[1]*dims[2] samples
    std::string dtype = "float64";            ///< sample type it came from: uint8, int16, uint16, float32, float64, ...
    std::string name = "u";                   ///< array name

    std::int64_t count() const { return std::int64_t(dims[0]) * dims[1] * dims[2]; }
    double at(int i, int j, int k) const { return values[std::size_t(i + std::int64_t(dims[0]) * (j + std::int64_t(dims[1]) * k))]; }
};

}  // namespace wavamr
