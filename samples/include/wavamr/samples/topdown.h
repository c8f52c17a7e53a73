#pragma once
/// @file topdown.h
/// Top-down sparse sampling: the wavelet field of an analytic sample, computed
/// level by level from the function itself, never on the dense grid.
///
/// The transform has no update step, so the detail of a level-j point p is
/// d(p) = f(p) - P_j(f)(p), P_j the tensor Lagrange prediction from the level-(j-1)
/// grid, whose values are samples of f. sampleTopDown() evaluates f on the coarse
/// grid, then at each level computes d only at candidate points: all points of
/// levels with at most fullLevelPoints points, elsewhere the level-j points within
/// `margin` level-(j-1) cells of every level-(j-1) point whose detail exceeds
/// refineFactor * eps * ||u|| (the wavelet-tree rule with a safety margin). It
/// keeps the details above eps * ||u|| and closes the kept set under the
/// prediction stencils (computing the details of the closure points too).
///
/// Values are bit for bit those of the dense path (sample -> forwardTransform):
/// the same weights, summed in the same order (x, then y, then z). What can
/// differ, and why, is in docs/samples.md: a significant detail whose coarser
/// neighbourhood holds no detail above refineFactor * eps * ||u|| is never a
/// candidate (in particular where an axis starts refining late, on grids of
/// unequal axes, if that level exceeds axisStartPoints); ||u|| is the max over the evaluated points; padded points (sizes
/// that are not m 2^L + 1) hold f itself where the dense path extrapolates.
///
/// Memory follows the evaluated points and the details held, never the grid:
/// see sampleTopDownWorkBytes.

#include <cstdint>
#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/samples/samples.h"
#include "wavamr/wavelet/field.h"

namespace wavamr::samples {

/// Options of sampleTopDown().
struct TopDownOptions {
    int order = 4;               ///< wavelet order 2, 4 or 6. Default 4.
    double eps = 1e-2;           ///< relative threshold (> 0): keep |d| > eps * ||u||. Default 1e-2.
    int maxLevels = -1;          ///< cap on levels per axis; negative: as many as fit. Default -1.
    bool float32 = false;        ///< round every sample to float32 first (as `sample --dtype float32`). Default false.
    int margin = 2;              ///< candidates: level-j points within this many level-(j-1) cells of a
                                 ///< refined point (1: the cells that touch it, the plain tree rule;
                                 ///< 2: their neighbours too). 1..8. Default 2.
    double refineFactor = 0.1;   ///< refine below details with |d| > refineFactor * eps * ||u||; in (0, 1]. Default 0.1.
    std::int64_t fullLevelPoints = 1 << 18;  ///< levels with at most this many points are computed in full
                                             ///< (level 1 always is). Default 2^18 (a 65^3 level).
    std::int64_t axisStartPoints = 1 << 22;  ///< levels where an axis starts refining (grids of unequal
                                             ///< axes) are computed in full up to this many points. Default 2^22.
    std::int64_t maxSamples = 400000000;     ///< refuse (RuntimeError) rather than evaluate more points. Default 4e8.
    ProgressCallback progress;   ///< optional progress (percent of levels done) / interrupt.
};

/// What sampleTopDown() did.
struct TopDownStats {
    std::int64_t samples = 0;           ///< distinct points where the function was evaluated
    std::int64_t computed = 0;          ///< details computed (candidates and closure points)
    std::int64_t largestLevel = 0;      ///< most candidates of one level (held at once)
    std::int64_t held = 0;              ///< details held between levels (|d| > refineFactor * eps * ||u||)
    std::int64_t closureAdded = 0;      ///< kept points that only the stencil closure asked for
    std::vector<std::int64_t> computedPerLevel;  ///< [j]: details computed at level j (index 0 unused)
    std::int64_t workBytes = 0;         ///< sampleTopDownWorkBytes() of these counts
};

/// The wavelet field of @p sample (its grid, geometry, name and periodic axes),
/// thresholded at eps * ||u||, ||u|| = max |f| over the evaluated points inside
/// the grid (coarse points included; the dense encode takes the max over every
/// sample, so it is >= this one). inputMin/inputMax: the range of those points.
/// eps and norm (Max) are recorded as for encode(). sourceType: float32 or float64.
/// @param[out] stats if given, what was computed.
/// @throws InputError for a bad order, eps, margin or refineFactor, or a grid of more than 2^62 points.
/// @throws RuntimeError when more than options.maxSamples evaluations would be needed, or on interrupt.
WaveletField sampleTopDown(const AnalyticSample& sample, const TopDownOptions& options = {}, TopDownStats* stats = nullptr);

/// Peak work memory of sampleTopDown, in bytes, from what it computed: @p samples
/// evaluated points (the sample cache), the @p largestLevel candidates of one level,
/// @p held details held between levels, @p kept details of the result, for
/// @p order and dimension @p dim (stencil buffers). Never a function of the grid size.
std::int64_t sampleTopDownWorkBytes(std::int64_t samples, std::int64_t largestLevel, std::int64_t held, std::int64_t kept,
                                    int order, int dim);

}  // namespace wavamr::samples
