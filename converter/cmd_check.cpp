// wavamr check MESH.vtu [--json] [--cells tetra|triangle]
// Conformity (cracks) and quality of a simplex mesh: tetra/check.h.
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/vtk_read_mesh.h"
#include "wavamr/tetra/check.h"

namespace wavamr::cli {

namespace {
struct CheckArgs {
    Common common;
    std::string input, cells = "tetra";
};
}  // namespace

void addCheckCommand(CLI::App& app) {
    auto a = std::make_shared<CheckArgs>();
    CLI::App* cmd = app.add_subcommand("check", "Check a tetrahedral mesh (.vtu/.vtk) for cracks (unmatched interior faces), inverted cells and quality");
    cmd->add_option("mesh", a->input, "VTK unstructured grid (.vtu or legacy .vtk)")->required();
    cmd->add_option("--cells", a->cells, "Cells the mesh must hold: tetra (default) or triangle (2-D meshes)")
        ->check(CLI::IsMember({"tetra", "triangle"}));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        VtkReadOptions ro;
        ro.requireCellType = true;
        ro.required = a->cells == "triangle" ? CellType::Triangle : CellType::Tetra;
        Stopwatch readTime;
        const CellMesh mesh = readVtkMesh(a->input, ro);  // our own strict readers (wavamr::io), no VTK
        const double tRead = readTime.seconds();
        Progress bar(a->common, "check");
        MeshCheckOptions co;
        co.progress = bar.callback();
        Stopwatch checkTime;
        const MeshCheck c = checkMesh(mesh, co);
        const double tCheck = checkTime.seconds();
        std::string why;
        isConforming(c, &why, co.volumeTolerance);
        nlohmann::json j;
        j["input"] = a->input;
        j["cell_type"] = cellTypeName(mesh.cellType);
        j["cells"] = c.cells;
        j["points"] = c.points;
        j["used_points"] = c.usedPoints;
        j["duplicate_points"] = c.duplicatePoints;
        j["faces"] = c.faces;
        j["boundary_faces"] = c.boundaryFaces;
        j["unmatched_interior_faces"] = c.unmatchedInteriorFaces;
        j["overused_faces"] = c.overusedFaces;
        j["folded_faces"] = c.foldedFaces;
        j["inverted"] = c.inverted;
        j["volume"] = c.volume;
        j["domain_volume"] = c.domainVolume;
        j["volume_relative_error"] = c.domainVolume > 0 ? (c.volume - c.domainVolume) / c.domainVolume : 0.0;
        j["domain_lo"] = c.domainLo;
        j["domain_hi"] = c.domainHi;
        j["min_cell_volume"] = c.minCellVolume;
        j["max_cell_volume"] = c.maxCellVolume;
        j[c.dimension == 3 ? "min_dihedral_deg" : "min_angle_deg"] = c.minDihedralDeg;
        j[c.dimension == 3 ? "max_dihedral_deg" : "max_angle_deg"] = c.maxDihedralDeg;
        j["cells_below_10deg"] = c.cellsBelowDeg[0];
        j["cells_below_20deg"] = c.cellsBelowDeg[1];
        j["cells_below_30deg"] = c.cellsBelowDeg[2];
        j["max_aspect"] = c.maxAspect;
        j["mean_aspect"] = c.meanAspect;
        j["conforming"] = c.conforming;
        if (!c.conforming) j["why"] = why;
        j["bytes"] = fileBytes(a->input);
        j["seconds_read"] = tRead;
        j["seconds_check"] = tCheck;
        j["seconds"] = total.seconds();
        j["peak_rss_bytes"] = peakRssBytes();
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
