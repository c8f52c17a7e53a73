#pragma once
/// @file restrict.h
/// A part of an AMR tree: the leaves that meet a box of the fine index space
/// (what `--region` keeps), and the coarsest tiling around such a part (what the
/// block-structured and octree formats need, since they describe a tree that
/// covers its whole grid).

#include <array>
#include <cstdint>

#include "wavamr/amr/tree.h"

namespace wavamr {

/// A closed box of the fine index space, in (fractional) fine coordinates:
/// fine index i of axis a lies at world origin[a] + spacing[a] * i.
struct FineRegion {
    std::array<double, 3> lo{0, 0, 0};
    std::array<double, 3> hi{0, 0, 0};
};

/// True if the cropped box of leaf @p t (croppedLeafBox) overlaps @p region
/// with positive length on every axis of size > 1 (lo < region.hi and
/// hi > region.lo there; unit axes are ignored). A leaf dropped by cropping
/// meets nothing.
bool leafMeetsRegion(const AmrTree& tree, std::int64_t t, const FineRegion& region);

/// The leaves of @p tree that meet @p region (leafMeetsRegion), in tree order;
/// the grid is the tree's. The result is a tree with holes: it tiles only the
/// leaves it keeps. O(leaves) time; memory: the result.
AmrTree leavesInRegion(const AmrTree& tree, const FineRegion& region);

/// The leaves of @p tree whose closed cropped box meets the closed box
/// @p region (touching counts), in tree order: the leaves of a region with
/// every neighbour across a face, edge or corner when @p region is the bounding
/// box of the region's leaves (regionLeafBounds).
AmrTree leavesTouchingRegion(const AmrTree& tree, const FineRegion& region);

/// The bounding box of the cropped boxes of the leaves of @p part (an empty
/// box at 0 when it has none).
FineRegion regionLeafBounds(const AmrTree& part);

/// Peak bytes leavesInRegion(tree, ...) allocates: at most 8 per leaf of @p tree
/// (the result), plus the level offsets.
std::int64_t leavesInRegionWorkBytes(const AmrTree& tree);

/// The coarsest tiling of the grid that keeps every leaf of @p part: the cells
/// that are neither a kept leaf nor an ancestor of one are merged into the
/// coarsest cells that hold no kept leaf (children of the kept leaves'
/// ancestors, or level-0 cells). So `part`'s leaves are leaves of the result and
/// every other leaf of the result holds none of them.
/// @param part [in] leaves that do not overlap (a subset of a tiling, e.g. leavesInRegion()).
/// @return a tree that tiles the padded grid (sorted, as tree.h).
AmrTree coarsestTiling(const AmrTree& part);

/// Peak bytes coarsestTiling(part) allocates: the ancestors of the kept leaves
/// (8 bytes each, at most one per leaf per coarser level, about leaves/(2^d-1)
/// shared), the covering cells ((2^d - 1) per ancestor) and the level-0 cells,
/// 8 bytes each, and the sorted copy of a level.
std::int64_t coarsestTilingWorkBytes(const AmrTree& part);

}  // namespace wavamr
