#pragma once
/// @file delaunay.h
/// Delaunay tetrahedralisation of the AMR nodes with CGAL (conforming by
/// construction: a Delaunay triangulation is a simplicial complex). Grid
/// points are massively co-spherical; CGAL's exact predicates with symbolic
/// perturbation give one valid triangulation, independent of the insertion
/// order. Built only with WAVAMR_USE_CGAL (see delaunayAvailable()).

#include <cstdint>
#include <vector>

#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// True when the library was built with the CGAL backend.
bool delaunayAvailable();

/// Options of buildDelaunayMesh().
struct DelaunayOptions {
    ProgressCallback progress;  ///< optional progress / interrupt (checked between stages). Default none.
};

/// Figures of a Delaunay tetrahedralisation.
struct DelaunayStats {
    std::int64_t cells = 0;       ///< tetrahedra (triangles in 2-D) emitted
    std::int64_t flatDropped = 0; ///< finite cells of zero volume found and not emitted (expected 0)
};

/// Delaunay mesh of the node set: 3-D grids give tetrahedra, 2-D grids
/// triangles (counter-clockwise in the plane of the two used axes), 1-D grids
/// lines. Points and values are the nodes' (no point added). Cells are sorted
/// by their vertex ids so the output does not depend on CGAL's internal order;
/// tetrahedra are positively oriented. cellLevel is the highest level of the
/// cell's vertices.
/// @param nodes [in] amrNodes(tree) (integer fine coordinates: exact input to CGAL).
/// @param values [in] nodeValues(nodes, field); moved into the mesh.
/// @param field [in] geometry and name; its grid is the nodes' grid.
/// @param options [in] see DelaunayOptions.
/// @param stats [out] if not null, the figures.
/// @throws RuntimeError when built without CGAL, or if the progress callback asks to stop.
CellMesh buildDelaunayMesh(const AmrNodes& nodes, std::vector<double> values, const WaveletField& field,
                           const DelaunayOptions& options = {}, DelaunayStats* stats = nullptr);

}  // namespace wavamr
