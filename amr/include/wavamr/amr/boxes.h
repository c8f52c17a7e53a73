#pragma once
/// @file boxes.h
/// Block-structured levels from an AMR tree (for Chombo's HDF5 layout):
/// per level, boxes that cover the region the tree refines to that level,
/// properly nested, refinement ratio 2.
///
/// Levels. Block level 0 is tree level rootLevel (isotropicLevel(grid): from
/// there on every axis refines at every level, so the ratio is 2 on all axes);
/// block level b is tree level rootLevel + b. Level 0 is the cropped domain
/// (levels.h). Level b >= 1 covers the tree's cells of level rootLevel + b,
/// i.e. the children of the split cells of level rootLevel + b - 1.
///
/// Clustering is done one level down, on the split cells (Chombo's
/// BRMeshRefine does the same): the boxes of level b are the level-(b-1)
/// cluster boxes refined by 2, so every box is a union of whole parent cells
/// and the tree's region of level b, which comes in complete sibling groups,
/// is covered without cutting a group. Proper nesting: the tags of level b-1
/// are its split cells plus the level-(b+1) boxes coarsened to level b, grown
/// by nestingBuffer cells and clipped to the domain, then coarsened again;
/// so level b+1 lies inside level b with that margin (except at the domain's
/// boundary), working from the finest level down.

#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/amr/cluster.h"
#include "wavamr/amr/levels.h"

namespace wavamr {

/// Options of levelBoxes().
struct BoxOptions {
    /// Clustering efficiency target, tagged cells / box cells (cluster.h). Default 0.7.
    double efficiency = 0.7;
    /// Smallest box side when clustering, in cells of the next coarser level
    /// (so 2 cells of the level per unit). Default 2.
    int minSize = 2;
    /// Largest box side in cells of the level (0: no limit); also tiles level 0. Default 0.
    int maxSize = 0;
    /// Margin of proper nesting, in cells of the coarser level. Default 1.
    int nestingBuffer = 1;
};

/// Boxes of one block level.
struct LevelBoxes {
    int treeLevel = 0;             ///< the tree level the block level holds
    IndexBox domain;                    ///< the cropped domain on this level (cell indices, inclusive)
    std::vector<IndexBox> boxes;        ///< non-overlapping, inside the domain; unit axes span 0..0
    std::int64_t treeCells = 0;    ///< cells of the tree on this level inside the domain (the region to cover)
    std::int64_t boxCells = 0;     ///< cells of the boxes
    /// treeCells / boxCells (1 when there are no boxes).
    double efficiency() const { return boxCells == 0 ? 1.0 : double(treeCells) / double(boxCells); }
};

/// The block levels of a tree, coarsest first; as many as the tree has levels
/// with cells inside the domain finer than @p levels.first.
/// @param levels [in] treeLevels(tree, rootLevel).
/// @param grid [in] the tree's grid. @pre levels.first >= isotropicLevel(grid).
/// @param options [in] see BoxOptions.
/// Deterministic (clusterBoxes is).
std::vector<LevelBoxes> levelBoxes(const TreeLevels& levels, const GridHierarchy& grid, const BoxOptions& options = {});

/// True if every cell of @p fine (indices of the finer level, ratio 2 on the
/// axes where @p refine is set) lies in the union of the disjoint @p coarse
/// boxes, with a margin of @p buffer coarse cells except where the margin
/// leaves @p domain (the coarse level's domain).
bool properlyNested(const std::vector<IndexBox>& fine, const std::vector<IndexBox>& coarse, const IndexBox& domain, std::array<bool, 3> refine, int buffer);

}  // namespace wavamr
