// wavamr convert INPUT -o OUT.vtu|OUT.vtk|OUT.hdf5|OUT.vdb|OUT.htg [--format NAME]
//                [--cells tetra|voxel|conforming|delaunay] [--eps E] [--compression zlib|lz4|none]
//                [--centering cell|node] [--box-efficiency F] [--max-box-size N]
//                [--vdb levels|single] [--vdb-resolution N] [--vdb-threshold T]
//                [--max-memory BYTES] [--check]
// INPUT is a *.wlt.h5, or a uniform volume that is encoded first.
//
// Pipeline: load (pipeline/load.h: a volume encoded, a wavelet file, WABBIT
// blocks; re-thresholded, truncated to --max-level) -> complete by bisection
// (unless the input gives its leaves) -> node set -> memory preflight
// (pipeline/memory.h) -> node values -> mesh -> write. Output formats
// and cell kinds are rows of two tables below: a later format (.hdf5, .vdb,
// .htg) or cell kind (conforming, delaunay) adds a row and its function.
#include <cctype>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "field_figures.h"
#include "tetra_cells.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"
#include "wavamr/io/chombo_export.h"
#include "wavamr/io/htg.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wabbit_export.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/load.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/io/pvd.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr::cli {

namespace {

struct ConvertArgs {
    Common common;
    std::vector<std::string> inputs;  ///< one field, or the steps of a time series
    std::string input, output, cells = "tetra", compression = "zlib", maxMemory;
    std::string norm = "max", periodic = "none", dims, dtype, endian = "little";
    std::string format, centering = "cell", vdb = "levels", via = "auto";
    double eps = 0.0, boxEfficiency = 0.7, vdbThreshold = -1;
    int order = 4, levels = -1, compressionLevel = 1, maxBoxSize = 0, vdbResolution = 256, maxLevel = -1;
    bool check = false;
};

/// State shared by the stages; figures collects the JSON output.
struct ConvertJob {
    explicit ConvertJob(const ConvertArgs& a) : args(a) {}
    const ConvertArgs& args;
    WaveletField field;
    AmrTree tree;
    AmrNodes nodes;
    /// Solver blocks, while they are the source of the node values (WABBIT input without --eps).
    std::unique_ptr<WabbitData> wabbit;
    long long maxMemory = 0;
    nlohmann::json figures;
    std::function<void(double lo, double hi, double pct)> progress;  ///< pct of the stage mapped to [lo, hi]

