// Without the CGAL backend (WAVAMR_USE_CGAL=OFF) Delaunay meshes are unavailable.
#ifndef WAVAMR_HAVE_CGAL
#include "wavamr/error.h"
#include "wavamr/tetra/delaunay.h"

namespace wavamr {

bool delaunayAvailable() { return false; }

CellMesh buildDelaunayMesh(const AmrNodes&, std::vector<double>, const WaveletField&, const DelaunayOptions&, DelaunayStats*) {
    throw RuntimeError("Delaunay meshes need the CGAL backend: this build has WAVAMR_USE_CGAL=OFF");
}

}  // namespace wavamr
#endif
