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
#include <vector>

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
    /// WABBIT to Chombo or OpenVDB levels (convertWabbitBlocks): "auto" (the
    /// blocks where the tree allows), "blocks" (refuse otherwise) or "field"
    /// (always through the wavelet field). Default auto.
    std::string via = "auto";
    /// Refuse (InputError) a conversion predicted to need more resident bytes. Default: none (0).
    long long maxMemory = 0;
    /// Progress in percent of the whole command (the load took 0..15; this
    /// reports 15..100). Returning true asks to stop: every stage (tree,
    /// nodes, values, mesh, writers and exporters) then throws RuntimeError
    /// "interrupted" and leaves no output. Default none.
    ProgressCallback progress;
};

/// The output format that @p path and the --format name @p format select.
/// @return its name: "vtu", "vtk", "chombo", "vdb" or "htg".
/// @throws InputError for an unknown extension or name.
std::string outputFormatName(const std::string& path, const std::string& format = "");

/// The optional parts this build has: "vtk" (.vtu/.vtk output, the field's
/// .htg; WAVAMR_WITH_VTK), "openvdb" (.vdb; WAVAMR_WITH_OPENVDB) and "cgal"
/// (--cells delaunay; WAVAMR_USE_CGAL), in that order. A format whose part is
/// missing is refused by validateConvert() with an InputError naming the option.
std::vector<std::string> buildFeatures();

/// Checks every option of @p options before any work (format, cell kind,
/// compression, Chombo and OpenVDB settings).
/// @throws InputError naming the option.
void validateConvert(const ConvertOptions& options);

/// True when options.output of options.input goes straight from the WABBIT
/// blocks (convertWabbitBlocks) rather than through the field: a WABBIT input,
/// Chombo or OpenVDB level grids, no re-adaptation (@p readapts: --eps,
/// --max-level or --region given) and options.via not "field".
/// @throws InputError when options.via is "blocks" and the case is not one of these.
bool wantsWabbitBlocks(const ConvertOptions& options, bool readapts);

/// WABBIT to Chombo or OpenVDB level grids straight from the blocks
/// (io/wabbit_export.h: no field, tree or node set, so the peak is the blocks'
/// values and the output's own structures): read, preflight (options.maxMemory,
/// from the header, then from the blocks), export.
/// @param figures [in,out] the conversion's figures are added ("via": "blocks").
/// @return false, with figures["via_blocks_refused"] saying why and nothing
///         written, when the tree needs the general path (loadField and
///         convertField then take it).
/// @throws InputError as convertField, or when options.via is "blocks" and the tree needs the field.
bool convertWabbitBlocks(const ConvertOptions& options, nlohmann::json& figures);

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