    /// Stage timing and peak memory: seconds_<stage> and peak_rss_bytes_<stage>.
    /// The kernel's high-water mark (VmHWM) is reset when a stage begins
    /// (Linux: 5 into /proc/self/clear_refs) and read when it ends; where the
    /// reset is refused the per-stage figure is the running peak.
    void begin() {
        resetPeakRss();
        stage = Stopwatch();
    }
    void end(const char* name) {
        const long long peak = peakRssBytes();
        figures[std::string("seconds_") + name] = stage.seconds();
        figures[std::string("peak_rss_bytes_") + name] = peak;
        maxPeak = std::max(maxPeak, peak);
    }
    Stopwatch stage;
    long long maxPeak = 0;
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
             return buildConformingCells(j.tree, j.nodes, std::move(v), j.field, std::move(cb), j.figures);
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
struct OutputFormat {
    const char* extension;
    const char* name;
    /// Checks the format-specific options before any work.
    std::function<void(const ConvertArgs&)> validate;
    /// Everything after the node set: predict the memory, evaluate, write.
    std::function<void(ConvertJob&)> write;
};

void writeVtkFormat(ConvertJob& job);
void writeChomboFormat(ConvertJob& job);
void writeVdbFormat(ConvertJob& job);
void writeHtgFormat(ConvertJob& job);

void validateChombo(const ConvertArgs& a) {
    if (a.centering != "cell" && a.centering != "node") throw InputError("--centering: '" + a.centering + "' is not cell or node");
    if (!(a.boxEfficiency > 0 && a.boxEfficiency <= 1)) throw InputError("--box-efficiency must be in (0, 1]");
    if (a.maxBoxSize < 0) throw InputError("--max-box-size must be 0 (no limit) or positive");
}

void validateVdb(const ConvertArgs& a) {
    if (a.vdb != "levels" && a.vdb != "single") throw InputError("--vdb: '" + a.vdb + "' is not levels or single");
    if (a.vdbResolution < 2 || a.vdbResolution > 4096) throw InputError("--vdb-resolution must be in 2..4096");
}

const std::vector<OutputFormat>& outputFormats() {
    static const std::vector<OutputFormat> formats = {
        {".vtu", "vtu", [](const ConvertArgs& a) { findCellKind(a.cells); parseVtkCompression(a.compression); }, writeVtkFormat},
        {".vtk", "vtk", [](const ConvertArgs& a) { findCellKind(a.cells); parseVtkCompression(a.compression); }, writeVtkFormat},
        {".hdf5", "chombo", validateChombo, writeChomboFormat},
        {".vdb", "vdb", validateVdb, writeVdbFormat},
        {".htg", "htg", [](const ConvertArgs&) {}, writeHtgFormat},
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
            if (!name.empty() && ext != f.extension && (name == "vtu" || name == "vtk"))
                throw InputError(fileMessage(path, "--format " + name + " needs a " + f.extension + " output"));
            return f;
        }
        known += std::string(known.empty() ? "" : ", ") + f.extension;
        names += std::string(names.empty() ? "" : ", ") + f.name;
    }
    if (!name.empty()) throw InputError("--format: unknown format '" + name + "' (expected " + names + ")");
    throw InputError(fileMessage(path, "unknown output extension '" + ext + "' (expected " + known + ", or --format NAME)"));
}

int nodesPerCellOf(CellType t) {
    switch (t) {
        case CellType::Line: return 2;
        case CellType::Triangle: return 3;
        case CellType::Pixel:
        case CellType::Tetra: return 4;
        case CellType::Voxel: return 8;
    }
    return 8;
}

/// Refuses an export predicted to need more than --max-memory: what is resident
/// now plus the export's own work bytes (its *ExportWorkBytes function).
void checkExportMemory(ConvertJob& job, const char* format, std::int64_t workBytes);

void writeVtkFormat(ConvertJob& job) {
    const ConvertArgs& a = job.args;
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
    const std::int64_t legacyCopy =
        extensionOf(a.output) == ".vtk" ? cells * (nodesPerCellOf(type) + 1) * 8 * 3 / 2 : 0;
    // Values: straight from the blocks (8 bytes a node) or the sparse inverse.
    const std::int64_t valueStage = job.wabbit ? 8 * job.nodes.count() : nodeValuesWorkBytes(job.nodes, job.field.grid);
    MemoryPlan plan;
    plan.add("values", valueStage);
    plan.add("mesh", meshBytes + legacyCopy);
    job.figures["predicted_mesh_bytes"] = meshBytes;
    job.figures["predicted_peak_bytes"] = plan.peak();
    job.figures["predicted_peak_stage"] = plan.peakStage();
    plan.require(job.maxMemory, a.output,
                 "the conversion (" + std::to_string(cells) + " " + cellTypeName(type) + " cells, " + std::to_string(job.nodes.count()) + " nodes)",
                 "raise --eps, use --cells voxel, or allow more memory");

    job.begin();
    NodeValueOptions vo;
    vo.progress = [&](double p) { job.progress(30, 55, p); return false; };
    // WABBIT blocks give their nodes' values as the solver wrote them; any
    // other field (or a re-thresholded one) is inverse-transformed there.
    std::vector<double> values = job.wabbit ? wabbitNodeValues(*job.wabbit, job.nodes) : nodeValues(job.nodes, job.field, vo);
    job.wabbit.reset();
    job.end("values");

    job.begin();
    CellMesh mesh = kind.build(job, std::move(values), [&](double p) { job.progress(55, 65, p); return false; });
    job.end("mesh");
    job.figures["mesh_bytes"] = mesh.bytes();

    job.begin();
    VtkWriteOptions wo;
    wo.compression = parseVtkCompression(a.compression);
    wo.compressionLevel = a.compressionLevel;
    wo.progress = [&](double p) { job.progress(65, 100, p); return false; };
    writeVtkMesh(a.output, mesh, wo);
    job.end("write");

    job.figures["cell_type"] = cellTypeName(mesh.cellType);
    job.figures["cells"] = mesh.cellCount();
    job.figures["mesh_points"] = mesh.nodeCount();
    job.figures["wide_ids"] = mesh.wideIds();
    if (extensionOf(a.output) == ".vtu") {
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
    return [&job, lo, hi](double p) { job.progress(lo, hi, p); return false; };
}

void writeChomboFormat(ConvertJob& job) {
    const ConvertArgs& a = job.args;
    ChomboExportOptions o;
    o.boxes.efficiency = a.boxEfficiency;
    o.boxes.maxSize = a.maxBoxSize;
    o.nodeCentred = a.centering == "node";
    checkExportMemory(job, "Chombo", chomboExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 100);
    job.begin();
    const ChomboExportFigures f = exportChombo(job.field, job.tree, a.output, o);
    job.end("write");
    nlohmann::json levels = nlohmann::json::array();
    for (const ChomboLevelFigures& l : f.levels)
        levels.push_back({{"tree_level", l.treeLevel}, {"dx", l.dx}, {"boxes", l.boxes.size()}, {"tree_cells", l.treeCells},
                          {"box_cells", l.boxCells}, {"efficiency", l.efficiency}});
    job.figures["chombo_levels"] = levels;
    job.figures["centering"] = a.centering;
    job.figures["box_efficiency"] = a.boxEfficiency;
    job.figures["embedded"] = f.embedded;
    job.figures["values"] = f.values;
}

void writeVdbFormat(ConvertJob& job) {
    const ConvertArgs& a = job.args;
    const bool single = a.vdb == "single";
    VdbExportOptions o;
    o.mode = single ? VdbMode::Single : VdbMode::Levels;
    o.resolution = a.vdbResolution;
    o.activeThreshold = a.vdbThreshold;
    checkExportMemory(job, "OpenVDB", vdbExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 90);
    job.begin();
    const VdbExportFigures f = exportVdb(job.field, job.tree, a.output, o);
    job.end("write");
    nlohmann::json grids = nlohmann::json::array();
    std::int64_t active = 0;
    for (const VdbGridFigures& g : f.grids) {
        grids.push_back({{"name", g.name}, {"tree_level", g.treeLevel}, {"voxel_size", g.voxelSize}, {"active_voxels", g.activeVoxels}});
        active += g.activeVoxels;
    }
    job.figures["vdb_mode"] = a.vdb;
    job.figures["vdb_grids"] = grids;
    job.figures["active_voxels"] = active;
    if (single) {
        job.figures["vdb_threshold"] = f.activeThreshold;
        job.figures["vdb_lattice"] = f.lattice;
    }
}

void writeHtgFormat(ConvertJob& job) {
    HtgExportOptions o;
    checkExportMemory(job, "HyperTreeGrid", htgExportWorkBytes(job.field, job.tree, o));
    o.progress = stageProgress(job, 30, 100);
    job.begin();
    const HtgExportFigures f = exportHtg(job.field, job.tree, job.args.output, o);
    job.end("write");
    job.figures["htg_trees"] = f.trees;
    job.figures["htg_root_cells"] = f.rootCells;
    job.figures["htg_leaves"] = f.leaves;
    job.figures["htg_vertices"] = f.vertices;
    job.figures["htg_depth"] = f.depth;
}

}  // namespace

/// One step of a time series.
struct SeriesStep {
    std::string input, output, label;
    double time = 0;
};

/// Steps in input order; label = the trailing digits of the file stem (the
/// solver's step number) or the position; time = the file's own time when it
/// has one (WABBIT), else the step number.
std::vector<SeriesStep> seriesSteps(const std::vector<std::string>& inputs) {
    std::vector<SeriesStep> steps;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        SeriesStep st;
        st.input = inputs[i];
        std::string stem = std::filesystem::path(inputs[i]).filename().string();
        stem = stem.substr(0, stem.find('.'));
        std::size_t k = stem.size();
        while (k > 0 && std::isdigit(static_cast<unsigned char>(stem[k - 1]))) --k;
        st.label = k < stem.size() ? stem.substr(k) : std::to_string(i);
        st.time = k < stem.size() ? std::stod(st.label) : double(i);
        if (isWabbitFile(inputs[i])) st.time = wabbitTime(inputs[i]);
        for (const SeriesStep& o : steps)
            if (o.label == st.label) st.label = std::to_string(i);  // repeated numbers: fall back to the position
        steps.push_back(st);
    }
    return steps;
}

