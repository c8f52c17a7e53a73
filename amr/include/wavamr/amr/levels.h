#pragma once
/// @file levels.h
/// TreeLevels: the cells of an AMR tree level by level, leaves and split cells
/// alike, in each level's own cell index space. The block-structured and octree
/// formats (Chombo boxes, VTK HyperTreeGrid, OpenVDB level grids) walk the tree
/// this way; building it also checks that the tree tiles its grid.
///
/// Cell index space of level j: cell (cx, cy, cz) has its lower corner at fine
/// coordinates (cx * stride(0, j), cy * stride(1, j), cz * stride(2, j)); there
/// are cellCount(grid, a, j) cells along axis a (tree.h). A cell of level j+1
/// has the parent (cx >> r0, cy >> r1, cz >> r2), r_a = 1 where axis a refines
/// at level j+1 (GridHierarchy::refines), else 0.
///
/// Cropped domain (what the exports write): the cells of a level whose lower
/// corner lies before the input's last sample on every bounded padded axis,
/// counted on the first (root) level and refined from there, so that it is a
/// box of whole root cells on every level. Where the padding is not a whole
/// number of root cells, the last root cells reach past the input's last
/// sample; the field there is the transform's smooth extension (transform.h).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/tree.h"

namespace wavamr {

/// The cells of one level that exist in a tree: its leaves and the cells split
/// into finer ones.
struct LevelCells {
    int level = 0;                     ///< tree level j
    std::array<int, 3> dims{1, 1, 1};  ///< cells per axis on the whole (padded) level
    /// Sorted linear cell indices cx + dims[0] * (cy + dims[1] * cz).
    std::vector<std::uint64_t> keys;
    std::vector<std::uint8_t> leaf;    ///< per key: 1 for a leaf, 0 for a split cell

    std::int64_t count() const { return std::int64_t(keys.size()); }
    std::uint64_t key(int cx, int cy, int cz) const {
        return std::uint64_t(cx) + std::uint64_t(dims[0]) * (std::uint64_t(cy) + std::uint64_t(dims[1]) * std::uint64_t(cz));
    }
    std::array<int, 3> cell(std::int64_t n) const;
    /// Position of @p key in keys, or -1 if the level has no such cell.
    std::int64_t find(std::uint64_t key) const;
};

/// Every level from @p first to the finest (grid.maxLevel()).
struct TreeLevels {
    int first = 0;
    std::vector<LevelCells> levels;  ///< levels[j - first]
    const LevelCells& at(int j) const { return levels[std::size_t(j - first)]; }
    std::int64_t leafCount() const;
};

/// Splits the tree into its levels, leaves coarser than @p first being treated
/// as split down to it (as refineTo does), and checks it on the way: level
/// offsets consistent, leaves sorted, unique, on their level's grid and inside
/// it, no cell both a leaf and split, every split cell with all its children,
/// and every cell of level @p first present: the leaves tile the padded grid.
/// @param tree [in] leaves (tree.h).
/// @param first [in] coarsest level to list. @pre 0 <= first <= grid.maxLevel().
/// @param format [in] named in error messages ("Chombo", "OpenVDB", ...).
/// @throws InputError "FORMAT: inconsistent AMR tree: WHAT" if the tree does not tile its grid.
TreeLevels treeLevels(const AmrTree& tree, int first, const std::string& format = "AMR");

/// Cells per axis of the cropped domain (file comment) on level @p level,
/// counted from root level @p rootLevel: bounded padded axes get
/// ceil((size-1) / stride(a, rootLevel)) root cells, periodic and unpadded axes
/// all of theirs, unit axes 1; then times 2^(level - rootLevel) on refining axes.
/// @pre rootLevel <= level, and every non-unit axis refines at every level
///      after rootLevel (rootLevel >= isotropicLevel(grid)).
std::array<int, 3> croppedCellDims(const GridHierarchy& grid, int rootLevel, int level);

/// True if the world spacing is the same along every axis of size > 1 (to a
/// relative 1e-9): the cells of an isotropic level are then cubes.
bool cubicCells(const GridHierarchy& grid, const std::array<double, 3>& spacing);

}  // namespace wavamr
