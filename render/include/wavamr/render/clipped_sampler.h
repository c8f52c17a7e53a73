#pragma once
/// @file clipped_sampler.h
/// A sampler seen through a box: the same values, steps and counters, with its
/// bounds clipped to the box, so that rays (and a camera framed on the bounds)
/// cover only that part of the field (`render --region`).

#include <algorithm>

#include "wavamr/render/sampler.h"

namespace wavamr {

/// @p inner restricted to @p box (world coordinates).
/// @pre the box meets inner.bounds() (else bounds() is an empty box: lo > hi
///      on some axis, and every ray misses it); @p inner outlives this object.
class ClippedSampler : public FieldSampler {
public:
    ClippedSampler(const FieldSampler& inner, const WorldBox& box) : inner_(inner) {
        const WorldBox b = inner.bounds();
        bounds_.lo = {std::max(b.lo.x, box.lo.x), std::max(b.lo.y, box.lo.y), std::max(b.lo.z, box.lo.z)};
        bounds_.hi = {std::min(b.hi.x, box.hi.x), std::min(b.hi.y, box.hi.y), std::min(b.hi.z, box.hi.z)};
    }
    WorldBox bounds() const override { return bounds_; }
    double finestStep() const override { return inner_.finestStep(); }
    Span span(const RayContext& ray, double t) const override { return inner_.span(ray, t); }
    void sample(const RayContext& ray, double t0, double dt, std::int64_t first, int n, double* values,
                SampleCounters& counters) const override {
        inner_.sample(ray, t0, dt, first, n, values, counters);
    }
    bool valueRegion(const RayContext& ray, double t, const TransferLookup& tf, ValueRegion& region) const override {
        return inner_.valueRegion(ray, t, tf, region);
    }
    bool march(const RayContext& ray, double t0, double t1, const TransferLookup& tf, const MarchSettings& settings,
               RayComposite& acc, SampleCounters& counters, MarchCounters& marchCounters) const override {
        return inner_.march(ray, t0, t1, tf, settings, acc, counters, marchCounters);  // t0, t1 already clipped to the box
    }

private:
    const FieldSampler& inner_;
    WorldBox bounds_;
};

}  // namespace wavamr
