// wavamr sample NAME -o FILE [--n N | --dims X,Y,Z] [sample options] [--eps E --order N] [--sparse | --dense]
// FILE: .npy, .raw (x fastest, little-endian) or .wlt.h5 (encoded right away;
// top-down sparse sampling with --sparse or past 2^24 points, docs/samples.md).
// wavamr sample wabbit-shell -o FILE.h5 --level J --bs 16 [--ghosts G]: a synthetic WABBIT file.
#include <algorithm>
#include <cmath>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/pipeline/figures.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wabbit_write.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/samples/samples.h"
#include "wavamr/samples/topdown.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr::cli {

namespace {

/// A sample written as *.wlt.h5 is coded as encode codes it by default
/// (version 2, details quantised with --quant 0.5), so that sample -> .wlt.h5
/// equals sample -> .npy -> encode.
WaveletFileOptions sampleFileOptions() {
    WaveletFileOptions o;
    o.quantisation = 0.5;
    return o;
}

struct SampleArgs {
    Common common;
    std::string name, output, dims, dtype = "float32", qn = "4,2,0", norm = "max";
    int n = 64, order = 4, margin = 2;
    double eps = 1e-2, box = 0.0, width = 0.15, edgeWidth = 1.0, plumes = 12.0, refineFactor = 0.1;
    bool real = false, bounded = false, sparse = false, dense = false;
    // wabbit-shell
    int level = 4, minLevel = 1, bs = 16, ghosts = 0, dim = 3;
    double radius = 0.3;
    CLI::Option* widthOption = nullptr;
    std::uint64_t seed = 1;
};

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

samples::HydrogenOptions parseQuantumNumbers(const std::string& s) {
    samples::HydrogenOptions o;
    int* slots[3] = {&o.n, &o.l, &o.m};
    std::size_t pos = 0;
    for (int i = 0; i < 3; ++i) {
        const auto comma = s.find(',', pos);
        if ((i < 2) != (comma != std::string::npos)) throw InputError("--qn: '" + s + "' is not N,L,M (three integers)");
        const std::string tok = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        char* end = nullptr;
        const long v = std::strtol(tok.c_str(), &end, 10);
        if (tok.empty() || *end != '\0' || v < -1000 || v > 1000) throw InputError("--qn: '" + s + "' is not N,L,M (three integers)");
        *slots[i] = int(v);
        pos = comma + 1;
    }
    return o;
}

/// The hydrogen and convection options the flags give (dense and top-down alike).
samples::HydrogenOptions hydrogenOptions(const SampleArgs& a) {
    samples::HydrogenOptions o = parseQuantumNumbers(a.qn);
    o.real = a.real;
    o.box = a.box;
    return o;
}

samples::ConvectionOptions convectionOptions(const SampleArgs& a) {
    samples::ConvectionOptions o;
    o.seed = a.seed;
    o.periodic = !a.bounded;
    o.edgeWidth = a.edgeWidth;
    o.plumeDensity = a.plumes;
    return o;
}

/// The figures every sample reports: output size, generate/write/total seconds, peak.
void addRunFigures(nlohmann::json& j, const std::string& output, double tGenerate, const Stopwatch& writeTime, const Stopwatch& total) {
    j["bytes"] = fileBytes(output);
    j["seconds_generate"] = tGenerate;
    j["seconds_write"] = writeTime.seconds();
    j["seconds"] = total.seconds();
    j["peak_rss_bytes"] = peakRssBytes();
}

/// Above this many points a .wlt.h5 sample is made top-down (the dense path
/// would hold several arrays of this size).
constexpr std::int64_t kTopDownPoints = std::int64_t(1) << 24;

constexpr const char* kWabbitShell = "wabbit-shell";

/// `sample wabbit-shell`: a graded tree around a sphere, written block by block.
void writeWabbitShell(const SampleArgs& a, nlohmann::json& j) {
    if (extensionOf(a.output) != ".h5") throw InputError(fileMessage(a.output, "wabbit-shell writes a WABBIT .h5 file"));
    WabbitShellOptions so;
    so.dim = a.dim;
    so.level = a.level;
    so.minLevel = std::min(a.minLevel, a.level);
    so.radius = a.radius;
    Stopwatch treeTime;
    const std::vector<WabbitBlockId> blocks = wabbitShellTree(so);
    const double tTree = treeTime.seconds();
    WabbitWriteOptions wo;
    wo.dim = a.dim;
    wo.bs = a.bs;
    wo.ghosts = a.ghosts;
    wo.maxLevel = a.level;
    const double w = a.widthOption && a.widthOption->count() ? a.width : 0.05;
    if (!(w > 0)) throw InputError("--width must be a positive number");
    const double R = a.radius, s = 1.0 / (2.0 * w * w);
    const int D = a.dim;
    Stopwatch writeTime;
    const WabbitWriteSummary sum = writeWabbit(a.output, blocks, wo, [R, s, D](double x, double y, double z) {
        const double dx = x - 0.5, dy = y - 0.5, dz = D == 3 ? z - 0.5 : 0.0;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz) - R;
        return std::exp(-r * r * s);
    });
    j["blocks"] = sum.blocks;
    j["blocks_per_level"] = sum.blocksPerLevel;
    j["level"] = a.level;
    j["bs"] = a.bs;
    j["ghosts"] = a.ghosts;
    j["dim"] = a.dim;
    j["radius"] = a.radius;
    j["width"] = w;
    j["effective_resolution"] = std::int64_t(a.bs) << a.level;
    j["work_bytes"] = sum.workBytes + wabbitShellTreeWorkBytes(sum.blocks);
    j["seconds_generate"] = tTree;
    j["seconds_write"] = writeTime.seconds();
}

}  // namespace

