#include "tetra_cells.h"

#include "wavamr/error.h"
#include "wavamr/tetra/conforming.h"
#include "wavamr/tetra/delaunay.h"

namespace wavamr {

CellMesh buildConformingCells(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values, const WaveletField& field,
                              ProgressCallback progress, nlohmann::json& figures, std::vector<std::int64_t> leaves) {
    ConformingOptions o;
    o.progress = std::move(progress);
    o.leaves = std::move(leaves);
    ConformingStats st;
    CellMesh m = buildConformingMesh(tree, nodes, std::move(values), field, o, &st);
    figures["conforming"] = {{"five_split", st.fiveSplit},
                             {"corner_cone", st.cornerCone},
                             {"centre_cone", st.centreCone},
                             {"extra_points", st.extraPoints},
                             {"hanging_leaves", st.hangingLeaves}};
    return m;
}

void requireDelaunay() {
    if (!delaunayAvailable())
        throw InputError("--cells delaunay needs the CGAL backend, and this wavamr was built with WAVAMR_USE_CGAL=OFF");
}

CellMesh buildDelaunayCells(const AmrNodes& nodes, std::vector<double> values, const WaveletField& field, ProgressCallback progress,
                            nlohmann::json& figures) {
    requireDelaunay();
    DelaunayOptions o;
    o.progress = std::move(progress);
    DelaunayStats st;
    CellMesh m = buildDelaunayMesh(nodes, std::move(values), field, o, &st);
    figures["delaunay"] = {{"flat_dropped", st.flatDropped}};
    return m;
}

std::int64_t delaunayWorkBytes(std::int64_t nodes) { return nodes * 700; }

std::int64_t conformingCellEstimate(std::int64_t leaves, int dim) {
    return dim >= 3 ? leaves * 6 : dim == 2 ? leaves * 2 : leaves;
}

}  // namespace wavamr
