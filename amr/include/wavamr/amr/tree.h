#pragma once
/// @file tree.h
/// AmrTree: the leaf cells of a node-centred AMR tree over the level grids of a
/// GridHierarchy (DESIGN.md, seed paper section 5.5).
///
/// Cells. A cell of level j spans one level-j grid interval on each axis: its
/// lower corner is a level-j grid point and its extent along axis a is
/// cellExtent(grid, a, j) = stride(a, j) fine cells (0 on unit axes of 1-D and
/// 2-D grids, whose cells are flat). A level-j cell splits into children of
/// level j+1 only along the axes that refine at level j+1
/// (GridHierarchy::refines), so it has 2, 4 or 8 children; anisotropic grids,
/// whose axes start refining at different levels, are handled the same way.
/// Root cells are the level-0 grid's cells.
///
/// Periodic axes: the level-j grid has count(a, j) points and as many cells;
/// the last cell wraps, its upper corner index is paddedSize (which is the same
/// point as index 0). Meshes emit that plane as a duplicate (see nodes.h).
///
/// Bounded axes may be padded past the input's extent (GridHierarchy::padded());
/// the tree covers the padded grid, and meshes are cropped (see nodes.h).
///
/// Storage: leaves sorted by level, then by the linear padded fine index of
/// their lower corner (x fastest, so z, y, x lexicographic order), with the
/// offsets of each level's run. 8 bytes per leaf.

#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/wavelet/grid.h"

namespace wavamr {

/// The leaf cells of an AMR tree.
struct AmrTree {
    GridHierarchy grid;
    /// Lower corner of each leaf: linear padded fine index (GridHierarchy::linear).
    std::vector<std::uint64_t> corner;
    /// Leaves of level j are [levelOffset[j], levelOffset[j+1]); size maxLevel()+2.
    std::vector<std::int64_t> levelOffset;

    std::int64_t leafCount() const { return std::int64_t(corner.size()); }
    std::int64_t levelLeafCount(int j) const {
        return levelOffset[std::size_t(j + 1)] - levelOffset[std::size_t(j)];
    }
    /// Level of leaf @p t (binary search over the level offsets).
    /// @pre 0 <= t < leafCount().
    int leafLevel(std::int64_t t) const;
    /// Fine coordinates of the lower corner of leaf @p t.
    std::array<int, 3> leafLower(std::int64_t t) const;
};

/// Cells of level @p j along axis @p a: count(a, j) on periodic axes,
/// count(a, j) - 1 on bounded axes, 1 on unit axes (size 1).
int cellCount(const GridHierarchy& grid, int a, int j);

/// Extent of a level-@p j cell along axis @p a, in fine cells: stride(a, j),
/// or 0 on unit axes.
int cellExtent(const GridHierarchy& grid, int a, int j);

/// Cells of the whole level-@p j grid (product of cellCount over the axes).
std::int64_t levelCellCount(const GridHierarchy& grid, int j);

/// First level from which every non-unit axis refines at every finer level:
/// maxLevel() minus the smallest axis level count among the axes of size > 1.
/// Formats that need a refinement ratio of 2 on all axes (Chombo, HTG) treat
/// the cells coarser than it as split down to it (see refineTo).
int isotropicLevel(const GridHierarchy& grid);

/// The same tiling with every leaf coarser than @p level split into its
/// descendants of that level (finer leaves unchanged); the result is still
/// sorted. @pre 0 <= level <= grid.maxLevel().
AmrTree refineTo(const AmrTree& tree, int level);

/// True if the two grids are the same hierarchy: sizes, padding, periodicity,
/// levels per axis and order (a tree made for one field fits the other).
bool sameGrid(const GridHierarchy& a, const GridHierarchy& b);

/// The uniform tree: every cell of level @p level is a leaf.
AmrTree uniformTree(const GridHierarchy& grid, int level);

}  // namespace wavamr
