// wavamr decode FIELD.wlt.h5 -o OUT.npy [--level L] [--dtype float32|float64]
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"

namespace wavamr::cli {

namespace {
struct DecodeArgs {
    Common common;
    std::string input, output, dtype = "float32";
    int level = -1;
};
}  // namespace

void addDecodeCommand(CLI::App& app) {
    auto a = std::make_shared<DecodeArgs>();
    CLI::App* cmd = app.add_subcommand("decode", "Inverse-transform a wavelet file onto its uniform grid (.npy)");
    cmd->add_option("input", a->input, "Wavelet file (*.wlt.h5)")->required();
    cmd->add_option("-o,--output", a->output, "Output .npy, shape (nz, ny, nx) as the input")->required();
    cmd->add_option("--level", a->level, "Decode onto the grid of this level (default: the finest)");
    cmd->add_option("--dtype", a->dtype, "float32 or float64 (default float32)")->check(CLI::IsMember({"float32", "float64"}));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        if (extensionOf(a->output) != ".npy") throw InputError(fileMessage(a->output, "decode writes .npy files only"));
        checkOutputPath(a->output);
        const WaveletField f = readWaveletFile(a->input);
        if (a->level > f.grid.maxLevel())
            throw InputError(fileMessage(a->input, "--level " + std::to_string(a->level) + " is past the finest level " +
                                                       std::to_string(f.grid.maxLevel())));
        std::array<int, 3> shape{};
        const std::vector<double> v = decode(f, a->level, &shape);
        writeNpy(a->output, v, shape, a->dtype == "float64");
        nlohmann::json j;
        j["output"] = a->output;
        j["shape"] = shape;
        j["level"] = a->level < 0 ? f.grid.maxLevel() : a->level;
        j["bytes"] = fileBytes(a->output);
        j["seconds"] = total.seconds();
        j["peak_rss_bytes"] = peakRssBytes();
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
