#pragma once
/// @file nodes.h
/// The AMR node set: the unique corners of the leaf cells after cropping, shared
/// by every mesh built from a tree.
///
/// Node index space. Nodes are fine-grid points with coordinates
///   0 .. size-1          on bounded axes (the input's extent: padding cropped),
///   0 .. paddedSize      on periodic axes (index paddedSize is a duplicate of
///                        plane 0, emitted so that viewers see a closed box),
///   0                    on unit axes.
/// dims() gives these extents; keys are linear indices over them, x fastest.
///
/// Cropping (bounded axes padded past the input, GridHierarchy::padded()): a
/// leaf whose lower corner is at or past the input's last index on some axis
/// lies wholly outside and is dropped; a leaf crossing the last index is
/// clipped there. The clipped corners are new nodes on the clip plane; their
/// values come from the field's inverse transform at those fine points (exact,
/// never averaged from the cell's corners; see evaluate.h).

#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/amr/key_index.h"
#include "wavamr/amr/tree.h"

namespace wavamr {

/// Fine-coordinate box of a cropped leaf: lo[a] <= hi[a] (equal on unit axes).
struct CellBox {
    std::array<int, 3> lo{0, 0, 0};
    std::array<int, 3> hi{0, 0, 0};
};

/// Box of leaf @p t after cropping to the input's extent.
/// @return false if the leaf lies wholly outside the input (it is dropped).
bool croppedLeafBox(const AmrTree& tree, std::int64_t t, CellBox& box);

/// Indices of the leaves that survive cropping, in tree order.
std::vector<std::int64_t> croppedLeaves(const AmrTree& tree);

/// The node set: sorted unique keys with expected O(1) rank lookup.
///
/// Storage (KeyIndex, key_index.h): the sorted keys and a hash table of the
/// occupied blocks of 64 consecutive keys (a run along x) with their masks and
/// ranks: 8 bytes per node plus 36 per block, so 9 to 44 bytes per node
/// whatever the extent of the node index space (bytes()); nothing is sized by
/// the fine grid.
class AmrNodes {
public:
    AmrNodes() = default;
    /// Node extents per axis (see the file comment).
    std::array<int, 3> dims() const { return dims_; }
    std::int64_t count() const { return index_.size(); }
    /// Nodes that are distinct grid points: count() less the periodic duplicates.
    std::int64_t distinctCount() const { return distinct_; }
    /// Sorted linear node keys (x fastest over dims()).
    const std::vector<std::uint64_t>& keys() const { return index_.keys(); }
    std::uint64_t key(int x, int y, int z) const {
        return std::uint64_t(x) + std::uint64_t(dims_[0]) * (std::uint64_t(y) + std::uint64_t(dims_[1]) * std::uint64_t(z));
    }
    /// Fine coordinates of node @p n. @pre 0 <= n < count().
    std::array<int, 3> coord(std::int64_t n) const;
    /// Index of the node with key @p k, or -1 if it is not a node (any @p k,
    /// also past the node index space).
    std::int64_t find(std::uint64_t k) const { return index_.find(k); }
    /// Index of a node known to exist. @pre find(k) >= 0.
    std::int64_t indexOf(std::uint64_t k) const { return index_.find(k); }
    /// Bytes held.
    std::int64_t bytes() const { return index_.bytes(); }

    friend AmrNodes amrNodes(const AmrTree& tree);

private:
    std::array<int, 3> dims_{1, 1, 1};
    KeyIndex index_;
    std::int64_t distinct_ = 0;
};

/// The corners of the cropped leaves of @p tree. Built from the leaves alone:
/// corner keys are collected per chunk of leaves, sorted, deduplicated and
/// merged (collectKeys), then indexed; deterministic.
AmrNodes amrNodes(const AmrTree& tree);

/// Peak bytes amrNodes(tree) allocates, the result included: estimated from
/// the leaves per level (the node count is not known before the build).
std::int64_t amrNodesWorkBytes(const AmrTree& tree);

/// Level of each node (GridHierarchy::pointLevel of its fine point; the
/// periodic duplicate plane has the level of plane 0).
std::vector<std::uint8_t> nodeLevels(const AmrNodes& nodes, const GridHierarchy& grid);

}  // namespace wavamr