void writePvd(const std::string& path, const std::vector<SeriesStep>& steps) {
    std::vector<std::pair<double, std::string>> entries;
    for (const SeriesStep& s : steps) entries.emplace_back(s.time, s.output);
    writePvdCollection(path, entries);
}

/// WABBIT to Chombo or OpenVDB (level grids) straight from the blocks
/// (io/wabbit_export.h): no field, tree or node set, so memory is the blocks'
/// values and the output's own structures. False (nothing written, the blocks
/// freed) when the file needs the general path; --via blocks then refuses it
/// (exit 2).
bool convertWabbitBlocks(ConvertJob& job, const std::string& format, const Stopwatch& total) {
    const ConvertArgs& a = job.args;
    const bool chombo = format == "chombo";
    const char* stageName = chombo ? "export (Chombo from the blocks)" : "export (OpenVDB from the blocks)";
    const WabbitShape shape = wabbitShape(a.input);
    {
        MemoryPlan plan;
        plan.add("read", shape.valueBytes() + std::min<std::int64_t>(shape.valueBytes(), std::int64_t(32) << 20));
        plan.add(stageName, 24 * shape.blocks + chomboStreamWorkBytes());
        job.figures["predicted_load_bytes"] = plan.peak() - plan.held();
        plan.require(job.maxMemory, a.input, "reading the blocks", "allow more memory (the blocks must be read)");
    }
    job.begin();
    WabbitData w = readWabbit({a.input});
    if (const std::string warn = sharedNodeWarning(w); !warn.empty()) std::cerr << "wavamr: warning: " << warn << "\n";
    job.end("read");
    if (const std::string why = chombo ? wabbitChomboUnsupported(w) : wabbitVdbUnsupported(w); !why.empty()) {
        if (a.via == "blocks") throw InputError(fileMessage(a.input, "--via blocks: " + why + "; use --via field"));
        job.figures["via_blocks_refused"] = why;
        return false;
    }
    MemoryPlan plan;
    ChomboExportOptions co;
    co.nodeCentred = a.centering == "node";
    co.progress = [&job](double p) { job.progress(10, 100, p); return false; };
    VdbExportOptions vo;
    vo.progress = co.progress;
    plan.add(stageName, chombo ? wabbitChomboWorkBytes(w, co) : wabbitVdbWorkBytes(w));
    job.figures["predicted_peak_bytes"] = plan.peak();
    job.figures["predicted_peak_stage"] = plan.peakStage();
    plan.require(job.maxMemory, a.output, chombo ? "the Chombo export" : "the OpenVDB export", "allow more memory");
    job.begin();
    if (chombo) {
        const ChomboExportFigures f = exportWabbitChombo(w, a.output, co);
        nlohmann::json levels = nlohmann::json::array();
        for (const ChomboLevelFigures& l : f.levels)
            levels.push_back({{"tree_level", l.treeLevel}, {"dx", l.dx}, {"boxes", l.boxes.size()}, {"tree_cells", l.treeCells},
                              {"box_cells", l.boxCells}, {"efficiency", l.efficiency}});
        job.figures["chombo_levels"] = levels;
        job.figures["centering"] = a.centering;
        job.figures["box_efficiency"] = 1.0;
        job.figures["embedded"] = f.embedded;
        job.figures["values"] = f.values;
    } else {
        const VdbExportFigures f = exportWabbitVdb(w, a.output, vo);
        nlohmann::json grids = nlohmann::json::array();
        std::int64_t active = 0;
        for (const VdbGridFigures& g : f.grids) {
            grids.push_back({{"name", g.name}, {"tree_level", g.treeLevel}, {"voxel_size", g.voxelSize}, {"active_voxels", g.activeVoxels}});
            active += g.activeVoxels;
        }
        job.figures["vdb_mode"] = "levels";
        job.figures["vdb_grids"] = grids;
        job.figures["active_voxels"] = active;
    }
    job.end("write");
    const GridHierarchy g = wabbitGrid(w);
    job.figures["input"] = a.input;
    job.figures["input_kind"] = "wabbit";
    job.figures["output"] = a.output;
    job.figures["format"] = format;
    job.figures["via"] = "blocks";
    job.figures["dims"] = {g.axis(0).size, g.axis(1).size, g.axis(2).size};
    job.figures["levels"] = g.maxLevel();
    job.figures["field"] = w.fieldNames.front();
    job.figures["solver"] = {{"format", "wabbit"}, {"blocks", w.blocks.size()}, {"block_size", w.bs}, {"levels", {w.minLevel, w.maxLevel}},
                             {"time", w.time}, {"iteration", w.iteration}, {"pruned", w.pruned}, {"shared_node_mismatch", w.sharedNodeMismatch}};
    job.figures["leaf_cells"] = std::int64_t(w.blocks.size()) * w.bs[0] * (w.dim > 1 ? w.bs[1] : 1) * (w.dim > 2 ? w.bs[2] : 1);
    job.figures["isotropic_level"] = isotropicLevel(g);
    job.figures["max_memory_bytes"] = job.maxMemory;
    job.figures["bytes"] = fileBytes(a.output);
    job.figures["seconds"] = total.seconds();
    job.figures["peak_rss_bytes"] = std::max(job.maxPeak, peakRssBytes());
    return true;
}

