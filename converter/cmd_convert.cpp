// wavamr convert INPUT -o OUT.vtu|OUT.vtk|OUT.vtkhdf|OUT.hdf5|OUT.vdb|OUT.htg [--format NAME]
//                [--cells tetra|voxel|conforming|delaunay] [--eps E] [--compression zlib|lz4|none]
//                [--centering cell|node] [--box-efficiency F] [--max-box-size N]
//                [--vdb levels|single] [--vdb-resolution N] [--vdb-threshold T]
//                [--max-level L] [--region X0,X1,Y0,Y1,Z0,Z1] [--max-memory BYTES] [--check]
// INPUT is a *.wlt.h5, a WABBIT file, or a uniform volume that is encoded first.
//
// Argument parsing and the figures: the stages (load, complete, region, node
// set, preflight, values, mesh/export, write) are pipeline/load.h and
// pipeline/convert.h, which report and the benchmarks call too.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/pvd.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/pipeline/convert.h"
#include "wavamr/pipeline/load.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/pipeline/region.h"

namespace wavamr::cli {

namespace {

struct ConvertArgs {
    Common common;
    std::vector<std::string> inputs;  ///< one field, or the steps of a time series
    std::string input, output, cells = "tetra", compression = "zlib", maxMemory;
    std::string norm = "max", periodic = "none", dims, dtype, endian = "little";
    std::string format, centering = "cell", vdb = "levels", region, via = "auto";
    double eps = 0.0, boxEfficiency = 0.7, vdbThreshold = -1;
    int order = 4, levels = -1, compressionLevel = 1, maxBoxSize = 0, vdbResolution = 256, maxLevel = -1;
    bool check = false;
};

/// The pipeline's options from the command's.
ConvertOptions convertOptions(const ConvertArgs& a) {
    ConvertOptions o;
    o.input = a.input;
    o.output = a.output;
    o.format = a.format;
    o.cells = a.cells;
    o.compression = a.compression;
    o.compressionLevel = a.compressionLevel;
    o.centering = a.centering;
    o.boxEfficiency = a.boxEfficiency;
    o.maxBoxSize = a.maxBoxSize;
    o.vdb = a.vdb;
    o.vdbResolution = a.vdbResolution;
    o.vdbThreshold = a.vdbThreshold;
    o.check = a.check;
    o.via = a.via;
    return o;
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

void writeFileSeries(const std::string& path, const std::vector<SeriesStep>& steps) {
    std::vector<std::pair<double, std::string>> entries;
    for (const SeriesStep& s : steps) entries.emplace_back(s.time, s.output);
    writeFileSeriesCollection(path, entries);
}

/// Converts one input into one output (a->input, a->output) and returns the figures.
nlohmann::json convertOne(const std::shared_ptr<ConvertArgs>& a) {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        // Everything that can be refused is refused before any work.
        ConvertOptions co = convertOptions(*a);
        validateConvert(co);
        checkOutputPath(a->output);
        refuseOverwrite(a->output, a->inputs);
        if (a->eps < 0 || !std::isfinite(a->eps)) throw InputError("--eps must be a number >= 0");
        std::optional<Region> region;
        if (!a->region.empty()) region = parseRegion(a->region);
        co.maxMemory = a->maxMemory.empty() ? availableMemoryBytes() : parseByteSize(a->maxMemory);

        Progress bar(a->common, "convert");
        co.progress = [&bar](double pct) { return bar.update(pct); };  // true (a stop) ends every stage

        // WABBIT to Chombo or OpenVDB levels without re-adaptation: straight
        // from the blocks (pipeline/convert.h), else through the field below.
        nlohmann::json figures;
        if (wantsWabbitBlocks(co, a->eps > 0 || a->maxLevel >= 0 || region.has_value()) && convertWabbitBlocks(co, figures)) {
            figures["seconds"] = total.seconds();
            return figures;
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
        lo.progress = [&](double p) { return bar.update(15.0 * p / 100.0); };  // the encoding of a volume input
        lo.eps = a->eps;
        lo.maxLevel = a->maxLevel;
        lo.region = region;
        lo.maxMemory = co.maxMemory;
        StageLog log(&figures);
        lo.log = &log;
        LoadedField loaded = loadField(a->input, lo);
        requireRepresentable(loaded.field, a->input);
        figures = convertField(std::move(loaded), co, std::move(figures));
        figures["seconds"] = total.seconds();
        return figures;
}

void addConvertCommand(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Complete a wavelet field to AMR and write it for ParaView/VisIt/yt/OpenVDB tools (.vtu, .vtk, .vtkhdf, .hdf5, .vdb, .htg)");
    cmd->add_option("input", a->inputs, "Wavelet file (*.wlt.h5), WABBIT file, or a volume (.npy, .raw, .vti, .nrrd, FILE.h5:/dataset) "
                                        "to encode first; several files: the steps of a time series (one output each plus a .pvd)")->required();
    cmd->add_option("-o,--output", a->output, "Output: .vtu (XML, appended binary), .vtk (legacy binary), .vtkhdf (VTKHDF 1.0 UnstructuredGrid), .hdf5 (Chombo AMR), "
                                               ".vdb (OpenVDB) or .htg (VTK HyperTreeGrid)")->required();
    cmd->add_option("--format", a->format, "Output format whatever the extension: vtu, vtk, vtkhdf, chombo, vdb, htg (default: from the extension)");
    cmd->add_option("--centering", a->centering, "Chombo: cell (values at cell centres) or node (data_centering 7) (default cell)");
    cmd->add_option("--box-efficiency", a->boxEfficiency, "Chombo: box clustering efficiency, tagged/box cells, in (0, 1] (default 0.7)")
        ->check(finiteAbove(0, 1));
    cmd->add_option("--via", a->via, "WABBIT to Chombo or OpenVDB levels: blocks (values read from the blocks, the blocks are the boxes: "
                                     "memory is the file's values), field (through the wavelet field), "
                                     "or auto (blocks where the tree allows: no holes; Chombo also 2:1 graded) (default auto)")
        ->check(CLI::IsMember({"auto", "blocks", "field"}));
    cmd->add_option("--max-box-size", a->maxBoxSize, "Chombo: largest box side in cells, 0 for no limit (default 0)")->check(finiteIn(0, 1 << 24));
    cmd->add_option("--vdb", a->vdb, "OpenVDB: levels (one grid per AMR level) or single (one resampled grid) (default levels)");
    cmd->add_option("--vdb-resolution", a->vdbResolution, "OpenVDB single: voxels along the longest axis, 1..65536 (default 256)")->check(finiteIn(1, 65536));
    cmd->add_option("--vdb-threshold", a->vdbThreshold, "OpenVDB single: active where |u| > T*||u||, T in [0, 1] (default: the field's eps)")->check(finiteIn(0, 1));
    cmd->add_option("--cells", a->cells, "Cells (.vtu/.vtk/.vtkhdf): tetra (six VTK_TETRA per leaf, the paper's split: cracks at level jumps), voxel (one VTK_VOXEL per leaf), "
                                       "conforming (crack-free VTK_TETRA, hanging nodes shared) or delaunay (CGAL Delaunay of the AMR nodes) (default tetra)");
    cmd->add_option("--eps", a->eps, "Threshold: a wavelet file is re-thresholded when this is larger than its own; "
                                     "a volume is encoded with it, in [0, 1] (default: the file's own; 1e-2 for a volume)")->check(finiteIn(0, 1));
    cmd->add_option("--max-level", a->maxLevel, "Keep no detail finer than this level: the finest cells are of this level "
                                                "(memory and time follow the levels a view can show) (default: all)")->check(CLI::Range(0, 30));
    cmd->add_option("--region", a->region, "Convert only the AMR leaves that meet this box, X0,X1,Y0,Y1,Z0,Z1 in world coordinates "
                                           "(2-D: X0,X1,Y0,Y1); a WABBIT file is read only there (memory and time follow the region). "
                                           ".hdf5/.vdb/.htg cover the rest of the domain with the coarsest cells (default: all)");
    cmd->add_option("--compression", a->compression, ".vtu block compression, .vtkhdf dataset filter (shuffle + deflate; lz4 needs HDF5's LZ4 plugin): zlib, lz4 or none (default zlib)");
    cmd->add_option("--compression-level", a->compressionLevel, "1 (fast) .. 9 (small); 0: VTK's default (default 1)")->check(CLI::Range(0, 9));
    cmd->add_option("--max-memory", a->maxMemory, "Refuse (exit 2) a conversion predicted to need more, e.g. 8G (default: available memory)");
    cmd->add_flag("--check", a->check, "Validate the AMR tree with isComplete (slow) and report it");
    cmd->add_option("--order", a->order, "Volume input: wavelet order 2, 4 or 6 (default 4)")->check(CLI::IsMember({2, 4, 6}));
    cmd->add_option("--norm", a->norm, "Volume input: scale ||u||, max or l2 (default max)")->check(CLI::IsMember({"max", "l2"}));
    cmd->add_option("--periodic", a->periodic, "Volume input: periodic axes, e.g. xyz, xz, all, none (default none)");
    cmd->add_option("--levels", a->levels, "Volume input: cap on the levels of each axis, 1..30 (default: as many as fit)")->check(finiteIn(1, 30));
    cmd->add_option("--dims", a->dims, ".raw input only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw input only: sample type");
    cmd->add_option("--endian", a->endian, ".raw input only: little or big")->check(CLI::IsMember({"little", "big"}));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        if (a->inputs.size() == 1) {
            a->input = a->inputs.front();
            emit(a->common, convertOne(a));
            return;
        }
        // A time series: one output per step, named <stem>_<step><ext>, and a
        // ParaView collection <stem>.pvd carrying each step's time.
        // All or nothing: the steps written stay only once every step and
        // the collection are written (RemoveUnlessKept, also on SIGINT/SIGTERM).
        outputFormatName(a->output, a->format);
        checkOutputPath(a->output);
        const std::string ext = extensionOf(a->output);
        const std::string stem = a->output.substr(0, a->output.size() - ext.size());
        std::vector<SeriesStep> steps = seriesSteps(a->inputs);
        const bool collection = ext == ".vtu" || ext == ".vtk";
        for (SeriesStep& st : steps) st.output = stem + "_" + st.label + ext;
        for (const SeriesStep& st : steps) refuseOverwrite(st.output, a->inputs);
        if (collection) refuseOverwrite(stem + ".pvd", a->inputs);
        nlohmann::json all = nlohmann::json::array();
        const std::string finalOutput = a->output;
        std::vector<RemoveUnlessKept> written;
        for (SeriesStep& st : steps) {
            a->input = st.input;
            a->output = st.output;
            nlohmann::json f = convertOne(a);
            written.emplace_back(st.output);
            all.push_back({{"input", st.input}, {"output", st.output}, {"time", st.time}, {"bytes", f["bytes"]},
                           {"sigma", f["sigma"]}, {"sigma_amr", f["sigma_amr"]}, {"cells", f.value("cells", nlohmann::json())},
                           {"seconds", f["seconds"]}});
        }
        a->output = finalOutput;
        nlohmann::json out = {{"steps", all}};
        if (collection) {
            const std::string pvd = stem + ".pvd";
            writePvd(pvd, steps);
            out["collection"] = pvd;
        } else if (ext == ".vtkhdf") {
            const std::string series = a->output + ".series";  // ParaView's file-series JSON
            writeFileSeries(series, steps);
            out["collection"] = series;
        }
        for (RemoveUnlessKept& w : written) w.keep();
        emit(a->common, out);
    });
}

}  // namespace wavamr::cli
