// wavamr encode INPUT -o FIELD.wlt.h5 [--order 4] [--eps E] [--norm max|l2] [--periodic AXES]
//               [--max-memory BYTES] [--in-memory] [--check] [--quant THETA] [--zstd-level 9] [--format-version 1|2|3]
//
// A volume whose format stores z-planes one after another (.npy in C order,
// .raw, FILE.h5:/dataset) is encoded out of core (encodeStream: the planes
// read twice, the level-(J-1) grid held); the others (.vti, .nrrd, Fortran
// .npy), or any with --in-memory, are read whole and encoded densely. Both
// give the same *.wlt.h5 bytes; --json says which ran ("encode_path").
#include <cmath>
#include <iostream>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/pipeline/figures.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/stream_encode.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr::cli {

namespace {
struct EncodeArgs {
    Common common;
    std::string input, output, norm = "max", periodic = "none", dims, dtype, endian = "little", array, maxMemory;
    int order = 4, levels = -1, formatVersion = 3;
    double eps = 1e-2, quant = 0.5;
    int zstdLevel = 9, classStep = 3;
    bool check = false, inMemory = false;
};

bool isIntegerType(const std::string& t) { return t.find("int") != std::string::npos; }

/// Times the reads of a plane source (seconds_read of a streamed encode).
class TimedPlanes : public PlaneSource {
public:
    explicit TimedPlanes(PlaneSource& s) : s_(s) {}
    const Volume& header() const override { return s_.header(); }
    std::int64_t workBytes() const override { return s_.workBytes(); }
    void readPlane(int z, double* out) override {
        Stopwatch t;
        s_.readPlane(z, out);
        seconds += t.seconds();
    }
    double seconds = 0;

private:
    PlaneSource& s_;
};

const char* kMemoryRemedy = "raise --levels' cap, or allow more memory";

/// Warns when an integer volume is thresholded below its quantisation step.
void warnQuantisation(const EncodeArgs& a, const std::string& dtype, const WaveletField& f) {
    if (isIntegerType(dtype) && a.eps * f.normValue < 1.0)
        std::cerr << "wavamr: warning: " << a.input << " holds integers (" << dtype << ") and eps*||u|| = "
                  << a.eps * f.normValue << " is below the quantisation step 1: the details kept are mostly "
                  << "quantisation noise (raise --eps above " << 1.0 / std::max(f.normValue, 1e-300) << ")\n";
}


/// How the output codes the details: --format-version, --quant; float32
/// values for a float32 input when they are not quantised.
WaveletFileOptions fileOptions(const EncodeArgs& a, const WaveletField& f) {
    WaveletFileOptions o;
    o.version = a.formatVersion;
    if (o.version >= 2) {
        o.quantisation = a.quant;
        o.zstdLevel = a.zstdLevel;
        o.classStepLog2 = a.classStep;
        o.float32Values = f.sourceType == "float32";
    }
    return o;
}

/// Writes the field to the output and adds the figures every encode reports.
void writeField(const EncodeArgs& a, const WaveletField& f, double tRead, double tEncode, const Stopwatch& total, nlohmann::json& j) {
    requireRepresentable(f, a.input);
    Stopwatch writeTime;
    const WaveletFileOptions o = fileOptions(a, f);
    writeWaveletFile(a.output, f, o);
    j["format_version"] = o.version;
    j["quant_step"] = quantisationStep(f, o);
    j["bits_per_value"] = double(fileBytes(a.output)) * 8.0 / double(std::max<std::int64_t>(f.grid.inputCount(), 1));
    j["input"] = a.input;
    j["output"] = a.output;
    j["bytes"] = fileBytes(a.output);
    j["input_bytes_float32"] = f.grid.inputCount() * 4;
    j["seconds_read"] = tRead;
    j["seconds_encode"] = tEncode;
    j["seconds_write"] = writeTime.seconds();
    j["seconds"] = total.seconds();
    j["peak_rss_bytes"] = peakRssBytes();
}

/// max_error, rms_error and error_over_eps_norm (the bound the threshold
/// promises: max |u - u_eps| <= C eps ||u||, so this is C) of @p got against @p want.
void addErrorFigures(nlohmann::json& j, double maxErr, double sumSq, std::size_t n, double epsNorm) {
    j["max_error"] = maxErr;
    j["rms_error"] = n == 0 ? 0.0 : std::sqrt(sumSq / double(n));
    j["error_over_eps_norm"] = epsNorm > 0 ? maxErr / epsNorm : 0.0;
}

void addErrorFigures(nlohmann::json& j, const double* got, const double* want, std::size_t n, double epsNorm) {
    double maxErr = 0, sumSq = 0;
    for (std::size_t t = 0; t < n; ++t) {
        const double e = std::abs(got[t] - want[t]);
        maxErr = std::max(maxErr, e);
        sumSq += e * e;
    }
    addErrorFigures(j, maxErr, sumSq, n, epsNorm);
}
}  // namespace