/// Converts one input into one output (a->input, a->output) and returns the figures.
nlohmann::json convertOne(const std::shared_ptr<ConvertArgs>& a) {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        // Everything that can be refused is refused before any work.
        const OutputFormat& format = findFormat(a->output, a->format);
        format.validate(*a);
        checkOutputPath(a->output);
        if (a->eps < 0 || !std::isfinite(a->eps)) throw InputError("--eps must be a positive number");
        ConvertJob job(*a);
        job.maxMemory = a->maxMemory.empty() ? availableMemoryBytes() : parseByteSize(a->maxMemory);

        Progress bar(a->common, "convert");
        job.progress = [&bar](double lo, double hi, double pct) { bar.update(lo + (hi - lo) * pct / 100.0); };

        // WABBIT to Chombo or OpenVDB levels without re-adaptation: straight from the blocks.
        const std::string fmt = format.name;
        const bool blockFormat = fmt == "chombo" || (fmt == "vdb" && a->vdb == "levels");
        if (a->via == "blocks" && !(blockFormat && inputKind(a->input) == InputKind::Wabbit))
            throw InputError("--via blocks: only a WABBIT input converted to Chombo (.hdf5) or OpenVDB level grids (.vdb) goes straight from the blocks");
        if (a->via == "blocks" && (a->eps > 0 || a->maxLevel >= 0))
            throw InputError("--via blocks: --eps and --max-level re-adapt the grid, which needs the wavelet field (--via field)");
        if (a->via != "field" && blockFormat && a->eps == 0 && a->maxLevel < 0 && inputKind(a->input) == InputKind::Wabbit) {
            if (convertWabbitBlocks(job, fmt, total)) return job.figures;
        }

        // Any input: a volume (encoded), a wavelet file, WABBIT blocks
        // (pipeline/load.h); refused here when the load alone would not fit.
        LoadOptions lo;
        if (!a->dims.empty()) lo.read.dims = parseDims(a->dims);
        lo.read.dtype = a->dtype;
        lo.read.endian = a->endian;
        lo.encode.order = a->order;
        lo.encode.eps = a->eps > 0 ? a->eps : 1e-2;
        lo.encode.norm = parseNorm(a->norm);
        lo.encode.periodic = parseAxes(a->periodic);
        lo.encode.maxLevels = a->levels;
        lo.encode.progress = [&](double p) { job.progress(0, 15, p); return false; };
        lo.eps = a->eps;
        lo.maxLevel = a->maxLevel;
        lo.maxMemory = job.maxMemory;
        StageLog log(&job.figures);
        lo.log = &log;
        LoadedField loaded = loadField(a->input, lo);
        job.maxPeak = std::max(job.maxPeak, log.maxPeak());
        job.field = std::move(loaded.field);
        job.tree = std::move(loaded.tree);
        job.wabbit = std::move(loaded.blocks);
        const InputKind kind = loaded.kind;
        if (loaded.figures.contains("solver")) job.figures["solver"] = loaded.figures["solver"];
        if (loaded.figures.contains("max_level")) job.figures["max_level"] = loaded.figures["max_level"];
        job.figures["predicted_load_bytes"] = loaded.predictedLoadBytes;

        if (job.tree.corner.empty()) {
            job.begin();
            CompleteOptions co;
            co.progress = [&](double p) { job.progress(15, 25, p); return false; };
            job.tree = completeByBisection(job.field, co);
            job.end("complete");
        }
        if (a->check && !job.figures.contains("solver")) {
            Stopwatch tk;
            std::string why;
            const bool ok = isComplete(job.tree, job.field, &why);
            job.figures["check_seconds"] = tk.seconds();
            job.figures["complete"] = ok;
            if (!ok) throw RuntimeError("internal error: the AMR tree fails isComplete: " + why);
        }

        job.begin();
        job.nodes = amrNodes(job.tree);
        job.end("nodes");
        job.progress(25, 30, 100);

        // Figures of the completion (the cropped tree, as meshes emit it).
        const GridHierarchy& g = job.field.grid;
        const std::vector<std::int64_t> perLevel = croppedLeavesPerLevel(job.tree);
        std::int64_t leaves = 0;
        for (std::int64_t n : perLevel) leaves += n;
        nlohmann::json fig = fieldFigures(job.field);
        fig.update(job.figures);
        job.figures = fig;
        job.figures["input"] = a->input;
        job.figures["input_kind"] = inputKindName(kind);
        job.figures["output"] = a->output;
        job.figures["format"] = format.name;
        job.figures["cells_kind"] = a->cells;
        job.figures["amr_nodes"] = job.nodes.distinctCount();
        job.figures["sigma_amr"] = double(job.nodes.distinctCount()) / double(g.inputCount());
        job.figures["leaf_cells"] = leaves;
        job.figures["leaf_cells_per_level"] = perLevel;
        job.figures["tree_leaf_cells"] = job.tree.leafCount();
        job.figures["isotropic_level"] = isotropicLevel(g);
        job.figures["max_memory_bytes"] = job.maxMemory;

        // The block/octree exports evaluate the field at their own points: the
        // node set (kept for its figures above) is freed before they run.
        if (std::string(format.name) != "vtu" && std::string(format.name) != "vtk") job.nodes = AmrNodes();
        format.write(job);

        job.figures["bytes"] = fileBytes(a->output);
        job.figures["seconds"] = total.seconds();
        job.figures["peak_rss_bytes"] = std::max(job.maxPeak, peakRssBytes());
        return job.figures;
}

