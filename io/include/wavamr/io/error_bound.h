#pragma once
/// @file error_bound.h
/// The worst-case amplification of coefficient errors by the inverse transform,
/// and the point-wise error bound of a thresholded, quantised wavelet file that
/// follows from it (proof in docs/algorithms.md, "The constant").
///
/// The decoded field is linear in its coefficients, u = sum_k c_k psi_k, so an
/// error e_k on every detail coefficient changes u at fine point x by at most
/// sum_k |e_k| |psi_k(x)| <= max_k |e_k| * Lambda(x), with
///   Lambda(x) = sum over every detail wavelet psi_k of the grid of |psi_k(x)|,
/// and an error of at most e0 on every coarse value by e0 * L0(x),
///   L0(x) = sum over the level-0 scaling functions of |phi_k(x)|.
/// A detail dropped by the threshold errs by |d| <= eps*||u||, a kept one
/// quantised with step q by q/2: so max |u - u_file| <= Lambda * max(eps*||u||, q/2)
/// + L0 * qc/2 (qc the coarse values' step), and the bound is attained (up to
/// the coarse term) by a field whose dropped details sit at the threshold with
/// the signs of psi_k(x0) at the point x0 where Lambda is largest.

#include <array>
#include <cstdint>

#include "wavamr/wavelet/grid.h"

namespace wavamr {

/// Lambda and L0 of a grid (maxima over the fine grid's points).
struct Amplification {
    double details = 0.0;  ///< Lambda = max_x sum_k |psi_k(x)| over every detail wavelet
    double coarse = 0.0;   ///< L0 = max_x sum_k |phi_k(x)| over the level-0 scaling functions
    /// True: the maxima over every fine point (grids of at most exactPoints);
    /// false: an upper bound from per-axis maxima (larger grids: no loop over
    /// the fine grid), still a valid bound.
    bool exact = true;
    /// Exact only: a fine point (padded grid, x, y, z) where Lambda is largest.
    std::array<int, 3> at{0, 0, 0};
};

/// Tensor structure makes the per-level sums products of 1-D sums, which are
/// tabulated per axis (AxisBasis) — memory follows the axes, not the grid.
/// @param exactPoints grids of at most this many points get the exact maxima
///        (a loop over the fine grid), larger ones the per-axis bound. Default 2^22.
Amplification amplification(const GridHierarchy& grid, std::int64_t exactPoints = std::int64_t(1) << 22);
/// Work bytes of amplification(@p grid): the axes' basis tables and 1-D sums.
std::int64_t amplificationWorkBytes(const GridHierarchy& grid);

/// Point-wise bound on |u - u_file| for details thresholded at @p eps (relative)
/// of a field of norm @p normValue, quantised with step @p quantStep (0: not
/// quantised, values exact) and coarse values with code::coarseStep(quantStep):
/// Lambda * max(eps*normValue, quantStep/2) + L0 * coarseStep/2.
/// @p amp from amplification(grid).
double maxErrorBound(const Amplification& amp, double eps, double normValue, double quantStep);

}  // namespace wavamr
