// wavamr convert INPUT -o OUT.vtu|OUT.vtk [--cells tetra|voxel|conforming|delaunay] [--eps E]
//                [--compression zlib|lz4|none] [--max-memory BYTES] [--check]
// INPUT is a *.wlt.h5, or a uniform volume that is encoded first.
//
// Pipeline: read (or encode) -> re-threshold -> complete by bisection -> node
// set -> predict the memory -> node values -> mesh -> write. Output formats
// and cell kinds are rows of two tables below: a later format (.hdf5, .vdb,
// .htg) or cell kind (conforming, delaunay) adds a row and its function.
#include <cctype>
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
#include "wavamr/io/volume.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr::cli {

namespace {

struct ConvertArgs {
    Common common;
    std::string input, output, cells = "tetra", compression = "zlib", maxMemory;
    std::string norm = "max", periodic = "none", dims, dtype, endian = "little";
    double eps = 0.0;
    int order = 4, levels = -1, compressionLevel = 1;
    bool check = false;
};

/// State shared by the stages; figures collects the JSON output.
struct ConvertJob {
    const ConvertArgs& args;
    WaveletField field;
    AmrTree tree;
    AmrNodes nodes;
    long long maxMemory = 0;
    nlohmann::json figures;
    std::function<void(double lo, double hi, double pct)> progress;  ///< pct of the stage mapped to [lo, hi]

    /// Stage timing and peak memory: seconds_<stage> and peak_rss_bytes_<stage>.
    /// The kernel's high-water mark (VmHWM) is reset when a stage begins
    /// (Linux: 5 into /proc/self/clear_refs) and read when it ends; where the
    /// reset is refused the per-stage figure is the running peak.
    void begin() {
        if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
            std::fputs("5", f);
            std::fclose(f);
        }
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

const std::vector<OutputFormat>& outputFormats() {
    static const std::vector<OutputFormat> formats = {
        {".vtu", "vtu", [](const ConvertArgs& a) { findCellKind(a.cells); parseVtkCompression(a.compression); }, writeVtkFormat},
        {".vtk", "vtk", [](const ConvertArgs& a) { findCellKind(a.cells); }, writeVtkFormat},
    };
    return formats;
}

const OutputFormat& findFormat(const std::string& path) {
    const std::string ext = extensionOf(path);
    std::string known;
    for (const OutputFormat& f : outputFormats()) {
        if (ext == f.extension) return f;
        known += std::string(known.empty() ? "" : ", ") + f.extension;
    }
    throw InputError(fileMessage(path, "unknown output extension '" + ext + "' (expected " + known + ")"));
}

/// Resident memory now (VmRSS), in bytes.
long long currentRssBytes() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6) * 1024LL;
    return 0;
}

std::string megabytes(long long b) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MB", double(b) / 1e6);
    return buf;
}

/// "123", "1.5G", "800M", "64k" (powers of 1024). @throws InputError.
long long parseBytes(const std::string& s) {
    if (s.empty()) throw InputError("--max-memory: empty size");
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    std::string unit(end);
    for (char& c : unit) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!unit.empty() && unit.back() == 'b') unit.pop_back();
    if (!unit.empty() && unit.back() == 'i') unit.pop_back();
    double mult = 1;
    if (unit == "k") mult = 1024.0;
    else if (unit == "m") mult = 1024.0 * 1024;
    else if (unit == "g") mult = 1024.0 * 1024 * 1024;
    else if (unit == "t") mult = 1024.0 * 1024 * 1024 * 1024;
    else if (!unit.empty()) throw InputError("--max-memory: '" + s + "' is not a size (e.g. 4000000000, 800M, 2G)");
    if (!(v > 0) || !std::isfinite(v)) throw InputError("--max-memory: '" + s + "' is not a positive size");
    return (long long)(v * mult);
}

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
    // (dense inverse) and the mesh stage (the legacy writer adds a 64-bit copy
    // of the cell arrays).
    const std::int64_t meshBytes = predictMeshBytes(job.nodes.count(), cells, type) + (kind.workBytes ? kind.workBytes(job) : 0);
    const std::int64_t held = currentRssBytes();
    const std::int64_t legacyCopy = extensionOf(a.output) == ".vtk" ? (cells * 8 + cells + 1) * 8 : 0;
    const std::int64_t valueStage = nodeValuesWorkBytes(job.nodes, job.field.grid);
    const std::int64_t predicted = held + std::max(valueStage, meshBytes + legacyCopy);
    job.figures["predicted_mesh_bytes"] = meshBytes;
    job.figures["predicted_peak_bytes"] = predicted;
    if (predicted > job.maxMemory)
        throw InputError(fileMessage(a.output, "the conversion needs about " + megabytes(predicted) + " (" +
                                                   std::to_string(cells) + " " + cellTypeName(type) + " cells, " +
                                                   std::to_string(job.nodes.count()) + " nodes), more than the " +
                                                   megabytes(job.maxMemory) + " allowed by --max-memory; raise --eps, "
                                                   "use --cells voxel, or allow more memory"));

    job.begin();
    NodeValueOptions vo;
    vo.progress = [&](double p) { job.progress(30, 55, p); return false; };
    std::vector<double> values = nodeValues(job.nodes, job.field, vo);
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

}  // namespace

