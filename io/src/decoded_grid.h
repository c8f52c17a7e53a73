#pragma once
// Internal: the thresholded field decoded once on the whole padded fine grid
// (one dense inverse transform), sampled at grid points and trilinearly between
// them. Trilinear interpolation of the decoded grid is what FieldEvaluator's
// exact Eq. (1) summation gives (wavelet/evaluate.h), at a fraction of the cost,
// so the exporters use it for "the field at a cell centre".
#include <cstdint>
#include <vector>

#include "wavamr/wavelet/field.h"

namespace wavamr::detail {

class DecodedGrid {
public:
    /// Decodes @p field (8 bytes per padded fine point, plus the transform's work).
    explicit DecodedGrid(const WaveletField& field);
    const GridHierarchy& grid() const { return grid_; }
    /// Value at a fine grid point; periodic axes wrap (index paddedSize is 0).
    double node(int x, int y, int z) const;
    /// Trilinear value at fine coordinates inside the padded grid (periodic axes wrap).
    double at(double x, double y, double z) const;

private:
    GridHierarchy grid_;
    std::vector<double> v_;
};

}  // namespace wavamr::detail
