#pragma once
/// @file field.h
/// The sparse wavelet field: coarse values plus the kept details of each level.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/wavelet/grid.h"

namespace wavamr {

/// How the field's scale ||u|| in the threshold |d| > eps*||u|| is measured.
enum class NormKind {
    Max,  ///< max |u| over the input (default)
    L2,   ///< root mean square of u over the input
};
const char* normName(NormKind n);
/// @throws InputError for anything but "max" or "l2".
NormKind parseNorm(const std::string& s);

/// A field held as coarse scaling coefficients and sparse wavelet details
/// (Eq. 1 of the seed paper). Details are stored in a cache-friendly order:
/// sorted by level, then family, then linear (padded fine-grid) index.
struct WaveletField {
    GridHierarchy grid;
    std::array<double, 3> origin{0, 0, 0};   ///< world position of fine index (0,0,0)
    std::array<double, 3> spacing{1, 1, 1};  ///< world distance between fine points
    std::string name = "u";                  ///< field (array) name
    double eps = 0.0;                        ///< relative threshold used (0: none)
    NormKind norm = NormKind::Max;
    double normValue = 0.0;                  ///< ||u|| of the input
    double inputMin = 0.0, inputMax = 0.0;   ///< range of the input samples
    std::string sourceType = "float64";      ///< sample type of the input (for reporting)

    std::vector<double> coarse;              ///< level-0 grid values, dims grid.count(a,0), x fastest
    std::vector<std::uint64_t> index;        ///< linear padded fine index of each kept detail
    std::vector<double> value;               ///< detail value
    /// Details of level j and family f are [groupOffset[j*8+f], groupOffset[j*8+f+1]).
    /// Size (J+1)*8+1; level 0 and family 0 are empty groups.
    std::vector<std::int64_t> groupOffset;

    std::int64_t detailCount() const { return std::int64_t(index.size()); }
    std::int64_t coarseCount() const { return std::int64_t(coarse.size()); }
    /// Kept points: coarse points plus kept details.
    std::int64_t keptCount() const { return coarseCount() + detailCount(); }
    /// sigma = kept points / points of the uniform input grid.
    double sigma() const { return double(keptCount()) / double(grid.inputCount()); }
    std::int64_t levelDetailCount(int j) const { return groupOffset[std::size_t(j * 8 + 8)] - groupOffset[std::size_t(j * 8)]; }

    /// Coefficients in the dense in-place layout of transform.h (zeros where no
    /// detail is kept).
    std::vector<double> toDense() const;

    /// Checks the invariants (sorted, unique, levels and families consistent,
    /// sizes). @throws InputError naming @p source when they do not hold.
    void validate(const std::string& source = "") const;
};

/// Builds a field from dense coefficients and a per-point keep mask (padded
/// grid; level-0 points are always kept whatever the mask says).
WaveletField fieldFromDense(const GridHierarchy& grid, const std::vector<double>& dense,
                            const std::vector<std::uint8_t>& keep);

/// Values on the level-L grid (L < 0: the finest), cropped to the input's
/// extent: the inverse transform of the kept coefficients.
/// @param[out] shape points per axis of the result (x, y, z).
std::vector<double> decode(const WaveletField& field, int level = -1, std::array<int, 3>* shape = nullptr);

}  // namespace wavamr
