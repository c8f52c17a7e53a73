#pragma once
/// @file basis.h
/// Tabulated 1-D scaling functions of one axis, sampled on the fine grid.
///
/// The wavelet of level j at point k is the tensor product of the level-j
/// scaling functions of each axis (the tensor prediction of transform.h makes it
/// so): Phi^j_k(x) = prod_a phi^{la(j)}_{k_a}(x_a). Each 1-D function is the
/// subdivision limit of a delta, taken down to the fine grid and extended
/// linearly between fine points, so Eq. (1) evaluated anywhere equals the
/// trilinear interpolant of the decoded fine-grid values (exactly, not
/// approximately). Boundary functions (one-sided stencils) and periodic wrap are
/// tabulated like any other: every function of every level is stored, which
/// costs about 2*(2*order)*levels floats per fine point of the axis.

#include <vector>

#include "wavamr/wavelet/grid.h"

namespace wavamr {

class AxisBasis {
public:
    AxisBasis() = default;
    /// Tabulates every function of axis @p a of @p grid.
    AxisBasis(const GridHierarchy& grid, int a);

    int levels() const { return levels_; }  ///< axis-local levels L_a
    int fineSize() const { return n_; }
    bool periodic() const { return periodic_; }
    /// Functions on axis-local level la (la = 0 .. L_a).
    int count(int la) const { return counts_[std::size_t(la)]; }
    int stride(int la) const { return 1 << (levels_ - la); }
    /// Largest distance, in fine cells, from a function's centre to its support's end.
    int reach(int la) const { return reach_[std::size_t(la)]; }
    /// Value of function k of level la at fine index i (wraps on periodic axes).
    double sample(int la, int k, int i) const;
    /// Value at continuous fine coordinate x (linear between fine samples).
    double value(int la, int k, double x) const;

private:
    struct Fn {
        int lo = 0;   ///< fine index of values[0] (periodic: may be any, taken mod n)
        int len = 0;
        std::size_t offset = 0;
    };
    int n_ = 1;
    int levels_ = 0;
    bool periodic_ = false;
    std::vector<int> counts_, reach_;
    std::vector<std::size_t> levelStart_;
    std::vector<Fn> fns_;
    std::vector<double> values_;
};

}  // namespace wavamr
