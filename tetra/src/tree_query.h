#pragma once
// Internal: the questions the conforming split asks of a tree and its node
// set: is a point a node, is a cell split, which nodes lie on a segment.
//
// Soundness of the pruned segment search (docs/tetra.md): on a dyadic segment
// of a leaf's boundary (length a power of two, aligned to it, its fixed
// coordinates on the leaf's grid), if any node lies strictly inside, the
// midpoint is a node. (Take a leaf K with that node as corner and K's
// deepest ancestor A whose extent along the segment's axis is at least the
// segment's: A is split along that axis next, A's interval along it is the
// segment's, and per-level anisotropy forces the fixed coordinates to be
// corner coordinates of A; so the midpoint is a corner of A's children.)
// Segments in a clip plane (a padded axis cut at its last index) are scanned
// point by point instead: their total length is bounded by the clip planes'
// area.
#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/amr/key_index.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"

namespace wavamr::tetra_detail {

class TreeQuery {
public:
    TreeQuery(const AmrTree& tree, const AmrNodes& nodes);

    const GridHierarchy& grid() const { return tree_.grid; }
    const AmrNodes& nodes() const { return nodes_; }
    /// Largest node coordinate per axis: size-1 (bounded), paddedSize (periodic), 0 (unit axes).
    int last(int a) const { return last_[a]; }
    /// Extent of a level-j cell along axis a (0 on unit axes).
    int ext(int a, int j) const { return ext_[std::size_t(j)][a]; }
    /// True if every axis of size > 1 refines going to level j.
    bool refinesAll(int j) const { return j >= 1 && j <= grid().maxLevel() && refinesAll_[std::size_t(j)]; }

    bool isNode(int x, int y, int z) const {
        if (x < 0 || y < 0 || z < 0 || x > last_[0] || y > last_[1] || z > last_[2]) return false;
        return nodes_.find(nodes_.key(x, y, z)) >= 0;
    }
    bool isNode(const std::array<int, 3>& p) const { return isNode(p[0], p[1], p[2]); }
    /// Membership of a key known to lie in the node index space.
    bool isNodeKey(std::uint64_t k) const { return nodes_.find(k) >= 0; }
    /// Id of a point known to be a node.
    std::int64_t nodeId(const std::array<int, 3>& p) const { return nodes_.indexOf(nodes_.key(p[0], p[1], p[2])); }

    /// True if the level-j cell with lower corner @p lo (on the level-j grid)
    /// is split, i.e. is a strict ancestor of a leaf. False for leaves, for
    /// cells inside a coarser leaf, and for cells outside the cropped domain.
    bool isSplit(int j, const std::array<int, 3>& lo) const;

    /// Appends, ascending, the coordinates u in (u0, min(u1, last(a))) at which
    /// p with p[a] = u is a node. [u0, u1] is a dyadic segment on a leaf's
    /// boundary (possibly crossing the clip plane of axis a); @p scan tests
    /// every point (for segments whose fixed coordinates lie in a clip plane).
    void segmentNodes(std::array<int, 3> p, int a, int u0, int u1, bool scan, std::vector<int>& out) const;

private:
    void segmentRec(std::array<int, 3>& p, int a, int lo, int hi, int end, std::vector<int>& out) const;

    const AmrTree& tree_;
    const AmrNodes& nodes_;
    std::array<int, 3> last_{0, 0, 0};
    std::array<int, 3> cellLimit_{1, 1, 1};  ///< cells with lower corner >= this are outside (cropped)
    std::vector<std::array<int, 3>> ext_;
    std::vector<char> refinesAll_;
    /// For levels j whose next level does not refine every axis: the split
    /// level-j cells (cell index x fastest), one key per cell that has finer
    /// leaves. Empty for the others, where a split shows as a node at the
    /// cell's (clamped) centre. Node membership is the node set's own lookup.
    std::vector<KeyIndex> splitCells_;
};

}  // namespace wavamr::tetra_detail