void addEncodeCommand(CLI::App& app) {
    auto a = std::make_shared<EncodeArgs>();
    CLI::App* cmd = app.add_subcommand("encode", "Wavelet-encode a uniform volume into a sparse *.wlt.h5 field");
    cmd->add_option("input", a->input, "Volume (.npy, .raw with --dims/--dtype, .vti, .nrrd/.nhdr, FILE.h5:/dataset), a WABBIT .h5 file, "
                                         "or a *.wlt.h5 (re-thresholded at --eps when that is larger than its own)")->required();
    cmd->add_option("-o,--output", a->output, "Output wavelet file (*.wlt.h5)")->required();
    CLI::Option* orderOption = cmd->add_option("--order", a->order, "Wavelet order: 2, 4 or 6 (default 4; a *.wlt.h5 input keeps its own)")->check(CLI::IsMember({2, 4, 6}));
    cmd->add_option("--eps", a->eps, "Relative threshold: keep |d| > eps*||u|| (default 1e-2; 0 for a WABBIT or *.wlt.h5 input: every detail kept), in [0, 1]")
        ->check(finiteIn(0, 1));
    cmd->add_option("--norm", a->norm, "Scale ||u||: max or l2 (root mean square) (default max)")->check(CLI::IsMember({"max", "l2"}));
    cmd->add_option("--periodic", a->periodic, "Periodic axes: e.g. xyz, xz, all, none (default none)");
    cmd->add_option("--levels", a->levels, "Cap on the levels of each axis, 1..30 (default: as many as fit)")->check(finiteIn(1, 30));
    cmd->add_option("--dims", a->dims, ".raw only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw only: uint8 int8 uint16 int16 uint32 int32 float32 float64");
    cmd->add_option("--endian", a->endian, ".raw only: little or big (default little)")->check(CLI::IsMember({"little", "big"}));
    cmd->add_flag("--check", a->check, "Also decode and report the max and RMS error against the input");
    cmd->add_option("--array", a->array, ".vti only: point-data array to read (default: the active scalars)");
    cmd->add_option("--max-memory", a->maxMemory, "Refuse (exit 2) an encode predicted to need more, e.g. 4G (default: available memory)");
    cmd->add_option("--quant", a->quant, "Quantisation of the kept details (formats 2 and 3): step 2*THETA*eps*||u||, each value off by at most "
                                         "THETA*eps*||u||; 0 stores them unquantised (float32 for a float32 input) (default 0.5)")
        ->check(CLI::Range(0.0, 1e6));
    cmd->add_option("--zstd-level", a->zstdLevel, "zstd level of the coded streams (formats 2 and 3), 1..19 (default 9)")
        ->check(CLI::Range(1, 19));
    cmd->add_option("--class-step", a->classStep, "Format 3: magnitude classes 2^S apart, S in 1..8; the prefixes complete eps, "
                                                  "2^S eps, 2^2S eps, ...; larger S: fewer prefixes, a smaller file (default 3)")
        ->check(CLI::Range(1, 8));
    cmd->add_option("--format-version", a->formatVersion, "Layout of the *.wlt.h5: 3 (coded details, progressive: a larger eps reads a "
                                                          "prefix), 2 (coded, not progressive) or 1 (uint64 index + float64 value "
                                                          "per detail, the layout before issue 16) (default 3)")
        ->check(CLI::IsMember({1, 2, 3}));
    cmd->add_flag("--in-memory", a->inMemory, "Read the volume whole and encode it densely, even where it could be streamed by planes");
    addCommon(cmd, a->common);
    cmd->callback([a, orderOption]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        if (extensionOf(a->output) != ".h5" || a->output.size() < 7 || a->output.compare(a->output.size() - 7, 7, ".wlt.h5") != 0)
            throw InputError(fileMessage(a->output, "the output of encode must end in .wlt.h5"));
        checkOutputPath(a->output);
        refuseOverwrite(a->output, {a->input});
        const bool fieldInput = isWaveletFile(a->input) || isWabbitFile(a->input);
        // A field (wavelet file, solver blocks) may be kept as it is: --eps 0.
        if (!(a->eps > 0) && !(fieldInput && a->eps == 0))
            throw InputError("--eps must be a positive number (0 is allowed for a *.wlt.h5 or WABBIT input: keep every detail)");
        EncodeOptions opt;
        opt.order = a->order;
        opt.eps = a->eps;
        opt.norm = parseNorm(a->norm);
        opt.periodic = parseAxes(a->periodic);
        opt.maxLevels = a->levels;
        ReadOptions ro;
        if (!a->dims.empty()) ro.dims = parseDims(a->dims);
        ro.dtype = a->dtype;
        ro.endian = a->endian;
        ro.array = a->array;
        Stopwatch readTime;
        if (isWaveletFile(a->input)) {
            // A wavelet file: re-thresholded at --eps when that is larger than
            // its own (rethreshold works on the detail lists), as convert --eps does.
            const WaveletField in = readWaveletFile(a->input);
            if (orderOption->count() > 0 && in.grid.order() != a->order)
                throw InputError(fileMessage(a->input, "the field has order " + std::to_string(in.grid.order()) + "; --order " +
                                                           std::to_string(a->order) + " does not apply"));
            const double tRead = readTime.seconds();
            Stopwatch encTime;
            WaveletField f = a->eps > 0 ? rethreshold(in, a->eps) : in;
            const double tEncode = encTime.seconds();
            nlohmann::json j = fieldFigures(f);
            j["encode_path"] = "rethreshold";
            j["input_eps"] = in.eps;
            writeField(*a, f, tRead, tEncode, total, j);
            emit(a->common, j);
            return;
        }
        if (isWabbitFile(a->input)) {
            // Solver output: the field is built block by block (io/wabbit.h:
            // every block node kept, no fine-grid array), then thresholded at
            // --eps like any field, so encode and convert agree on it.
            if (a->order != 4) throw InputError(fileMessage(a->input, "a WABBIT file is encoded with order 4 (its CDF40 wavelet); --order " +
                                                                      std::to_string(a->order) + " does not apply"));
            WabbitData w = readWabbit({a->input});
            if (const std::string warn = sharedNodeWarning(w); !warn.empty()) std::cerr << "wavamr: warning: " << warn << "\n";
            const double tRead = readTime.seconds();
            Stopwatch encTime;
            WaveletField exact = wabbitField(w);
            WaveletField f = a->eps > 0 ? rethreshold(exact, a->eps) : std::move(exact);
            const double tEncode = encTime.seconds();
            nlohmann::json j = fieldFigures(f);
            j["solver"] = solverFigures(w);
            if (a->check) {
                // Error at the blocks' nodes, the data the solver wrote.
                Stopwatch checkTime;
                const AmrTree tree = wabbitTree(w, f.grid);
                const AmrNodes nodes = amrNodes(tree);
                const std::vector<double> got = nodeValues(nodes, codedField(f, fileOptions(*a, f)));
                const std::vector<double> want = wabbitNodeValues(w, nodes);
                addErrorFigures(j, got.data(), want.data(), got.size(), a->eps * f.normValue);
                j["check_points"] = got.size();
                j["seconds_check"] = checkTime.seconds();
            }
            WabbitData().values.swap(w.values);
            writeField(*a, f, tRead, tEncode, total, j);
            emit(a->common, j);
            return;
        }
        const long long maxMemory = a->maxMemory.empty() ? availableMemoryBytes() : parseByteSize(a->maxMemory);
        // Opening reads the header only; a format that is read whole gives null.
        std::unique_ptr<PlaneSource> planes = openVolumePlanes(a->input, ro);
        if (planes && !a->inMemory) {
            // Out of core: the planes are read as the encoder asks for them.
            TimedPlanes timed(*planes);
            const GridHierarchy g(timed.header().dims, opt.periodic, opt.order, opt.maxLevels);
            MemoryPlan plan;
            plan.add("encode", encodeStreamWorkBytes(g) + timed.workBytes());
            if (a->check) plan.add("check", streamErrorsWorkBytes(g) + timed.workBytes());
            plan.require(maxMemory, a->output, "encoding", kMemoryRemedy);
            Progress bar(a->common, "encode");
            opt.progress = bar.callback();
            Stopwatch encTime;
            WaveletField f = encodeStream(timed, opt);
            const double tRead = timed.seconds, tEncode = encTime.seconds() - tRead;
            warnQuantisation(*a, timed.header().dtype, f);
            nlohmann::json j = fieldFigures(f);
            j["encode_path"] = "stream";
            j["predicted_peak_bytes"] = plan.peak();
            j["max_memory_bytes"] = maxMemory;
            writeField(*a, f, tRead, tEncode, total, j);
            if (a->check) {
                Stopwatch checkTime;
                const StreamErrors e = streamErrors(codedField(f, fileOptions(*a, f)), timed);
                addErrorFigures(j, e.maxError, e.sumSquares, std::size_t(e.count), a->eps * f.normValue);
                j["seconds_check"] = checkTime.seconds();
                j["peak_rss_bytes"] = peakRssBytes();
            }
            emit(a->common, j);
            return;
        }
        // In memory: the volume read whole (its samples as doubles and the
        // file's bytes while they are converted), then the dense encoder.
        // The preflight before the read where the header gives the dims (.npy,
        // .raw, HDF5), after it otherwise (.vti, .nrrd: their readers say
        // the dims only as they read).
        MemoryPlan plan;
        const std::int64_t held = plan.held();
        auto preflight = [&](std::array<int, 3> dims) {
            const GridHierarchy g(dims, opt.periodic, opt.order, opt.maxLevels);
            const std::int64_t samples = g.inputCount() * 8;
            plan = MemoryPlan(held);
            plan.add("read", samples * 3 / 2, samples);
            plan.add("encode", encodeWorkBytes(g));
            if (a->check) plan.add("check", g.paddedCount() * 8 + samples);
            plan.require(maxMemory, a->output, "encoding", kMemoryRemedy + std::string(planes ? " (or drop --in-memory)" : ""));
        };
        if (planes) preflight(planes->header().dims);
        planes.reset();
        Volume vol = readVolume(a->input, ro);
        if (plan.stages().empty()) preflight(vol.dims);
        const double tRead = readTime.seconds();
        Progress bar(a->common, "encode");
        opt.progress = bar.callback();
        Stopwatch encTime;
        WaveletField f = encode(vol, opt);
        const double tEncode = encTime.seconds();
        warnQuantisation(*a, vol.dtype, f);
        nlohmann::json j = fieldFigures(f);
        j["encode_path"] = "memory";
        j["predicted_peak_bytes"] = plan.peak();
        j["max_memory_bytes"] = maxMemory;
        writeField(*a, f, tRead, tEncode, total, j);
        if (a->check) {
            Stopwatch checkTime;
            const std::vector<double> back = decode(codedField(f, fileOptions(*a, f)));
            addErrorFigures(j, back.data(), vol.values.data(), back.size(), a->eps * f.normValue);
            j["seconds_check"] = checkTime.seconds();
            j["peak_rss_bytes"] = peakRssBytes();
        }
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
