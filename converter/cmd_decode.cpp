// wavamr decode FIELD.wlt.h5 -o OUT.npy [--level L] [--eps E] [--region X0,X1,Y0,Y1,Z0,Z1] [--dtype float32|float64]
//               [--max-memory BYTES] [--plan]
//
// The whole finest grid goes through the dense inverse (the oracle); --level
// below the finest or --region goes through the sparse inverse at the points
// asked for (pipeline/decode.h), so memory follows the output, not the file's grid.
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/decode.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/pipeline/region.h"

namespace wavamr::cli {

namespace {
struct DecodeArgs {
    Common common;
    std::string input, output, dtype = "float32", region, maxMemory;
    int level = -1;
    double eps = 0.0;
    bool plan = false;
};
}  // namespace

void addDecodeCommand(CLI::App& app) {
    auto a = std::make_shared<DecodeArgs>();
    CLI::App* cmd = app.add_subcommand("decode", "Inverse-transform a wavelet file onto its uniform grid (.npy)");
    cmd->add_option("input", a->input, "Wavelet file (*.wlt.h5)")->required();
    cmd->add_option("-o,--output", a->output, "Output .npy, shape (nz, ny, nx) as the input (not written with --plan)");
    cmd->add_option("--level", a->level, "Decode onto the grid of this level, 0..30 (default: the finest)")->check(finiteIn(0, 30));
    cmd->add_option("--region", a->region, "Only the level's points of the smallest box of its grid that holds this box, "
                                           "X0,X1,Y0,Y1,Z0,Z1 in world coordinates (2-D: X0,X1,Y0,Y1); --json gives its origin");
    cmd->add_option("--eps", a->eps, "Decode the field thresholded at this eps: of a version-3 file only the prefix it needs is read "
                                     "(default: the file's own eps, all of it)")
        ->check(finiteIn(0, 1e6));
    cmd->add_option("--dtype", a->dtype, "float32 or float64 (default float32)")->check(CLI::IsMember({"float32", "float64"}));
    cmd->add_option("--max-memory", a->maxMemory, "Refuse (exit 2) a decode predicted to need more, e.g. 2G (default: available memory)");
    cmd->add_flag("--plan", a->plan, "Print the shape, the result's bytes and the predicted peak (with --json) without decoding");
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        if (!a->plan) {
            if (a->output.empty()) throw InputError("decode: -o OUT.npy is required (or --plan)");
            if (extensionOf(a->output) != ".npy") throw InputError(fileMessage(a->output, "decode writes .npy files only"));
            checkOutputPath(a->output);
            refuseOverwrite(a->output, {a->input});
        }
        WaveletReadOptions ro;
        ro.eps = a->eps;
        WaveletReadStats read;
        const WaveletField f = readWaveletFile(a->input, ro, &read);
        if (a->level > f.grid.maxLevel())
            throw InputError(fileMessage(a->input, "--level " + std::to_string(a->level) + " is past the finest level " +
                                                       std::to_string(f.grid.maxLevel())));
        std::optional<FineRegion> region;
        if (!a->region.empty()) region = fineRegion(parseRegion(a->region), f);
        const DecodeBox box = decodeBox(f.grid, a->level, region);
        // Sparse unless the whole finest grid is asked for (same values either way).
        const bool sparse = region || box.level < f.grid.maxLevel();
        const std::int64_t outBytes = box.count() * (a->dtype == "float64" ? 8 : 4);
        MemoryPlan plan;
        plan.add("decode", sparse ? decodeRegionWorkBytes(f, box) : decodeWorkBytes(f.grid, box.level), box.count() * 8);
        plan.add("write", outBytes);
        nlohmann::json j;
        j["input"] = a->input;
        j["eps"] = f.eps;
        j["code_bytes_read"] = read.codeBytesRead;
        j["code_bytes"] = read.codeBytes;
        j["shape"] = box.shape;
        j["level"] = box.level;
        j["points"] = box.count();
        j["values_bytes"] = box.count() * 8;
        j["first_index"] = box.first;
        std::array<double, 3> origin{}, spacing{};
        for (std::size_t t = 0; t < 3; ++t) {
            origin[t] = f.origin[t] + f.spacing[t] * box.first[t];
            spacing[t] = f.spacing[t] * box.stride[t];
        }
        j["origin"] = origin;
        j["spacing"] = spacing;
        j["path"] = sparse ? "sparse" : "dense";
        j["predicted_peak_bytes"] = plan.peak();
        if (a->plan) {
            emit(a->common, j);
            return;
        }
        const long long maxMemory = a->maxMemory.empty() ? availableMemoryBytes() : parseByteSize(a->maxMemory);
        plan.require(maxMemory, a->input, "decoding", "decode a part (--region) or a coarser level (--level)");
        std::array<int, 3> shape = box.shape;
        const std::vector<double> v = sparse ? decodeRegion(f, box) : decode(f, box.level, &shape);
        writeNpy(a->output, v, shape, a->dtype == "float64");
        j["output"] = a->output;
        j["bytes"] = fileBytes(a->output);
        j["seconds"] = total.seconds();
        j["peak_rss_bytes"] = peakRssBytes();
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