void addConvertCommand(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Complete a wavelet field to AMR and write it for ParaView/VisIt/yt/OpenVDB tools (.vtu, .vtk, .hdf5, .vdb, .htg)");
    cmd->add_option("input", a->inputs, "Wavelet file (*.wlt.h5), WABBIT file, or a volume (.npy, .raw, .vti, .nrrd, FILE.h5:/dataset) "
                                        "to encode first; several files: the steps of a time series (one output each plus a .pvd)")->required();
    cmd->add_option("-o,--output", a->output, "Output: .vtu (XML, appended binary), .vtk (legacy binary), .hdf5 (Chombo AMR), "
                                               ".vdb (OpenVDB) or .htg (VTK HyperTreeGrid)")->required();
    cmd->add_option("--format", a->format, "Output format whatever the extension: vtu, vtk, chombo, vdb, htg (default: from the extension)");
    cmd->add_option("--centering", a->centering, "Chombo: cell (values at cell centres) or node (data_centering 7) (default cell)");
    cmd->add_option("--box-efficiency", a->boxEfficiency, "Chombo: box clustering efficiency, tagged/box cells (default 0.7)");
    cmd->add_option("--via", a->via, "WABBIT to Chombo or OpenVDB levels: blocks (values read from the blocks, the blocks are the boxes: "
                                     "memory is the file's values), field (through the wavelet field), "
                                     "or auto (blocks where the tree allows: no holes; Chombo also 2:1 graded) (default auto)")
        ->check(CLI::IsMember({"auto", "blocks", "field"}));
    cmd->add_option("--max-box-size", a->maxBoxSize, "Chombo: largest box side in cells, 0 for no limit (default 0)");
    cmd->add_option("--vdb", a->vdb, "OpenVDB: levels (one grid per AMR level) or single (one resampled grid) (default levels)");
    cmd->add_option("--vdb-resolution", a->vdbResolution, "OpenVDB single: voxels along the longest axis (default 256)");
    cmd->add_option("--vdb-threshold", a->vdbThreshold, "OpenVDB single: active where |u| > T*||u|| (default: the field's eps)");
    cmd->add_option("--cells", a->cells, "Cells (.vtu/.vtk): tetra (six VTK_TETRA per leaf, the paper's split: cracks at level jumps), voxel (one VTK_VOXEL per leaf), "
                                       "conforming (crack-free VTK_TETRA, hanging nodes shared) or delaunay (CGAL Delaunay of the AMR nodes) (default tetra)");
    cmd->add_option("--eps", a->eps, "Threshold: a wavelet file is re-thresholded when this is larger than its own; "
                                     "a volume is encoded with it (default: the file's own; 1e-2 for a volume)");
    cmd->add_option("--max-level", a->maxLevel, "Keep no detail finer than this level: the finest cells are of this level "
                                                "(memory and time follow the levels a view can show) (default: all)")->check(CLI::Range(0, 30));
    cmd->add_option("--compression", a->compression, ".vtu block compression: zlib, lz4 or none (default zlib)");
    cmd->add_option("--compression-level", a->compressionLevel, "1 (fast) .. 9 (small); 0: VTK's default (default 1)")->check(CLI::Range(0, 9));
    cmd->add_option("--max-memory", a->maxMemory, "Refuse (exit 2) a conversion predicted to need more, e.g. 8G (default: available memory)");
    cmd->add_flag("--check", a->check, "Validate the AMR tree with isComplete (slow) and report it");
    cmd->add_option("--order", a->order, "Volume input: wavelet order 2, 4 or 6 (default 4)")->check(CLI::IsMember({2, 4, 6}));
    cmd->add_option("--norm", a->norm, "Volume input: scale ||u||, max or l2 (default max)");
    cmd->add_option("--periodic", a->periodic, "Volume input: periodic axes, e.g. xyz, xz, all, none (default none)");
    cmd->add_option("--levels", a->levels, "Volume input: cap on the levels of each axis");
    cmd->add_option("--dims", a->dims, ".raw input only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw input only: sample type");
    cmd->add_option("--endian", a->endian, ".raw input only: little or big");
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        if (a->inputs.size() == 1) {
            a->input = a->inputs.front();
            emit(a->common, convertOne(a));
            return;
        }
        // A time series: one output per step, named <stem>_<step><ext>, and a
        // ParaView collection <stem>.pvd carrying each step's time.
        findFormat(a->output, a->format);
        checkOutputPath(a->output);
        const std::string ext = extensionOf(a->output);
        const std::string stem = a->output.substr(0, a->output.size() - ext.size());
        std::vector<SeriesStep> steps = seriesSteps(a->inputs);
        nlohmann::json all = nlohmann::json::array();
        const std::string finalOutput = a->output;
        for (SeriesStep& st : steps) {
            a->input = st.input;
            a->output = stem + "_" + st.label + ext;
            nlohmann::json f = convertOne(a);
            st.output = a->output;
            all.push_back({{"input", st.input}, {"output", st.output}, {"time", st.time}, {"bytes", f["bytes"]},
                           {"sigma", f["sigma"]}, {"sigma_amr", f["sigma_amr"]}, {"cells", f.value("cells", nlohmann::json())},
                           {"seconds", f["seconds"]}});
        }
        a->output = finalOutput;
        nlohmann::json out = {{"steps", all}};
        if (ext == ".vtu" || ext == ".vtk") {
            const std::string pvd = stem + ".pvd";
            writePvd(pvd, steps);
            out["collection"] = pvd;
        }
        emit(a->common, out);
    });
}

}  // namespace wavamr::cli
