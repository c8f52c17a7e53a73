#pragma once
/// @file evaluate.h
/// Point evaluation of a wavelet field by direct summation (Eq. 1 of the seed
/// paper), optionally from a partial inverse to a coarser level and with the
/// paper's support cutoffs.

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "wavamr/wavelet/basis.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of FieldEvaluator.
struct EvaluateOptions {
    /// Level whose grid holds the scaling coefficients (partial inverse up to it);
    /// negative: level 0, the field's own coarse grid. Default -1.
    int coarseLevel = -1;
    /// Support cutoff xi_0 of the scaling functions, in units of their level's
    /// spacing: phi(xi) is taken as 0 for |xi| > xi_0. 0: exact. Default 0.
    double scalingCutoff = 0.0;
    /// Support cutoff of the wavelets, likewise. 0: exact. Default 0.
    double waveletCutoff = 0.0;
};

/// Values on the level-L grid (dense, dims count(a, L)) of the partial inverse.
std::vector<double> partialInverse(const WaveletField& field, int level);

/// Evaluates a field anywhere by Eq. (1). Without cutoffs the result equals the
/// trilinear interpolant of decode(field) at that point (to round-off).
class FieldEvaluator {
public:
    explicit FieldEvaluator(const WaveletField& field, EvaluateOptions options = {});

    /// Value at continuous fine-grid coordinates (index units; 0 .. size-1 per axis).
    double at(double x, double y, double z) const { return at(x, y, z, nullptr); }
    /// As at(), also counting the nonzero terms summed (scaling + wavelet).
    double at(double x, double y, double z, std::int64_t* terms) const;
    /// Value at world coordinates (origin + spacing * index).
    double atWorld(double x, double y, double z) const;

    int coarseLevel() const { return coarseLevel_; }
    const AxisBasis& basis(int a) const { return basis_[a]; }

private:
    const WaveletField& field_;
    EvaluateOptions opt_;
    int coarseLevel_ = 0;
    std::array<AxisBasis, 3> basis_;
    std::vector<double> coarseValues_;  ///< level-L grid values
    std::unordered_map<std::uint64_t, double> details_;
};

}  // namespace wavamr
