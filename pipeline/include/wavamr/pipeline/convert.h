#pragma once
/// @file convert.h
/// The conversion of a loaded field into one output file: the stage sequence
/// complete -> (region) -> node set -> preflight -> node values -> mesh -> write,
/// and the tables of output formats and mesh cell kinds. `wavamr convert`,
/// `report` and the benchmarks call it; the command only parses arguments and
/// prints the figures.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/parallel.h"
#include "wavamr/pipeline/load.h"

namespace wavamr {

/// Options of convertField(); the defaults are the command line's.
struct ConvertOptions {
    std::string input;          ///< named in the figures ("input"). Default "".
    std::string output;         ///< the file written; its extension picks the format.
    std::string format;         ///< vtu, vtk, chombo, vdb, htg whatever the extension ("": from it). Default "".
    std::string cells = "tetra";  ///< .vtu/.vtk: tetra, voxel, conforming, delaunay. Default tetra.
    std::string compression = "zlib";  ///< .vtu: zlib, lz4, none. Default zlib.
    int compressionLevel = 1;   ///< .vtu: 0 (VTK's) or 1..9. Default 1.
    std::string centering = "cell";  ///< Chombo: cell or node. Default cell.
    double boxEfficiency = 0.7;  ///< Chombo: clustering efficiency in (0, 1]. Default 0.7.
    int maxBoxSize = 0;         ///< Chombo: largest box side in cells, 0 no limit. Default 0.
    std::string vdb = "levels";  ///< OpenVDB: levels or single. Default levels.
    int vdbResolution = 256;    ///< OpenVDB single: voxels along the longest axis, 2..4096. Default 256.
    double vdbThreshold = -1;   ///< OpenVDB single: active where |u| > T*||u|| (< 0: the field's eps). Default -1.
    bool check = false;         ///< validate the completed tree with isComplete (not for solver leaves). Default false.
    /// Refuse (InputError) a conversion predicted to need more resident bytes. Default: none (0).
    long long maxMemory = 0;
    /// Progress in percent of the whole command (the load took 0..15; this
    /// reports 15..100). Default none.
    std::function<void(double percent)> progress;
};

/// The output format that @p path and the --format name @p format select.
/// @return its name: "vtu", "vtk", "chombo", "vdb" or "htg".
/// @throws InputError for an unknown extension or name.
std::string outputFormatName(const std::string& path, const std::string& format = "");

/// Checks every option of @p options before any work (format, cell kind,
/// compression, Chombo and OpenVDB settings).
/// @throws InputError naming the option.
void validateConvert(const ConvertOptions& options);

/// Converts @p loaded into options.output.
///
/// Stages: complete by bisection (unless the input gives its leaves, WABBIT),
/// --check, the region (loaded.region: the leaves that meet it, leavesInRegion;
/// for Chombo, OpenVDB and HTG, which describe a tree over the whole grid, the
/// rest of the domain is covered by the coarsest cells that hold none of them,
/// coarsestTiling), the node set, the memory preflight, node values (from the
/// WABBIT blocks where the tree is theirs, else the sparse inverse), mesh or
/// export, write.
/// @param loaded [in] the loaded field (consumed: the blocks are freed once used).
/// @param options [in] see ConvertOptions. @pre validateConvert(options) passed.
/// @param figures [in] figures gathered so far (the load's); returned with the
///        conversion's added: the field (fieldFigures), the tree, the stages'
///        seconds_* and peak_rss_bytes_*, predicted_*, the format's figures,
///        "bytes" and "peak_rss_bytes" (the largest stage peak, the load's included).
/// @throws InputError for a conversion predicted above options.maxMemory or a
///         region that keeps no leaf; RuntimeError for a failed write.
nlohmann::json convertField(LoadedField loaded, const ConvertOptions& options, nlohmann::json figures = {});

}  // namespace wavamr
