#pragma once
/// @file volume_sampler.h
/// Trilinear sampling of a uniform volume: the ground truth of every comparison.

#include "wavamr/render/sampler.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr {

/// Samples a uniform volume by trilinear interpolation of its points; one
/// region (the whole box) with step = the smallest spacing.
class VolumeSampler : public FieldSampler {
public:
    /// @pre volume has at least 2 points along every axis. @throws InputError otherwise.
    /// The volume must outlive the sampler.
    explicit VolumeSampler(const Volume& volume);

    WorldBox bounds() const override { return bounds_; }
    double finestStep() const override { return step_; }
    Span span(const RayContext& ray, double t) const override;
    void sample(const RayContext& ray, double t0, double dt, std::int64_t first, int n, double* values,
                SampleCounters& counters) const override;

    /// Trilinear value at world point @p p (clamped to the box).
    double value(Vec3 p) const;

private:
    const Volume& volume_;
    WorldBox bounds_;
    double step_ = 1;
    double inverseSpacing_[3] = {1, 1, 1};
};

}  // namespace wavamr
