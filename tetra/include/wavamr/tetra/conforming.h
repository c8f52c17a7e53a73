#pragma once
/// @file conforming.h
/// Conforming (crack-free) tetrahedralisation of the AMR leaves: every face
/// between two leaves, whatever their levels, is triangulated the same way from
/// both sides, so hanging nodes are vertices on both sides and the piecewise
/// linear interpolant is continuous (no T-junctions; Schroeder, Geveci and
/// Malaterre 2004, "Compatible triangulations of spatial decompositions").
///
/// Construction (docs/tetra.md has the proofs):
///  1. Pieces. Each leaf face is cut into the faces of the leaves across it
///     that are finer (found by descending the split cells across the face);
///     a piece is the common face of two leaves, so both see the same piece.
///  2. Piece triangulation, a rule that depends only on the piece (its corners,
///     the nodes on its edges, its level), so both sides agree: a fan from the
///     first of its corners whose two edges carry no node, trying first the two
///     corners of even parity (sum of the corner's indices in units of the
///     piece's cell size); a piece with no node on its edges thus gets the
///     diagonal through its even corners. Pieces with no such corner get a
///     triangulation of the convex polygon that maximises the angle opposite
///     each chord (Delaunay-like), with no added point.
///  3. Leaf interior, without an added point where possible: five tetrahedra
///     (one central, four corners) when the six faces are plain and their
///     diagonals form the five-split of one parity (every leaf without hanging
///     nodes does); else a cone from a corner v over the triangles of the three
///     faces away from v, when the three faces at v are single pieces fanned
///     from v (the corner giving the fewest tetrahedra is used); else a cone
///     from one added point, the leaf's centre, over all its face triangles.
///     The centre's value is the thresholded field there (FieldEvaluator,
///     exact: the trilinear interpolant of decode(field)), never an average.
///
/// 2-D grids give triangles (each leaf's polygon of corners and edge nodes,
/// triangulated without added points); 1-D grids give lines. Cropped leaves
/// (padded bounded axes) and periodic axes (the seam plane is a boundary of
/// the emitted box, as in nodes.h) are handled.

#include <cstdint>
#include <vector>

#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of buildConformingMesh().
struct ConformingOptions {
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
    /// Indices of the leaves to mesh (ascending, each surviving cropping); empty:
    /// every cropped leaf. The tree and node set still decide how each leaf's
    /// faces are split, so a part of a tree is meshed as the whole tree meshes it
    /// when the tree holds every leaf that touches the part (convert --region).
    /// Default empty.
    std::vector<std::int64_t> leaves;
};

/// Figures of a conforming tetrahedralisation.
struct ConformingStats {
    std::int64_t leaves = 0;        ///< cropped leaves meshed
    std::int64_t fiveSplit = 0;     ///< leaves split into five tetrahedra
    std::int64_t cornerCone = 0;    ///< leaves meshed as a cone from one of their corners
    std::int64_t centreCone = 0;    ///< leaves that needed an added centre point
    std::int64_t extraPoints = 0;   ///< points added (= centreCone)
    std::int64_t cells = 0;         ///< tetrahedra (triangles in 2-D, lines in 1-D)
    std::int64_t hangingLeaves = 0; ///< leaves with at least one node on their boundary besides their corners
};

/// Builds the conforming mesh of the cropped leaves of @p tree, in tree order
/// (cells of one leaf are contiguous). Nodes keep their AmrNodes numbering and
/// values; added centre points follow, numbered in leaf order. Their nodeLevel
/// is the leaf's level + 1. cellLevel is the leaf's level. Every tetrahedron is
/// positively oriented (det(p1-p0, p2-p0, p3-p0) > 0). Deterministic: the same
/// mesh whatever the thread count.
/// @param tree [in] leaves (completeByBisection()).
/// @param nodes [in] amrNodes(tree).
/// @param values [in] nodeValues(nodes, field); moved into the mesh.
/// @param field [in] geometry, name, and the values of added points.
/// @param options [in] see ConformingOptions.
/// @param stats [out] if not null, the figures.
/// @throws InputError if values and nodes disagree in size; RuntimeError if the
///         progress callback asks to stop.
CellMesh buildConformingMesh(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values,
                             const WaveletField& field, const ConformingOptions& options = {},
                             ConformingStats* stats = nullptr);

}  // namespace wavamr
