// wavamr info FILE [--json]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/pipeline/figures.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/error_bound.h"
#include "wavamr/io/wavelet_file.h"

namespace wavamr::cli {

namespace {
struct InfoArgs {
    Common common;
    std::string input, dims, dtype, endian = "little", array;
};
}  // namespace

void addInfoCommand(CLI::App& app) {
    auto a = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Describe a wavelet file or a volume");
    cmd->add_option("input", a->input, "A *.wlt.h5 or a volume (.npy, .raw, .vti, .nrrd, FILE.h5:/dataset)")->required();
    cmd->add_option("--dims", a->dims, ".raw only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw only: sample type");
    cmd->add_option("--endian", a->endian, ".raw only: little or big");
    cmd->add_option("--array", a->array, ".vti only: point-data array to read (default: the active scalars)");
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        nlohmann::json j;
        if (isWaveletFile(a->input)) {
            const WaveletField f = readWaveletFile(a->input);
            j = fieldFigures(f);
            j["kind"] = "wavelet";
            const WaveletFileSizes s = waveletFileSizes(a->input);
            j["format_version"] = s.version;
            j["value_coding"] = s.valueCoding;
            j["quant_step"] = s.quantStep;
            if (s.version >= 2) {
                j["index_code_bytes"] = s.indexCodeBytes;
                j["value_code_bytes"] = s.valueCodeBytes;
            }
            j["bits_per_value"] = double(fileBytes(a->input)) * 8.0 / double(std::max<std::int64_t>(f.grid.inputCount(), 1));
            // The bytes each eps needs (version 3: a prefix of the file) and
            // the proven bound on the max error of what that prefix holds.
            const Amplification amp = amplification(f.grid);
            j["amplification"] = {{"details", amp.details}, {"coarse", amp.coarse}, {"exact", amp.exact}};
            nlohmann::json rows = nlohmann::json::array();
            if (s.version >= 3) {
                for (const WaveletFileSizes::Prefix& p : s.prefixes)
                    rows.push_back({{"eps", p.eps},
                                    {"bytes", s.headerBytes + p.codeBytes},
                                    {"code_bytes", p.codeBytes},
                                    {"details", p.details},
                                    {"max_error_bound", maxErrorBound(amp, p.eps, f.normValue, s.quantStep)}});
            } else {
                rows.push_back({{"eps", f.eps},
                                {"bytes", fileBytes(a->input)},
                                {"code_bytes", s.indexCodeBytes + s.valueCodeBytes},
                                {"details", s.details},
                                {"max_error_bound", maxErrorBound(amp, f.eps, f.normValue, s.quantStep)}});
            }
            j["bytes_per_eps"] = rows;
            if (!a->common.json) {
                std::cout << "bytes per eps (a reader at eps >= E reads the first 'bytes'; bound = max |u - u_E| proven):\n";
                std::cout << "  eps           bytes      details    max_error_bound\n";
                for (const auto& r : rows) {
                    char line[160];
                    std::snprintf(line, sizeof line, "  %-12.6g  %-9lld  %-9lld  %.6g\n", r["eps"].get<double>(),
                                  (long long)r["bytes"].get<std::int64_t>(), (long long)r["details"].get<std::int64_t>(),
                                  r["max_error_bound"].get<double>());
                    std::cout << line;
                }
            }
        } else if (isWabbitFile(a->input)) {
            const WabbitData w = readWabbit({a->input});
            j["kind"] = "wabbit";
            j["field"] = w.fieldNames.front();
            j["dim"] = w.dim;
            j["version"] = w.version;
            j["blocks"] = w.blocks.size();
            j["block_size"] = w.bs;
            j["ghosts"] = w.ghosts;
            j["domain"] = w.domain;
            j["periodic"] = w.periodic;
            j["levels"] = {w.minLevel, w.maxLevel};
            j["fine_points"] = w.finePoints();
            j["time"] = w.time;
            j["iteration"] = w.iteration;
            j["pruned"] = w.pruned;
            j["shared_node_mismatch"] = w.sharedNodeMismatch;
            if (w.sharedNodeMismatch > 0) j["shared_node_mismatch_at"] = w.sharedNodeMismatchAt;
            nlohmann::json perLevel = nlohmann::json::object();
            for (const auto& b : w.blocks) perLevel[std::to_string(b.level)] = perLevel.value(std::to_string(b.level), 0) + 1;
            j["blocks_per_level"] = perLevel;
        } else if (isVolumePath(a->input)) {
            ReadOptions ro;
            if (!a->dims.empty()) ro.dims = parseDims(a->dims);
            ro.dtype = a->dtype;
            ro.endian = a->endian;
            ro.array = a->array;
            const Volume v = readVolume(a->input, ro);
            j["kind"] = "volume";
            j["dims"] = v.dims;
            j["origin"] = v.origin;
            j["spacing"] = v.spacing;
            j["dtype"] = v.dtype;
            j["field"] = v.name;
            j["points_total"] = v.count();
            const auto mm = std::minmax_element(v.values.begin(), v.values.end());
            j["range"] = {*mm.first, *mm.second};
        } else {
            // stat, not open: a FIFO would block an ifstream.
            std::error_code ec;
            if (!std::filesystem::exists(a->input, ec)) throw InputError(fileMessage(a->input, "cannot open the file (missing)"));
            if (!std::filesystem::is_regular_file(a->input, ec)) throw InputError(fileMessage(a->input, "not a regular file"));
            throw InputError(fileMessage(a->input, "not a wavamr wavelet file nor a known volume format"));
        }
        j["file"] = a->input;
        j["bytes"] = fileBytes(a->input);
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
