// The conversion stages and the tables of output formats and cell kinds
// (convert.h). Moved here from converter/cmd_convert.cpp unchanged in what
// they compute and report, so that convert, report and the benchmarks share
// them; the region (LoadedField::region) is the one addition.
#include "wavamr/pipeline/convert.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>

#include "tetra_cells.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/restrict.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/chombo_export.h"
#include "wavamr/io/htg.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/io/vtkhdf.h"

// 1 where the build has the part that needs the library (pipeline/CMakeLists.txt).
#ifndef WAVAMR_HAVE_VTK
#define WAVAMR_HAVE_VTK 1
#endif
#ifndef WAVAMR_HAVE_OPENVDB
#define WAVAMR_HAVE_OPENVDB 1
#endif
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wabbit_export.h"
#include "wavamr/pipeline/figures.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/pipeline/stages.h"

namespace wavamr {

namespace {

/// State shared by the stages; figures collects the JSON output.
struct ConvertJob {
    ConvertJob(const ConvertOptions& a, nlohmann::json f) : args(a), figures(std::move(f)), log(&figures) {}
    const ConvertOptions& args;
    WaveletField field;
    AmrTree tree;
    AmrNodes nodes;
    /// Solver blocks, while they are the source of the node values (WABBIT input without --eps).
    std::unique_ptr<WabbitData> wabbit;
    /// --cells conforming under a region: the leaves of `tree` to mesh (the
    /// tree also holds their neighbours, which decide the split of their faces).
    std::vector<std::int64_t> meshLeaves;
    long long maxMemory = 0;
    nlohmann::json figures;
    /// Stage timing and peak memory: seconds_<stage> and peak_rss_bytes_<stage>.
    StageLog log;
    /// pct of the stage mapped to [lo, hi] of the whole command.
    /// @return true when the caller's callback asks to stop (the stage then
    ///         throws "interrupted", through reportProgress or its callback).
    bool progress(double lo, double hi, double pct) const {
        return args.progress && args.progress(lo + (hi - lo) * pct / 100.0);
    }
};

// ---- cell kinds (mesh formats) ----------------------------------------------
struct CellKind {
    const char* name;
    /// Cell type and cells per leaf for a grid of this dimension.
    std::function<CellType(int dim)> type;
    std::function<std::int64_t(std::int64_t leaves, int dim)> cellCount;
    std::function<CellMesh(ConvertJob&, std::vector<double> values, ProgressCallback)> build;
    /// Working memory of the build beyond the mesh it returns (optional).
    std::function<std::int64_t(const ConvertJob&)> workBytes = {};
    /// Refuses the kind before any work (optional).
    std::function<void()> validate = {};
};

CellMesh buildLeafMesh(ConvertJob& job, std::vector<double> values, ProgressCallback cb, LeafCells mode) {
    MeshOptions o;
    o.cells = mode;
    o.progress = std::move(cb);
    return buildCellMesh(job.tree, job.nodes, std::move(values), job.field, o);
}

const std::vector<CellKind>& cellKinds() {
    static const std::vector<CellKind> kinds = {
        {"tetra", [](int d) { return leafCellType(LeafCells::SixTetra, d); },
         [](std::int64_t n, int d) { return n * cellsPerLeaf(LeafCells::SixTetra, d); },
         [](ConvertJob& j, std::vector<double> v, ProgressCallback cb) { return buildLeafMesh(j, std::move(v), std::move(cb), LeafCells::SixTetra); }},
        {"voxel", [](int d) { return leafCellType(LeafCells::Box, d); },
         [](std::int64_t n, int d) { return n * cellsPerLeaf(LeafCells::Box, d); },
         [](ConvertJob& j, std::vector<double> v, ProgressCallback cb) { return buildLeafMesh(j, std::move(v), std::move(cb), LeafCells::Box); }},
        // Crack-free kinds (tetra/, converter/tetra_cells.cpp).
        {"conforming", [](int d) { return leafCellType(LeafCells::SixTetra, d); }, conformingCellEstimate,
         [](ConvertJob& j, std::vector<double> v, ProgressCallback cb) {
             return buildConformingCells(j.tree, j.nodes, std::move(v), j.field, std::move(cb), j.figures, j.meshLeaves);
         }},
        {"delaunay", [](int d) { return leafCellType(LeafCells::SixTetra, d); },
         [](std::int64_t n, int d) { return conformingCellEstimate(n, d) * 13 / 10; },
         [](ConvertJob& j, std::vector<double> v, ProgressCallback cb) {
             return buildDelaunayCells(j.nodes, std::move(v), j.field, std::move(cb), j.figures);
         },
         [](const ConvertJob& j) { return delaunayWorkBytes(j.nodes.count()); }, requireDelaunay},
    };
    return kinds;
}

const CellKind& findCellKind(const std::string& name) {
    std::string known;
    for (const CellKind& k : cellKinds()) {
        if (name == k.name) {
            if (k.validate) k.validate();
            return k;
        }
        known += std::string(known.empty() ? "" : ", ") + k.name;
    }
    throw InputError("--cells: unknown cell kind '" + name + "' (expected " + known + ")");
}

// ---- output formats ------------------------------------------------------------
/// Refuses a format whose library this build left out (@p built false).
void requireBuilt(bool built, const std::string& path, const char* what, const char* library, const char* option) {
    if (!built)
        throw InputError(fileMessage(path, std::string(what) + " needs " + library + ", and this wavamr was built without it (" + option +
                                               "=OFF); write .hdf5 (Chombo) or .vtkhdf instead, or rebuild with " + option + "=ON"));
}

void validateVtkMesh(const ConvertOptions& a) {
    requireBuilt(WAVAMR_HAVE_VTK, a.output, extensionOf(a.output) == ".vtk" ? "legacy .vtk output" : ".vtu output", "VTK", "WAVAMR_WITH_VTK");
    findCellKind(a.cells);
    parseVtkCompression(a.compression);
}

struct OutputFormat {
    const char* extension;
    const char* name;
    /// Checks the format-specific options before any work.
    std::function<void(const ConvertOptions&)> validate;
    /// Everything after the node set: predict the memory, evaluate, write.
    std::function<void(ConvertJob&)> write;
    /// A cell mesh over the AMR nodes (.vtu, .vtk, .vtkhdf), not an AMR hierarchy.
    bool mesh = false;
};

void writeVtkFormat(ConvertJob& job);
void writeChomboFormat(ConvertJob& job);
void writeVdbFormat(ConvertJob& job);
void writeHtgFormat(ConvertJob& job);

void validateChombo(const ConvertOptions& a) {
    if (a.centering != "cell" && a.centering != "node") throw InputError("--centering: '" + a.centering + "' is not cell or node");
    if (!(a.boxEfficiency > 0 && a.boxEfficiency <= 1)) throw InputError("--box-efficiency must be in (0, 1]");
    if (a.maxBoxSize < 0) throw InputError("--max-box-size must be 0 (no limit) or positive");
}

void validateVdb(const ConvertOptions& a) {
    requireBuilt(WAVAMR_HAVE_OPENVDB, a.output, "OpenVDB output", "OpenVDB", "WAVAMR_WITH_OPENVDB");
    if (a.vdb != "levels" && a.vdb != "single") throw InputError("--vdb: '" + a.vdb + "' is not levels or single");
    if (a.vdbResolution < 2 || a.vdbResolution > 4096) throw InputError("--vdb-resolution must be in 2..4096");
}

void validateVtkHdf(const ConvertOptions& a) {
    findCellKind(a.cells);
    checkVtkHdfCompression(a.output, parseVtkCompression(a.compression));
}

const std::vector<OutputFormat>& outputFormats() {
    static const std::vector<OutputFormat> formats = {
        {".vtu", "vtu", validateVtkMesh, writeVtkFormat, true},
        {".vtk", "vtk", validateVtkMesh, writeVtkFormat, true},
        {".vtkhdf", "vtkhdf", validateVtkHdf, writeVtkFormat, true},
        {".hdf5", "chombo", validateChombo, writeChomboFormat},
        {".vdb", "vdb", validateVdb, writeVdbFormat},
        // A WABBIT input goes to .htg from its blocks without VTK (io/src); the
        // field's writer is VTK's (io/vtk): refused in writeHtgFormat.
        {".htg", "htg", [](const ConvertOptions&) {}, writeHtgFormat},
    };
    return formats;
}

/// The format named by --format, else the one of the output's extension.
const OutputFormat& findFormat(const std::string& path, const std::string& name) {
    const std::string ext = extensionOf(path);
    std::string known, names;
    for (const OutputFormat& f : outputFormats()) {
        if (name.empty() ? ext == f.extension : name == f.name) {
            // The VTK mesh writers pick the layout by extension; the AMR exports do not care.
            if (!name.empty() && ext != f.extension && f.mesh)
                throw InputError(fileMessage(path, "--format " + name + " needs a " + f.extension + " output"));
            return f;
        }
        known += std::string(known.empty() ? "" : ", ") + f.extension;
        names += std::string(names.empty() ? "" : ", ") + f.name;
    }
    if (!name.empty()) throw InputError("--format: unknown format '" + name + "' (expected " + names + ")");
    throw InputError(fileMessage(path, "unknown output extension '" + ext + "' (expected " + known + ", or --format NAME)"));
}

/// Refuses an export predicted to need more than --max-memory: what is resident
/// now plus the export's own work bytes (its *ExportWorkBytes function).
void checkExportMemory(ConvertJob& job, const char* format, std::int64_t workBytes);

void writeVtkFormat(ConvertJob& job) {
    const ConvertOptions& a = job.args;
    const CellKind& kind = findCellKind(a.cells);
    const int dim = job.field.grid.dimension();
    const std::vector<std::int64_t> perLevel = croppedLeavesPerLevel(job.tree);
    std::int64_t leaves = 0;
    for (std::int64_t n : perLevel) leaves += n;
    const CellType type = kind.type(dim);
    const std::int64_t cells = kind.cellCount(leaves, dim);

    // Predicted peak: what is resident now, plus the larger of the value stage
    // and the mesh stage (the legacy writer adds a 64-bit copy of the cell arrays).
    const std::int64_t meshBytes = predictMeshBytes(job.nodes.count(), cells, type) + (kind.workBytes ? kind.workBytes(job) : 0);
    // The legacy writer exports the cells to VTK's legacy layout (npts, ids...
    // in 64-bit) and byte-swaps it in part: about 1.5 such copies (measured).
    const bool vtkhdf = extensionOf(a.output) == ".vtkhdf";
    std::int64_t writerCopy = extensionOf(a.output) == ".vtk" ? cells * (nodesOfCellType(type) + 1) * 8 * 3 / 2 : 0;
    VtkHdfWriteOptions ho;
    if (vtkhdf) {
        ho.compression = parseVtkCompression(a.compression);
        ho.compressionLevel = a.compressionLevel;
        writerCopy = vtkHdfWriteWorkBytes(cells, true, ho);
    }
    // Values: straight from the blocks (8 bytes a node) or the sparse inverse.
    const std::int64_t valueStage = job.wabbit ? 8 * job.nodes.count() : nodeValuesWorkBytes(job.nodes, job.field.grid);
    MemoryPlan plan;
    plan.add("values", valueStage);
    plan.add("mesh", meshBytes + writerCopy);
    job.figures["predicted_mesh_bytes"] = meshBytes;
    job.figures["predicted_peak_bytes"] = plan.peak();
    job.figures["predicted_peak_stage"] = plan.peakStage();
    plan.require(job.maxMemory, a.output,
                 "the conversion (" + std::to_string(cells) + " " + cellTypeName(type) + " cells, " + std::to_string(job.nodes.count()) + " nodes)",
                 "raise --eps, use --cells voxel, or allow more memory");

    job.log.begin();
    NodeValueOptions vo;
    vo.progress = [&](double p) { return job.progress(30, 55, p); };
    // WABBIT blocks give their nodes' values as the solver wrote them; any
    // other field (or a re-thresholded one) is inverse-transformed there.
    std::vector<double> values = job.wabbit ? wabbitNodeValues(*job.wabbit, job.nodes) : nodeValues(job.nodes, job.field, vo);
    job.wabbit.reset();
    job.log.end("values");

    job.log.begin();
    CellMesh mesh = kind.build(job, std::move(values), [&](double p) { return job.progress(55, 65, p); });
    job.log.end("mesh");
    job.figures["mesh_bytes"] = mesh.bytes();

    job.log.begin();
    if (vtkhdf) {
        ho.progress = [&](double p) { return job.progress(65, 100, p); };
        writeVtkHdfMesh(a.output, mesh, ho);
    } else {
#if WAVAMR_HAVE_VTK
        VtkWriteOptions wo;
        wo.compression = parseVtkCompression(a.compression);
        wo.compressionLevel = a.compressionLevel;
        wo.progress = [&](double p) { return job.progress(65, 100, p); };
        writeVtkMesh(a.output, mesh, wo);
#else
        requireBuilt(false, a.output, "VTK mesh output", "VTK", "WAVAMR_WITH_VTK");  // validateVtkMesh refused it already
#endif
    }
    job.log.end("write");

    job.figures["cell_type"] = cellTypeName(mesh.cellType);
    job.figures["cells"] = mesh.cellCount();
    job.figures["mesh_points"] = mesh.nodeCount();
    job.figures["wide_ids"] = mesh.wideIds();
    if (extensionOf(a.output) == ".vtu" || vtkhdf) {
        job.figures["compression"] = a.compression;
        job.figures["compression_level"] = a.compressionLevel;
    }
}

void checkExportMemory(ConvertJob& job, const char* format, std::int64_t workBytes) {
    job.wabbit.reset();  // the exports evaluate the field, not the blocks
    MemoryPlan plan;
    plan.add(std::string("export (") + format + ")", workBytes);
    job.figures["predicted_peak_bytes"] = plan.peak();
    job.figures["predicted_peak_stage"] = plan.peakStage();
    plan.require(job.maxMemory, job.args.output, std::string("the ") + format + " export",
                 "raise --eps, convert to .vtu --cells voxel, or allow more memory");
}

ProgressCallback stageProgress(ConvertJob& job, double lo, double hi) {
    return [&job, lo, hi](double p) { return job.progress(lo, hi, p); };
}

/// The figures of a Chombo export (--json): levels, centering, efficiency target, values.
void addChomboFigures(nlohmann::json& figures, const ChomboExportFigures& f, const std::string& centering, double boxEfficiency) {
    nlohmann::json levels = nlohmann::json::array();
    for (const ChomboLevelFigures& l : f.levels)
        levels.push_back({{"tree_level", l.treeLevel}, {"dx", l.dx}, {"boxes", l.boxes.size()}, {"tree_cells", l.treeCells},
                          {"box_cells", l.boxCells}, {"efficiency", l.efficiency}});
    figures["chombo_levels"] = levels;
    figures["centering"] = centering;
    figures["box_efficiency"] = boxEfficiency;
    figures["embedded"] = f.embedded;
    figures["values"] = f.values;
}

/// The figures of an OpenVDB export: mode, grids and the active voxels of all.
void addVdbFigures(nlohmann::json& figures, const VdbExportFigures& f, const std::string& mode) {
    nlohmann::json grids = nlohmann::json::array();
    std::int64_t active = 0;
    for (const VdbGridFigures& g : f.grids) {
        grids.push_back({{"name", g.name}, {"tree_level", g.treeLevel}, {"voxel_size", g.voxelSize}, {"active_voxels", g.activeVoxels}});
        active += g.activeVoxels;
    }
    figures["vdb_mode"] = mode;
    figures["vdb_grids"] = grids;
    figures["active_voxels"] = active;
}

/// The figures of a HyperTreeGrid export.
void addHtgFigures(nlohmann::json& figures, const HtgExportFigures& f) {
    figures["htg_trees"] = f.trees;
    figures["htg_root_cells"] = f.rootCells;
    figures["htg_leaves"] = f.leaves;
    figures["htg_vertices"] = f.vertices;
    figures["htg_depth"] = f.depth;
}

void writeChomboFormat(ConvertJob& job) {
    const ConvertOptions& a = job.args;
    ChomboExportOptions o;
    o.boxes.efficiency = a.boxEfficiency;
    o.boxes.maxSize = a.maxBoxSize;
    o.nodeCentred = a.centering == "node";
    checkExportMemory(job, "Chombo", chomboExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 100);
    job.log.begin();
    const ChomboExportFigures f = exportChombo(job.field, job.tree, a.output, o);
    job.log.end("write");
    addChomboFigures(job.figures, f, a.centering, a.boxEfficiency);
}

void writeVdbFormat(ConvertJob& job) {
    const ConvertOptions& a = job.args;
#if !WAVAMR_HAVE_OPENVDB
    requireBuilt(false, a.output, "OpenVDB output", "OpenVDB", "WAVAMR_WITH_OPENVDB");  // validateVdb refused it already
#else
    const bool single = a.vdb == "single";
    VdbExportOptions o;
    o.mode = single ? VdbMode::Single : VdbMode::Levels;
    o.resolution = a.vdbResolution;
    o.activeThreshold = a.vdbThreshold;
    checkExportMemory(job, "OpenVDB", vdbExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 100);
    job.log.begin();
    const VdbExportFigures f = exportVdb(job.field, job.tree, a.output, o);
    job.log.end("write");
    addVdbFigures(job.figures, f, a.vdb);
    if (single) {
        job.figures["vdb_threshold"] = f.activeThreshold;
        job.figures["vdb_lattice"] = f.lattice;
    }
#endif
}

void writeHtgFormat(ConvertJob& job) {
#if !WAVAMR_HAVE_VTK
    requireBuilt(false, job.args.output, "a HyperTreeGrid of the wavelet field (not straight from WABBIT blocks)", "VTK", "WAVAMR_WITH_VTK");
#else
    HtgExportOptions o;
    checkExportMemory(job, "HyperTreeGrid", htgExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 100);
    job.log.begin();
    const HtgExportFigures f = exportHtg(job.field, job.tree, job.args.output, o);
    job.log.end("write");
    addHtgFigures(job.figures, f);
#endif
}

}  // namespace

std::string outputFormatName(const std::string& path, const std::string& format) { return findFormat(path, format).name; }

std::vector<std::string> buildFeatures() {
    std::vector<std::string> f;
    if (WAVAMR_HAVE_VTK) f.push_back("vtk");
    if (WAVAMR_HAVE_OPENVDB) f.push_back("openvdb");
#if WAVAMR_HAVE_CGAL
    f.push_back("cgal");
#endif
    return f;
}

void validateConvert(const ConvertOptions& o) {
    findFormat(o.output, o.format).validate(o);
}

bool wantsWabbitBlocks(const ConvertOptions& o, bool readapts) {
    const std::string fmt = outputFormatName(o.output, o.format);
    const bool blockFormat = fmt == "chombo" || fmt == "htg" || (fmt == "vdb" && o.vdb == "levels");
    if (o.via == "blocks") {
        if (!blockFormat || inputKind(o.input) != InputKind::Wabbit)
            throw InputError("--via blocks: only a WABBIT input converted to Chombo (.hdf5), OpenVDB level grids (.vdb) or a HyperTreeGrid (.htg) "
                             "goes straight from the blocks");
        if (readapts) throw InputError("--via blocks: --eps, --max-level and --region need the wavelet field (--via field)");
    }
    return o.via != "field" && blockFormat && !readapts && inputKind(o.input) == InputKind::Wabbit;
}

bool convertWabbitBlocks(const ConvertOptions& a, nlohmann::json& figures) {
    const std::string format = outputFormatName(a.output, a.format);
    const bool chombo = format == "chombo", htg = format == "htg";
    const char* stageName = chombo ? "export (Chombo from the blocks)" : htg ? "export (HyperTreeGrid from the blocks)" : "export (OpenVDB from the blocks)";
    // true asks to stop: the exporters then throw "interrupted".
    auto progress = [&a](double p) { return a.progress && a.progress(p); };
    StageLog log(&figures);
    const WabbitShape shape = wabbitShape(a.input);
    {
        MemoryPlan plan;
        plan.add("read", shape.valueBytes() + std::min<std::int64_t>(shape.valueBytes(), std::int64_t(32) << 20));
        plan.add(stageName, 24 * shape.blocks + chomboStreamWorkBytes(std::int64_t(1) << 22, shape.valueBytes() / 8));
        figures["predicted_load_bytes"] = plan.peak() - plan.held();
        plan.require(a.maxMemory, a.input, "reading the blocks", "allow more memory (the blocks must be read)");
    }
    log.begin();
    WabbitData w = readWabbit({a.input});
    if (const std::string warn = sharedNodeWarning(w); !warn.empty()) std::cerr << "wavamr: warning: " << warn << "\n";
    log.end("read");
    reportProgress(a.progress, 10);
#if WAVAMR_HAVE_OPENVDB
    auto vdbUnsupported = [](const WabbitData& d) { return wabbitVdbUnsupported(d); };
    auto vdbWorkBytes = [](const WabbitData& d) { return wabbitVdbWorkBytes(d); };
#else
    auto vdbUnsupported = [](const WabbitData&) { return std::string(); };
    auto vdbWorkBytes = [](const WabbitData&) { return std::int64_t(0); };
#endif
    if (const std::string why = chombo ? wabbitChomboUnsupported(w) : htg ? wabbitHtgUnsupported(w) : vdbUnsupported(w); !why.empty()) {
        if (a.via == "blocks") throw InputError(fileMessage(a.input, "--via blocks: " + why + "; use --via field"));
        figures["via_blocks_refused"] = why;
        return false;
    }
    ChomboExportOptions co;
    co.nodeCentred = a.centering == "node";
    co.progress = [&progress](double p) { return progress(10 + 0.9 * p); };
    VdbExportOptions vo;
    vo.progress = co.progress;
    MemoryPlan plan;
    plan.add(stageName, chombo ? wabbitChomboWorkBytes(w, co) : htg ? wabbitHtgWorkBytes(w) : vdbWorkBytes(w));
    figures["predicted_peak_bytes"] = plan.peak();
    figures["predicted_peak_stage"] = plan.peakStage();
    plan.require(a.maxMemory, a.output, chombo ? "the Chombo export" : htg ? "the HyperTreeGrid export" : "the OpenVDB export", "allow more memory");
    log.begin();
    if (htg) {
        HtgExportOptions ho;
        ho.progress = co.progress;
        addHtgFigures(figures, exportWabbitHtg(w, a.output, ho));
    } else if (chombo) {
        addChomboFigures(figures, exportWabbitChombo(w, a.output, co), a.centering, 1.0);  // the blocks are the boxes
    } else {
#if WAVAMR_HAVE_OPENVDB
        addVdbFigures(figures, exportWabbitVdb(w, a.output, vo), "levels");
#else
        requireBuilt(false, a.output, "OpenVDB output", "OpenVDB", "WAVAMR_WITH_OPENVDB");  // validateVdb refused it already
#endif
    }
    log.end("write");
    const GridHierarchy g = wabbitGrid(w);
    figures["input"] = a.input;
    figures["input_kind"] = "wabbit";
    figures["output"] = a.output;
    figures["format"] = format;
    figures["via"] = "blocks";
    figures["dims"] = {g.axis(0).size, g.axis(1).size, g.axis(2).size};
    figures["levels"] = g.maxLevel();
    figures["field"] = w.fieldNames.front();
    figures["solver"] = solverFigures(w);
    figures["leaf_cells"] = std::int64_t(w.blocks.size()) * w.bs[0] * (w.dim > 1 ? w.bs[1] : 1) * (w.dim > 2 ? w.bs[2] : 1);
    figures["isotropic_level"] = isotropicLevel(g);
    figures["max_memory_bytes"] = a.maxMemory;
    figures["bytes"] = fileBytes(a.output);
    figures["peak_rss_bytes"] = std::max(log.maxPeak(), peakRssBytes());
    return true;
}

nlohmann::json convertField(LoadedField loaded, const ConvertOptions& a, nlohmann::json figures) {
    const OutputFormat& format = findFormat(a.output, a.format);
    // The largest stage peak so far: the load's stages are in the figures.
    long long loadPeak = 0;
    for (auto it = figures.begin(); it != figures.end(); ++it)
        if (it.key().rfind("peak_rss_bytes_", 0) == 0 && it->is_number()) loadPeak = std::max(loadPeak, it->get<long long>());
    ConvertJob job(a, std::move(figures));
    job.maxMemory = a.maxMemory;
    job.field = std::move(loaded.field);
    job.tree = std::move(loaded.tree);
    job.wabbit = std::move(loaded.blocks);
    const InputKind kind = loaded.kind;
    if (loaded.figures.contains("solver")) job.figures["solver"] = loaded.figures["solver"];
    if (loaded.figures.contains("max_level")) job.figures["max_level"] = loaded.figures["max_level"];
    job.figures["predicted_load_bytes"] = loaded.predictedLoadBytes;

    if (job.tree.corner.empty()) {
        job.log.begin();
        CompleteOptions co;
        co.progress = [&](double p) { return job.progress(15, 25, p); };
        job.tree = completeByBisection(job.field, co);
        job.log.end("complete");
    }
    if (a.check && !job.figures.contains("solver")) {
        const auto t0 = std::chrono::steady_clock::now();
        std::string why;
        const bool ok = isComplete(job.tree, job.field, &why);
        job.figures["check_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        job.figures["complete"] = ok;
        if (!ok) throw RuntimeError("internal error: the AMR tree fails isComplete: " + why);
    }
    const bool meshFormat = format.mesh;
    if (loaded.region) {
        // Only the leaves that meet the region; the block and octree formats
        // describe a tree over the whole grid, so the rest of it is covered by
        // the coarsest cells that hold none of those leaves.
        job.log.begin();
        const std::int64_t all = job.tree.leafCount();
        const FineRegion fr = fineRegion(*loaded.region, job.field);
        AmrTree part = leavesInRegion(job.tree, fr);
        if (part.leafCount() == 0)
            throw InputError(fileMessage(a.input, "--region: no AMR leaf meets the region '" + regionText(*loaded.region) + "'"));
        job.figures["region"] = regionText(*loaded.region);
        job.figures["region_leaf_cells"] = part.leafCount();
        job.figures["region_of_leaf_cells"] = all;
        if (meshFormat && a.cells == "conforming") {
            // The conforming split of a leaf follows the nodes on its faces,
            // which its neighbours put there: the tree keeps every leaf that
            // touches the region's leaves, and only the region's are meshed.
            AmrTree context = leavesTouchingRegion(job.tree, regionLeafBounds(part));
            for (std::int64_t t = 0; t < context.leafCount(); ++t)
                if (leafMeetsRegion(context, t, fr)) job.meshLeaves.push_back(t);
            part = std::move(context);
        }
        job.tree = std::move(part);
        if (!meshFormat) {
            job.tree = coarsestTiling(job.tree);
            job.figures["region_cover_cells"] = job.tree.leafCount() - job.figures["region_leaf_cells"].get<std::int64_t>();
        }
        job.log.end("region");
    }

    job.log.begin();
    job.nodes = amrNodes(job.tree);
    job.log.end("nodes");
    reportProgress(stageProgress(job, 25, 30), 100);

    // Figures of the completion (the cropped tree, as meshes emit it).
    const GridHierarchy& g = job.field.grid;
    const std::vector<std::int64_t> perLevel = croppedLeavesPerLevel(job.tree);
    std::int64_t leaves = 0;
    for (std::int64_t n : perLevel) leaves += n;
    nlohmann::json fig = fieldFigures(job.field);
    fig.update(job.figures);
    job.figures = fig;
    job.figures["input"] = a.input;
    job.figures["input_kind"] = inputKindName(kind);
    job.figures["output"] = a.output;
    job.figures["format"] = format.name;
    job.figures["cells_kind"] = a.cells;
    job.figures["amr_nodes"] = job.nodes.distinctCount();
    job.figures["sigma_amr"] = double(job.nodes.distinctCount()) / double(g.inputCount());
    job.figures["leaf_cells"] = leaves;
    job.figures["leaf_cells_per_level"] = perLevel;
    job.figures["tree_leaf_cells"] = job.tree.leafCount();
    job.figures["isotropic_level"] = isotropicLevel(g);
    job.figures["max_memory_bytes"] = job.maxMemory;

    // The block/octree exports evaluate the field at their own points: the
    // node set (kept for its figures above) is freed before they run.
    if (!meshFormat) job.nodes = AmrNodes();
    format.write(job);

    job.figures["bytes"] = fileBytes(a.output);
    job.figures["peak_rss_bytes"] = std::max({loadPeak, job.log.maxPeak(), peakRssBytes()});
    return job.figures;
}

}  // namespace wavamr
