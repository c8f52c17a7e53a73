#pragma once
/// @file grid.h
/// The nested grid hierarchy of the interpolating wavelet transform.
///
/// Index space (DESIGN.md): the padded input grid is the finest level J, level 0
/// the coarsest. Indices are fine-grid indices (0 .. paddedSize-1 per axis).
/// Each axis has its own number of levels L_a <= J: going from fine to coarse all
/// axes coarsen together, and an axis stops once it reaches its coarse size while
/// the others go on. So axis a refines at levels J-L_a+1 .. J, and on level j its
/// points are spaced stride(a, j) = 2^min(J-j, L_a) fine cells apart.
///
/// Bounded axes keep both end points on every level: they need size m*2^L + 1.
/// Other sizes are embedded in the next admissible size (see chooseAxisLayout);
/// the extra points lie past the input's last index and are cropped on output.
/// Periodic axes need size m*2^L and are never padded: an axis whose size has
/// too few factors of two simply gets fewer levels.
///
/// A point belongs to level j if it lies on the level-j grid and not on level
/// j-1; its family (1..7 in 3-D) has bit a set where its index is odd along axis
/// a at level j. Unused axes of 1-D and 2-D grids have size 1 and no levels.

#include <array>
#include <cstdint>
#include <string>

namespace wavamr {

/// Layout of one axis.
struct AxisLayout {
    int size = 1;          ///< input points along the axis
    int paddedSize = 1;    ///< points in the transform's grid (>= size)
    int levels = 0;        ///< L_a: how many times the axis is coarsened
    bool periodic = false; ///< wraps around (no end point on the right)
};

/// Smallest admissible embedding of @p size points for a bounded or periodic axis.
///
/// Bounded: paddedSize = m*2^L + 1 with m in [order-1, 4*(order-1)+3] (at least
/// `order` coarse points, so every stencil has full order), the smallest such
/// size >= size, ties going to the larger L. Periodic: paddedSize = size, L the
/// largest with size divisible by 2^L and size/2^L >= order.
/// @param maxLevels caps L (negative: no cap).
AxisLayout chooseAxisLayout(int size, bool periodic, int order, int maxLevels = -1);

/// The grid hierarchy: three axes (unused ones of size 1), order and level count.
class GridHierarchy {
public:
    GridHierarchy() = default;
    /// @param dims input points per axis (x, y, z); 1 for unused axes.
    /// @param periodic per axis.
    /// @param order 2, 4 or 6.
    /// @param maxLevels cap on each axis' levels (negative: none).
    /// @throws InputError for a zero-size axis or an unsupported order.
    GridHierarchy(std::array<int, 3> dims, std::array<bool, 3> periodic, int order, int maxLevels = -1);

    int order() const { return order_; }
    int maxLevel() const { return maxLevel_; }  ///< J
    int dimension() const;                      ///< axes with size > 1
    const AxisLayout& axis(int a) const { return axes_[a]; }
    std::array<int, 3> dims() const { return {axes_[0].size, axes_[1].size, axes_[2].size}; }
    std::array<int, 3> paddedDims() const {
        return {axes_[0].paddedSize, axes_[1].paddedSize, axes_[2].paddedSize};
    }
    bool padded() const;
    std::int64_t paddedCount() const;  ///< points of the padded fine grid
    std::int64_t inputCount() const;   ///< points of the input grid

    /// Axis-local level of global level j: 0 while the axis is at its coarse size.
    int axisLevel(int a, int j) const {
        int la = j - (maxLevel_ - axes_[a].levels);
        return la < 0 ? 0 : la;
    }
    /// Spacing of level-j points along axis a, in fine cells.
    int stride(int a, int j) const { return 1 << (axes_[a].levels - axisLevel(a, j)); }
    /// True if axis a is refined going from level j-1 to level j.
    bool refines(int a, int j) const { return j >= 1 && axes_[a].levels >= maxLevel_ - j + 1; }
    /// Points of the level-j grid along axis a.
    int count(int a, int j) const {
        const AxisLayout& ax = axes_[a];
        int s = stride(a, j);
        return ax.periodic ? ax.paddedSize / s : (ax.paddedSize - 1) / s + 1;
    }
    std::int64_t levelCount(int j) const {
        return std::int64_t(count(0, j)) * count(1, j) * count(2, j);
    }

    /// Level of fine index i along axis a, as a global level (0 on the coarse grid).
    int indexLevel(int a, int i) const;
    /// Level of a point (the maximum over axes of indexLevel).
    int pointLevel(int i, int j, int k) const;
    /// Family of a point at its own level: bit a set where indexLevel(a) equals it.
    int family(int i, int j, int k) const;

    /// Linear fine (padded) index, x fastest.
    std::int64_t linear(int i, int j, int k) const {
        return i + std::int64_t(axes_[0].paddedSize) * (j + std::int64_t(axes_[1].paddedSize) * k);
    }
    void unlinear(std::int64_t idx, int& i, int& j, int& k) const {
        i = int(idx % axes_[0].paddedSize);
        idx /= axes_[0].paddedSize;
        j = int(idx % axes_[1].paddedSize);
        k = int(idx / axes_[1].paddedSize);
    }

    std::string describe() const;

private:
    std::array<AxisLayout, 3> axes_{};
    int order_ = 4;
    int maxLevel_ = 0;
};

}  // namespace wavamr
