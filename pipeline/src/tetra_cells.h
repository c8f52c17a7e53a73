#pragma once
// Internal to pipeline/: the crack-free cell kinds of convertField (--cells conforming|delaunay):
// thin wrappers over tetra/ that also record their figures.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// buildConformingMesh(); figures gets "conforming": {five_split, corner_cone,
/// centre_cone, extra_points, hanging_leaves}.
/// @param leaves the leaves to mesh (ConformingOptions::leaves; empty: all).
CellMesh buildConformingCells(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values, const WaveletField& field,
                              ProgressCallback progress, nlohmann::json& figures, std::vector<std::int64_t> leaves = {});

/// buildDelaunayMesh(); figures gets "delaunay": {flat_dropped}.
/// @throws InputError when the build has no CGAL backend (the option is refused).
CellMesh buildDelaunayCells(const AmrNodes& nodes, std::vector<double> values, const WaveletField& field, ProgressCallback progress,
                            nlohmann::json& figures);

/// Refuses --cells delaunay in a build without CGAL (before any work).
void requireDelaunay();

/// Bytes CGAL holds while triangulating @p nodes points (measured: about
/// 700 bytes per point for the vertices, cells and the sorted copy).
std::int64_t delaunayWorkBytes(std::int64_t nodes);

/// Cells of the conforming split, estimated for the memory prediction: six
/// per leaf (the measured count is 0.9-1.1x the six-tetra split's on smooth
/// fields; the exact count is known only after the split).
std::int64_t conformingCellEstimate(std::int64_t leaves, int dim);

}  // namespace wavamr