void addConvertCommand(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Complete a wavelet field to AMR and write it for ParaView/VisIt (.vtu, .vtk)");
    cmd->add_option("input", a->input, "Wavelet file (*.wlt.h5), or a volume (.npy, .raw, .vti, .nrrd, FILE.h5:/dataset) to encode first")->required();
    cmd->add_option("-o,--output", a->output, "Output: .vtu (XML, appended binary) or .vtk (legacy binary)")->required();
    cmd->add_option("--cells", a->cells, "Cells: tetra (six VTK_TETRA per leaf, the paper's split: cracks at level jumps), voxel (one VTK_VOXEL per leaf), "
                                       "conforming (crack-free VTK_TETRA, hanging nodes shared) or delaunay (CGAL Delaunay of the AMR nodes) (default tetra)");
    cmd->add_option("--eps", a->eps, "Threshold: a wavelet file is re-thresholded when this is larger than its own; "
                                     "a volume is encoded with it (default: the file's own; 1e-2 for a volume)");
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
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        // Everything that can be refused is refused before any work.
        const OutputFormat& format = findFormat(a->output);
        format.validate(*a);
        checkOutputPath(a->output);
        if (a->eps < 0 || !std::isfinite(a->eps)) throw InputError("--eps must be a positive number");
        ConvertJob job{*a, {}, {}, {}, 0, {}, {}, {}, 0};
        job.maxMemory = a->maxMemory.empty() ? availableMemoryBytes() : parseBytes(a->maxMemory);

        Progress bar(a->common, "convert");
        job.progress = [&bar](double lo, double hi, double pct) { bar.update(lo + (hi - lo) * pct / 100.0); };

        job.begin();
        const bool volumeInput = isVolumePath(a->input);
        if (volumeInput) {
            ReadOptions ro;
            if (!a->dims.empty()) ro.dims = parseDims(a->dims);
            ro.dtype = a->dtype;
            ro.endian = a->endian;
            const Volume vol = readVolume(a->input, ro);
            job.end("read");
            EncodeOptions eo;
            eo.order = a->order;
            eo.eps = a->eps > 0 ? a->eps : 1e-2;
            eo.norm = parseNorm(a->norm);
            eo.periodic = parseAxes(a->periodic);
            eo.maxLevels = a->levels;
            const GridHierarchy g(vol.dims, eo.periodic, eo.order, eo.maxLevels);
            const long long encodeBytes = (long long)(g.paddedCount()) * 8 * 4 + vol.count() * 8;
            if (encodeBytes > job.maxMemory)
                throw InputError(fileMessage(a->input, "encoding needs about " + megabytes(encodeBytes) + ", more than the " +
                                                           megabytes(job.maxMemory) + " allowed by --max-memory"));
            eo.progress = [&](double p) { job.progress(0, 15, p); return false; };
            job.begin();
            job.field = encode(vol, eo);
            job.end("encode");
        } else {
            job.field = readWaveletFile(a->input);
            job.end("read");
            if (a->eps > 0 && a->eps < job.field.eps)
                std::cerr << "wavamr: warning: --eps " << a->eps << " is below the file's own eps " << job.field.eps
                          << ": details dropped by the encoder cannot come back; converting at " << job.field.eps << "\n";
            if (a->eps > job.field.eps) {
                job.begin();
                job.field = rethreshold(job.field, a->eps);
                job.end("rethreshold");
            }
        }

        job.begin();
        CompleteOptions co;
        co.progress = [&](double p) { job.progress(15, 25, p); return false; };
        job.tree = completeByBisection(job.field, co);
        job.end("complete");
        if (a->check) {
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
        job.figures["input_kind"] = volumeInput ? "volume" : "wavelet";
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

        format.write(job);

        job.figures["bytes"] = fileBytes(a->output);
        job.figures["seconds"] = total.seconds();
        job.figures["peak_rss_bytes"] = std::max(job.maxPeak, peakRssBytes());
        emit(a->common, job.figures);
    });
}

}  // namespace wavamr::cli
