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
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// Exact values of the thresholded field on every node: the inverse transform
/// of the kept coefficients sampled at the nodes' fine points (the periodic
/// duplicate plane takes the values of plane 0). Not an interpolation from
/// neighbouring nodes: a node on a clip plane or a white circle gets the same
/// value as decode(field) there, to round-off.
///
/// Implementation: one dense inverse transform of the padded grid (toDense +
/// inverseTransform in place), then a gather. Memory: about 2 doubles per
/// padded fine point while it runs, freed on return.
/// @param nodes [in] node set of a tree over @p field's grid.
/// @param field [in] the field.
/// @return one value per node, in node order.
/// @throws RuntimeError if the progress callback asks to stop.
std::vector<double> nodeValues(const AmrNodes& nodes, const WaveletField& field, const NodeValueOptions& options = {});

/// Convenience: nodeValues(amrNodes(tree), field).
std::vector<double> nodeValues(const AmrTree& tree, const WaveletField& field);

/// Peak extra memory, in bytes, that nodeValues() needs for @p field's grid.
std::int64_t nodeValuesWorkBytes(const GridHierarchy& grid);

}  // namespace wavamr
