#pragma once
/// @file sampler.h
/// The field-sampler interface of the ray caster. A sampler answers two
/// questions along a ray: which step length suits the region the ray is in
/// (and where that region ends), and what the field's values are at a run of
/// equally spaced points. The uniform volume (volume_sampler.h) and the direct
/// wavelet summation (wavelet_sampler.h) implement it; an AMR-tree sampler
/// plugs in the same way (its regions: the leaf cells, leaf to leaf).

#include <cmath>
#include <cstdint>

#include "wavamr/render/geometry.h"
#include "wavamr/render/transfer_function.h"

namespace wavamr {

/// A primary ray and the world size of a pixel along it (for screen-space
/// level-of-detail): footprint(t) = footprintBase + footprintSlope * t.
struct RayContext {
    Ray ray;                     ///< unit direction
    double footprintBase = 0;    ///< pixel size at t = 0 (orthographic: everywhere)
    double footprintSlope = 0;   ///< growth per unit distance (perspective)
    double footprint(double t) const { return footprintBase + footprintSlope * t; }
};

/// A region along a ray with one step length: from the queried t to @c end.
struct Span {
    double end = 0;   ///< ray parameter where the region ends (may be past the ray's exit)
    double step = 0;  ///< world step length suited to the region's resolution (> 0)
};

/// A region of the field along a ray and bounds on the field's values in it
/// (empty-space skipping: where the transfer function's extinction is 0 over
/// [lo, hi], no sample in the region can contribute).
struct ValueRegion {
    /// Open interval of the ray parameter whose points lie strictly inside the
    /// region (shrunk by a margin against round-off); enter < exit.
    double enter = 0, exit = 0;
    /// Bounds of the sampled field's values over the closed region: every
    /// value sample() returns for a point in it lies in [lo, hi] up to round-off.
    double lo = 0, hi = 0;
};

/// Work counters, summed over all samples (deterministic integers).
struct SampleCounters {
    std::int64_t samples = 0;         ///< field evaluations
    std::int64_t termsSummed = 0;     ///< wavelet terms added (wavelet sampler)
    std::int64_t termsSkipped = 0;    ///< wavelet terms left out by the screen-space rule
    std::int64_t termsVisited = 0;    ///< wavelet nodes looked at (summed or not: support missing the sample)
};

/// Front-to-back emission-absorption compositing of one ray (raycast.h's
/// formula), shared by the ray caster and the samplers' own marches
/// (FieldSampler::march) so that both add a sample the same way, bit for bit.
struct RayComposite {
    double T = 1.0;            ///< transmittance so far
    double r = 0, g = 0, b = 0;///< radiance so far
    /// Adds the sample of value @p v standing for a slab of length @p d.
    /// @return true once the transmittance is below @p minTransmittance (stop the ray).
    bool add(double v, double d, const TransferLookup& tf, double minTransmittance) {
        const double a = tf.extinction(v);
        if (a <= 0) return false;
        const double alpha = 1.0 - std::exp(-a * d);
        Rgb c;
        tf.color(v, c);
        const double w = T * alpha;
        r += w * c.r;
        g += w * c.g;
        b += w * c.b;
        T *= 1.0 - alpha;
        return T < minTransmittance;
    }
};

/// What FieldSampler::march is asked to do: the ray caster's adaptive
/// stepping (raycast.h) with these settings.
struct MarchSettings {
    double stepFactor = 0.5;        ///< RenderOptions::stepFactor
    double minTransmittance = 1e-3; ///< RenderOptions::minTransmittance
    bool skip = true;               ///< empty-space skipping allowed (and the transfer function has zero intervals)
    /// RenderOptions::emptyCuts: spans also end where the ray enters and
    /// leaves a region the sampler's bounds show empty (zero extinction), so
    /// that an empty region is crossed at once rather than region by region;
    /// moves the sample positions of the spans next to it.
    bool emptyCuts = false;
};

/// Counters of one march (added to RenderStats by the ray caster).
struct MarchCounters {
    std::int64_t spans = 0;       ///< merged spans marched
    std::int64_t skipped = 0;     ///< samples not taken (their region's bounds meet only zero extinction)
    std::int64_t terminated = 0;  ///< 1 if the ray stopped by the transmittance threshold
};

/// A field the ray caster can sample. Implementations are immutable after
/// construction and safe to call from many threads at once.
class FieldSampler {
public:
    virtual ~FieldSampler() = default;
    /// World box the field occupies; rays are clipped to it.
    virtual WorldBox bounds() const = 0;
    /// Step length of the finest resolution anywhere (used for fixed stepping).
    virtual double finestStep() const = 0;
    /// The region that the ray enters at parameter @p t (just past t) and its
    /// step length. @pre the point ray.at(t) is in or on bounds().
    virtual Span span(const RayContext& ray, double t) const = 0;
    /// Values at the @p n points ray.at(t0 + double(first + i) * dt), i = 0..n-1,
    /// into @p values (the position of a sample depends on its index in the run
    /// from t0 only, not on how the run is cut into calls).
    /// @param[in,out] counters incremented by the work done.
    virtual void sample(const RayContext& ray, double t0, double dt, std::int64_t first, int n, double* values,
                        SampleCounters& counters) const = 0;
    /// The region that holds the point ray.at(@p t) and its value bounds. A
    /// sampler may answer with a larger region (a block of leaves) when @p tf
    /// has no extinction over its bounds, else with the smallest one it has.
    /// @return false where the sampler has none there (then nothing is skipped);
    /// true only if ray.at(t) itself lies in (enter, exit). Default: false.
    virtual bool valueRegion(const RayContext& ray, double t, const TransferLookup& tf, ValueRegion& region) const {
        (void)ray;
        (void)t;
        (void)tf;
        (void)region;
        return false;
    }
    /// Optional fast path of the adaptive ray caster: the whole ray from
    /// @p t0 to @p t1 in one call, with the generic loop's spans (span(),
    /// merged while the step is the same), sample positions and compositing
    /// (@p acc), so that the image is the generic loop's; a sampler can then
    /// find each region once instead of once per question. @p acc starts
    /// empty (T = 1). @return false where the sampler has none (the caller
    /// then runs the generic loop; nothing was added). Default: false.
    virtual bool march(const RayContext& ray, double t0, double t1, const TransferLookup& tf, const MarchSettings& settings,
                       RayComposite& acc, SampleCounters& counters, MarchCounters& marchCounters) const {
        (void)ray;
        (void)t0;
        (void)t1;
        (void)tf;
        (void)settings;
        (void)acc;
        (void)counters;
        (void)marchCounters;
        return false;
    }
};

}  // namespace wavamr
