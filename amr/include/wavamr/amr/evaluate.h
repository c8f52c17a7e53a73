#pragma once
/// @file evaluate.h
/// Values of the field on every AMR node (seed paper, section 5.5: "an inverse
/// wavelet transform is performed on all the nodes of the obtained AMR grid").

#include <vector>

#include "wavamr/amr/nodes.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of nodeValues().
struct NodeValueOptions {
    /// How the values are computed. Every mode gives the same values (the same
    /// sums in the same order); they differ in memory and time.
    enum class Finest {
        Sparse,     ///< valuesAt (wavelet/sparse.h) at the nodes: memory follows the nodes. Default.
        Auto,       ///< dense level grids (test oracle): Dense or PointWise, whichever costs fewer multiply-adds
        Dense,      ///< dense level grids (test oracle): build the whole finest grid
        PointWise,  ///< dense level grids (test oracle) up to J-1, the finest level's nodes one by one
    };
    Finest finest = Finest::Sparse;  ///< Default Sparse.
    ProgressCallback progress;       ///< optional progress / interrupt. Default none.
};

/// Exact values of the thresholded field on every node: the inverse transform
/// of the kept coefficients at the nodes' fine points (the periodic duplicate
/// plane takes the values of plane 0). Not an interpolation from neighbouring
/// nodes: a node on a clip plane or a white circle gets the value decode(field)
/// has there, bit for bit (the same sums in the same order).
///
/// Implementation (Finest::Sparse): valuesAt over the nodes' fine points, so
/// only the bricks of each level's grid that the nodes' stencils reach are
/// computed; memory follows the nodes, never the fine grid. The other modes run
/// the inverse on whole compact level grids (at most two consecutive levels
/// held) and are kept as oracles for tests: they allocate by the fine grid.
/// @param nodes [in] node set of a tree over @p field's grid.
/// @param field [in] the field.
/// @param options [in] see NodeValueOptions.
/// @return one value per node, in node order.
/// @throws RuntimeError if the progress callback asks to stop.
std::vector<double> nodeValues(const AmrNodes& nodes, const WaveletField& field, const NodeValueOptions& options = {});

/// Convenience: nodeValues(amrNodes(tree), field).
std::vector<double> nodeValues(const AmrTree& tree, const WaveletField& field);

/// The padded linear fine index of every node (GridHierarchy::linear), the
/// periodic duplicate plane folded onto plane 0: the points nodeValues
/// evaluates. 8 bytes a node.
std::vector<std::uint64_t> nodeFinePoints(const AmrNodes& nodes, const GridHierarchy& grid);

/// Peak memory, in bytes, that nodeValues(nodes, field) allocates in mode
/// @p finest for @p nodes on @p grid: for Sparse, the nodes' fine points plus
/// valuesAtWorkBytes (which holds the result); for the dense oracles, their
/// level grids and the result.
std::int64_t nodeValuesWorkBytes(const AmrNodes& nodes, const GridHierarchy& grid,
                                 NodeValueOptions::Finest finest = NodeValueOptions::Finest::Sparse);

}  // namespace wavamr
