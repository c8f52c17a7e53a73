#pragma once
/// @file raycast.h
/// Emission-absorption ray casting (Eq. 3-4 of the seed paper), front to back.
///
/// Each ray is clipped to the sampler's box and cut into the sampler's spans
/// (consecutive spans with the same step are merged); a span of length l with
/// step h gets n = ceil(l / h) equal steps d = l / n, sampled at their
/// midpoints. With colour C_i = C(f_i) and extinction a_i = a(f_i) at sample i,
///     alpha_i = 1 - exp(-a_i d_i),
///     I = sum_i C_i alpha_i prod_{j<i} (1 - alpha_j),
/// which is Eq. (4) with a_i d_i replaced by the opacity of a slab of constant
/// extinction a_i and thickness d_i: equal to it to first order, exact for
/// piecewise-constant a, and never above 1 however large a_i d_i is.
/// A ray stops once its transmittance prod (1 - alpha_j) is below a threshold.
///
/// Empty-space skipping (RenderOptions::skipEmpty): before a run of samples the
/// sampler is asked for the region around the next sample and bounds on the
/// field there; when the transfer function's extinction is 0 over the bounds,
/// the samples strictly inside the region are passed over. They are the same
/// sample positions as without skipping and each would have had a_i = 0 (no
/// contribution, transmittance unchanged), so the image is the same bytes.

#include <cstdint>

#include "wavamr/parallel.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/image.h"
#include "wavamr/render/sampler.h"
#include "wavamr/render/transfer_function.h"

namespace wavamr {

/// Options of renderImage().
struct RenderOptions {
    /// Step length as a fraction of the local step hint (the sampler's span
    /// step; for the uniform volume the smallest spacing). Default 0.5.
    double stepFactor = 0.5;
    /// Adaptive stepping: follow the sampler's per-region steps. false: the
    /// same step, stepFactor * finestStep(), everywhere. Default true.
    bool adaptive = true;
    /// Early ray termination once the transmittance is below this. 0: never. Default 1e-3.
    double minTransmittance = 1e-3;
    /// Empty-space skipping: samples in a region whose value bounds
    /// (FieldSampler::valueRegion) meet only zero extinction are not taken.
    /// Exact: such samples would add nothing, so the image is the same bytes
    /// with it on or off; only the sample count falls. Default true.
    bool skipEmpty = true;
    /// With adaptive steps, let the sampler march each ray itself where it
    /// can (FieldSampler::march: the AMR sampler walks the leaves once per
    /// ray instead of locating each leaf for every question): the same spans,
    /// sample positions and compositing as the generic loop. false: the
    /// generic loop always (to compare and to measure). Default true.
    bool samplerMarch = true;
    /// With the sampler's own march and a transfer function with zero
    /// intervals: spans end where the ray enters and leaves a block whose
    /// value bounds meet only zero extinction (the AMR sampler's macro cells
    /// of about 8 leaves), and such a block is one span, so that empty space
    /// is crossed block by block instead of leaf by leaf. The samples of the
    /// spans next to such a block move (up to half a step): the image changes
    /// by about what a different step would change (docs/rendering.md). Skipping
    /// on or off gives the same bytes (the empty blocks are then sampled at
    /// the finest step). false: the generic loop's spans, byte for byte. Default true.
    bool emptyCuts = true;
    ProgressCallback progress;  ///< optional progress (called from worker threads, serialised).
};

/// Figures of one rendering.
struct RenderStats {
    std::int64_t rays = 0;        ///< pixels whose ray hits the box
    std::int64_t samples = 0;     ///< field samples taken
    std::int64_t termsSummed = 0; ///< wavelet terms summed (wavelet sampler)
    std::int64_t termsSkipped = 0;///< wavelet terms skipped by the screen-space rule
    std::int64_t termsVisited = 0;///< wavelet nodes looked at
    std::int64_t terminated = 0;  ///< rays stopped early by the transmittance threshold
    std::int64_t spans = 0;       ///< merged spans marched
    std::int64_t skipped = 0;     ///< samples not taken by empty-space skipping
    std::int64_t regionQueries = 0;///< value-region look-ups of empty-space skipping
};

/// Renders @p sampler seen by @p camera through @p tf. Parallel over 16x16
/// tiles; every pixel is computed by the same code whatever the thread count,
/// so the image is identical for any number of threads.
/// @param[out] stats optional figures.
RadianceImage renderImage(const FieldSampler& sampler, const Camera& camera, const TransferFunction& tf,
                          const RenderOptions& options = {}, RenderStats* stats = nullptr);

/// The colour of one ray (its 4 radiance values, see RadianceImage).
/// @param[in,out] counters incremented by the work done.
void castRay(const FieldSampler& sampler, const RayContext& ray, const TransferLookup& tf, const RenderOptions& options,
             double out[4], SampleCounters& counters, RenderStats& stats);

}  // namespace wavamr