void addSampleCommand(CLI::App& app) {
    auto a = std::make_shared<SampleArgs>();
    std::string help = "Make a sample field:";
    std::vector<std::string> choices;
    for (const auto& s : samples::sampleCatalogue()) {
        choices.push_back(s.name);
        help += "\n  " + s.name + ": " + s.description;
    }
    choices.push_back(kWabbitShell);
    help += std::string("\n  ") + kWabbitShell + ": a synthetic WABBIT file (.h5): blocks refined to --level around a sphere, "
            "2:1 graded, exp(-(r-R)^2/(2 w^2)) at the block nodes";
    CLI::App* cmd = app.add_subcommand("sample", help);
    cmd->add_option("name", a->name, "Sample name")->required()->check(CLI::IsMember(choices));
    cmd->add_option("-o,--output", a->output, "Output: .npy, .raw (x fastest, little-endian), or .wlt.h5 (encoded at once)")->required();
    cmd->add_option("--n", a->n, "Points per axis (default 64)")->check(CLI::Range(1, 16384));
    cmd->add_option("--dims", a->dims, "Points per axis X,Y,Z instead of --n (z is the vertical of convection)");
    cmd->add_option("--dtype", a->dtype, "Sample type of the values written: float32 or float64 (default float32; "
                                         "a .wlt.h5 encodes these rounded values too)")
        ->check(CLI::IsMember({"float32", "float64"}));
    cmd->add_option("--qn", a->qn, "hydrogen: quantum numbers N,L,M (default 4,2,0)");
    cmd->add_flag("--real", a->real, "hydrogen: real orbital (cos/sin of m*phi) rather than |psi_nlm|^2");
    cmd->add_option("--box", a->box, "hydrogen: cube edge in Bohr radii, in (0, 1e6] (default 5*N^2+10)")->check(finiteAbove(0, 1e6));
    cmd->add_option("--seed", a->seed, "convection: random seed (default 1)");
    cmd->add_flag("--bounded", a->bounded, "convection: bounded side walls instead of periodic x and y");
    cmd->add_option("--edge-width", a->edgeWidth, "convection: tanh width of layers and plume surfaces, in grid spacings, in (0, 1e4] (default 1)")
        ->check(finiteAbove(0, 1e4));
    cmd->add_option("--plumes", a->plumes, "convection: plumes per unit wall area on each wall, in [0, 1e4] (default 12)")->check(finiteIn(0, 1e4));
    a->widthOption = cmd->add_option("--width", a->width, "gaussian: standard deviation on the unit cube (default 0.15); "
                                                          "wabbit-shell: shell width (default 0.05); in (0, 100]")
                       ->check(finiteAbove(0, 100));
    cmd->add_option("--order", a->order, ".wlt.h5: wavelet order 2, 4 or 6 (default 4)")->check(CLI::IsMember({2, 4, 6}));
    cmd->add_option("--eps", a->eps, ".wlt.h5: relative threshold, in (0, 1] (default 1e-2)")->check(finiteAbove(0, 1));
    cmd->add_option("--norm", a->norm, ".wlt.h5: max or l2 (default max; top-down: max only)")->check(CLI::IsMember({"max", "l2"}));
    cmd->add_flag("--sparse", a->sparse, ".wlt.h5: top-down sparse sampling, never dense (the default past 2^24 points)");
    cmd->add_flag("--dense", a->dense, ".wlt.h5: sample the dense volume and encode it, whatever the size");
    cmd->add_option("--margin", a->margin, "top-down: candidate cells around each refined detail (default 2)")->check(CLI::Range(1, 8));
    cmd->add_option("--refine-factor", a->refineFactor, "top-down: refine below details above this times eps ||u|| (default 0.1)")
        ->check(finiteIn(1e-6, 1.0));
    cmd->add_option("--level", a->level, "wabbit-shell: finest block level J (default 4)")->check(CLI::Range(0, 20));
    cmd->add_option("--min-level", a->minLevel, "wabbit-shell: coarsest block level (default 1)")->check(CLI::Range(0, 20));
    cmd->add_option("--bs", a->bs, "wabbit-shell: cells per block per axis (default 16)")->check(CLI::Range(2, 4096));
    cmd->add_option("--ghosts", a->ghosts, "wabbit-shell: ghost layers stored around each block (default 0)")->check(CLI::Range(0, 64));
    cmd->add_option("--radius", a->radius, "wabbit-shell: sphere radius in the unit cube, in (0, 1] (default 0.3)")->check(finiteAbove(0, 1));
    cmd->add_option("--dim", a->dim, "wabbit-shell: 2 or 3 (default 3)")->check(CLI::IsMember({2, 3}));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        if (a->name == kWabbitShell) {
            checkOutputPath(a->output);
            nlohmann::json j;
            writeWabbitShell(*a, j);
            j["name"] = a->name;
            j["output"] = a->output;
            j["bytes"] = fileBytes(a->output);
            j["seconds"] = total.seconds();
            j["peak_rss_bytes"] = peakRssBytes();
            emit(a->common, j);
            return;
        }
        const std::string ext = extensionOf(a->output);
        const bool wavelet = endsWith(a->output, ".wlt.h5");
        if (!wavelet && ext != ".npy" && ext != ".raw")
            throw InputError(fileMessage(a->output, "sample writes .npy, .raw or .wlt.h5 files"));
        checkOutputPath(a->output);
        if (wavelet && !(a->eps > 0)) throw InputError("--eps must be a positive number");
        const std::array<int, 3> dims = a->dims.empty() ? std::array<int, 3>{a->n, a->n, a->n} : parseDims(a->dims);
        if (a->sparse && a->dense) throw InputError("--sparse and --dense exclude each other");
        if (a->sparse && !wavelet) throw InputError(fileMessage(a->output, "--sparse writes a .wlt.h5 field (.npy and .raw are dense volumes)"));
        const bool topDown = wavelet && !a->dense && (a->sparse || double(dims[0]) * dims[1] * dims[2] > double(kTopDownPoints));
        if (topDown) {
            if (parseNorm(a->norm) != NormKind::Max) throw InputError("--norm l2: top-down sampling measures ||u|| by the max norm only");
            samples::AnalyticSample s;
            if (a->name == "hydrogen") {
                s = samples::hydrogenSample(dims, hydrogenOptions(*a));
            } else if (a->name == "convection") {
                s = samples::convectionSample(dims, convectionOptions(*a));
            } else if (a->name == "gaussian") {
                s = samples::gaussianSample(dims, a->width);
            } else {
                s = samples::analyticSample(a->name, dims);
            }
            samples::TopDownOptions to;
            to.order = a->order;
            to.eps = a->eps;
            to.float32 = a->dtype == "float32";
            to.margin = a->margin;
            to.refineFactor = a->refineFactor;
            Progress bar(a->common, "sample");
            to.progress = bar.callback();
            samples::TopDownStats st;
            Stopwatch genTime;
            const WaveletField f = samples::sampleTopDown(s, to, &st);
            const double tGenerate = genTime.seconds();
            Stopwatch writeTime;
            writeWaveletFile(a->output, f, sampleFileOptions());
            nlohmann::json j = fieldFigures(f);
            j["name"] = a->name;
            j["output"] = a->output;
            j["sampler"] = "topdown";
            j["dtype"] = f.sourceType;
            j["details_kept"] = f.detailCount();
            j["samples_evaluated"] = st.samples;
            j["details_computed"] = st.computed;
            j["details_closure"] = st.closureAdded;
            j["details_held"] = st.held;
            j["largest_level_candidates"] = st.largestLevel;
            j["work_bytes"] = st.workBytes;
            j["margin"] = a->margin;
            j["refine_factor"] = a->refineFactor;
            addRunFigures(j, a->output, tGenerate, writeTime, total);
            emit(a->common, j);
            return;
        }

        Stopwatch genTime;
        Volume v;
        std::array<bool, 3> periodic{false, false, false};
        if (a->name == "hydrogen") {
            v = samples::hydrogen(dims, hydrogenOptions(*a));
        } else if (a->name == "convection") {
            const samples::ConvectionOptions o = convectionOptions(*a);
            v = samples::convection(dims, o);
            for (int ax = 0; ax < 2; ++ax) periodic[ax] = o.periodic && dims[ax] > 1;
        } else if (a->name == "gaussian") {
            v = samples::gaussian(dims, a->width);
        } else if (a->name == "ramp") {
            v = samples::ramp(dims);
        } else {
            v = samples::step(dims);
        }
        if (a->dtype == "float32") {
            for (double& x : v.values) x = double(float(x));
            v.dtype = "float32";
        }
        const double tGenerate = genTime.seconds();

        nlohmann::json j;
        Stopwatch writeTime;
        if (wavelet) {
            EncodeOptions eo;
            eo.order = a->order;
            eo.eps = a->eps;
            eo.norm = parseNorm(a->norm);
            eo.periodic = periodic;
            Progress bar(a->common, "encode");
            eo.progress = bar.callback();
            const WaveletField f = encode(v, eo);
            writeWaveletFile(a->output, f, sampleFileOptions());
            j = fieldFigures(f);
            j["sampler"] = "dense";
            j["details_kept"] = f.detailCount();
        } else if (ext == ".npy") {
            writeNpy(a->output, v.values, v.dims, a->dtype == "float64");
        } else {
            writeRaw(a->output, v.values, a->dtype);
            j["read_with"] = "--dims " + std::to_string(dims[0]) + "," + std::to_string(dims[1]) + "," +
                             std::to_string(dims[2]) + " --dtype " + a->dtype + " --endian little";
        }
        const auto mm = std::minmax_element(v.values.begin(), v.values.end());
        j["name"] = a->name;
        j["output"] = a->output;
        j["dims"] = v.dims;
        j["origin"] = v.origin;
        j["spacing"] = v.spacing;
        j["periodic"] = periodic;
        j["dtype"] = v.dtype;
        j["field"] = v.name;
        j["range"] = {*mm.first, *mm.second};
        addRunFigures(j, a->output, tGenerate, writeTime, total);
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
