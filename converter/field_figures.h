#pragma once
// Figures describing a wavelet field, shared by encode, info and convert.
#include <nlohmann/json.hpp>

#include "wavamr/wavelet/field.h"

namespace wavamr::cli {

/// dims, order, levels, eps, norm, points_total, points_kept, sigma, per-level counts.
nlohmann::json fieldFigures(const WaveletField& f);

}  // namespace wavamr::cli
