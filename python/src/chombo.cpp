// wavamr._amr_levels: the block-structured levels of the Chombo export
// (io/chombo_export.h buildChombo, amr/boxes.h) in memory, for wavamr.to_yt.
#include <pybind11/stl.h>

#include "bindings.h"
#include "wavamr/amr/complete.h"
#include "wavamr/error.h"
#include "wavamr/io/chombo_export.h"

namespace wavamr::python {

namespace {

py::dict amrLevels(const Field& f, double boxEfficiency, int maxBoxSize) {
    if (!(boxEfficiency > 0 && boxEfficiency <= 1)) throw InputError("--box-efficiency: must be in (0, 1]");
    if (maxBoxSize < 0) throw InputError("--max-box-size: must be >= 0");
    ChomboExportOptions o;
    o.boxes.efficiency = boxEfficiency;
    o.boxes.maxSize = maxBoxSize;
    ChomboExportFigures fig;
    ChomboFile file = withoutGil([&](ProgressCallback stop) {
        o.progress = stop;
        // The tree as convert has it: the input's own leaves (WABBIT) or completed by bisection.
        const WaveletField& w = f.loaded.field;
        if (!f.loaded.tree.corner.empty()) return buildChombo(w, f.loaded.tree, o, &fig);
        CompleteOptions co;
        co.progress = stop;
        return buildChombo(w, completeByBisection(w, co), o, &fig);
    });
    const int dim = file.spaceDim;
    py::list levels;
    for (std::size_t l = 0; l < file.levels.size(); ++l) {
        ChomboLevel& cl = file.levels[l];
        std::vector<std::int64_t> boxes;
        for (const IndexBox& b : cl.boxes)
            for (int a = 0; a < dim; ++a) boxes.push_back(b.lo[std::size_t(a)]);
        std::vector<std::int64_t> his;
        for (const IndexBox& b : cl.boxes)
            for (int a = 0; a < dim; ++a) his.push_back(b.hi[std::size_t(a)]);
        py::array_t<std::int64_t> lo({py::ssize_t(cl.boxes.size()), py::ssize_t(dim)});
        py::array_t<std::int64_t> hi({py::ssize_t(cl.boxes.size()), py::ssize_t(dim)});
        std::copy(boxes.begin(), boxes.end(), lo.mutable_data());
        std::copy(his.begin(), his.end(), hi.mutable_data());
        py::dict d;
        d["dx"] = cl.dx;
        d["tree_level"] = fig.levels.size() > l ? fig.levels[l].treeLevel : int(l);
        d["lo"] = lo;
        d["hi"] = hi;
        d["domain_lo"] = std::vector<int>(cl.probDomain.lo.begin(), cl.probDomain.lo.begin() + dim);
        d["domain_hi"] = std::vector<int>(cl.probDomain.hi.begin(), cl.probDomain.hi.begin() + dim);
        const py::ssize_t n = py::ssize_t(cl.data.size());
        d["data"] = ownedArray(std::move(cl.data), {n});
        levels.append(d);
    }
    py::dict out;
    out["levels"] = levels;
    out["dim"] = dim;
    out["axes"] = std::vector<int>(fig.axes.begin(), fig.axes.begin() + dim);
    out["domain_cells"] = std::vector<int>(fig.domainCells.begin(), fig.domainCells.begin() + dim);
    out["periodic"] = std::vector<bool>(file.periodic.begin(), file.periodic.begin() + dim);
    out["embedded"] = fig.embedded;
    return out;
}

}  // namespace

void bindChombo(py::module_& m) {
    m.def("_amr_levels", &amrLevels, py::arg("field"), py::arg("box_efficiency") = 0.7, py::arg("max_box_size") = 0, R"doc(
The block-structured AMR levels of the field as ``convert`` writes them to Chombo HDF5
(io/chombo_export.h buildChombo), without a file: a dict with ``dim``, ``axes`` (the field
axis of each Chombo axis), ``domain_cells`` (level-0 cells per Chombo axis), ``periodic`` and
``levels``: per level ``dx`` (world), ``tree_level``, ``lo``/``hi`` (boxes x dim inclusive
cell indices of the level), ``domain_lo``/``domain_hi`` and ``data``: every box's cell-centred
values one box after another, each in Fortran order (i fastest), owned by the array (no copy).
World coordinates of a level's cell i: origin (of the Chombo axis) + i * dx.)doc");
}

}  // namespace wavamr::python
