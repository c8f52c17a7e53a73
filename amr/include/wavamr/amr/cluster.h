#pragma once
/// @file cluster.h
/// Box clustering of tagged cells (Berger and Rigoutsos 1991) for the
/// block-structured formats (Chombo): cover a set of cells on one level's
/// integer index space with few boxes of good efficiency.

#include <array>
#include <cstdint>
#include <vector>

namespace wavamr {

/// An index box, bounds inclusive (Chombo's convention).
struct IndexBox {
    std::array<int, 3> lo{0, 0, 0};
    std::array<int, 3> hi{-1, -1, -1};
    std::int64_t cells() const {
        std::int64_t n = 1;
        for (int a = 0; a < 3; ++a) n *= std::int64_t(hi[std::size_t(a)]) - lo[std::size_t(a)] + 1;
        return n;
    }
    bool contains(const std::array<int, 3>& p) const {
        for (int a = 0; a < 3; ++a)
            if (p[std::size_t(a)] < lo[std::size_t(a)] || p[std::size_t(a)] > hi[std::size_t(a)]) return false;
        return true;
    }
    bool operator==(const IndexBox& o) const { return lo == o.lo && hi == o.hi; }
};

/// Options of clusterBoxes().
struct ClusterOptions {
    /// Accept a box once tagged cells / box cells reaches this. Default 0.7.
    double efficiency = 0.7;
    /// Do not split a box below this many cells per axis (except where the
    /// domain is thinner). Default 2.
    int minSize = 2;
    /// Largest box side; larger boxes are cut (0: no limit). Default 0.
    int maxSize = 0;
};

/// Covers every tagged cell with boxes that do not overlap. Deterministic.
/// @param tags cell indices (x, y, z); duplicates allowed.
std::vector<IndexBox> clusterBoxes(std::vector<std::array<int, 3>> tags, const ClusterOptions& options = {});

/// Tagged cells / cells of the boxes (1 when there are no boxes).
double coveringEfficiency(const std::vector<IndexBox>& boxes, std::int64_t taggedCells);

}  // namespace wavamr
