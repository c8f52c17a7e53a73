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
    /// How the finest level is evaluated.
    enum class Finest {
        Auto,       ///< whichever costs fewer multiply-adds (below). Default.
        Dense,      ///< build the whole finest grid
        PointWise,  ///< only at the nodes of the finest level
    };
    Finest finest = Finest::Auto;  ///< Default Auto.
    ProgressCallback progress;     ///< optional progress / interrupt. Default none.
};

/// Exact values of the thresholded field on every node: the inverse transform
/// of the kept coefficients at the nodes' fine points (the periodic duplicate
/// plane takes the values of plane 0). Not an interpolation from neighbouring
/// nodes: a node on a clip plane or a white circle gets the value decode(field)
/// has there, to round-off (the same sums in the same order: in practice the
/// same bits).
///
/// Implementation: the inverse runs on compact level grids (level j from
/// level j-1 by the transform's subdivideLevel, plus the level's details), so
/// at most two consecutive levels are held. The finest level is not built when
/// that is cheaper: then each of its nodes is the tensor prediction from the
/// level J-1 grid plus its own detail (looked up in the field). For sparse AMR
/// grids this holds about 1/8 of the fine grid instead of two copies of it.
/// @param nodes [in] node set of a tree over @p field's grid.
/// @param field [in] the field.
/// @param options [in] see NodeValueOptions.
/// @return one value per node, in node order.
/// @throws RuntimeError if the progress callback asks to stop.
std::vector<double> nodeValues(const AmrNodes& nodes, const WaveletField& field, const NodeValueOptions& options = {});

/// Convenience: nodeValues(amrNodes(tree), field).
std::vector<double> nodeValues(const AmrTree& tree, const WaveletField& field);

/// Peak memory, in bytes, that nodeValues(nodes, field) allocates (its level
/// grids and the result) for @p nodes on @p grid.
std::int64_t nodeValuesWorkBytes(const AmrNodes& nodes, const GridHierarchy& grid,
                                 NodeValueOptions::Finest finest = NodeValueOptions::Finest::Auto);

}  // namespace wavamr
