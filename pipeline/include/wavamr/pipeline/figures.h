#pragma once
/// @file figures.h
/// Figures describing a wavelet field and solver blocks, shared by encode, info and convert.
#include <nlohmann/json.hpp>

#include "wavamr/io/wabbit.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// dims, padded_dims, periodic, axis_levels, origin, spacing, field,
/// source_type, order, levels, coarse_dims, eps, norm, norm_value, range,
/// points_total, points_kept, coarse_points, sigma, details_per_level.
nlohmann::json fieldFigures(const WaveletField& f);

/// The "solver" figures of WABBIT blocks: format, blocks, block_size, levels,
/// time, iteration, pruned, shared_node_mismatch.
nlohmann::json solverFigures(const WabbitData& d);

}  // namespace wavamr
