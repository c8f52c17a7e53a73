#pragma once
/// @file load.h
/// A field from any input the tool reads: a uniform volume (encoded), a
/// wavamr wavelet file (*.wlt.h5), or WABBIT solver output (the field built
/// block by block, the blocks' cells as the AMR leaves). Every command that
/// takes a field (convert, render, report) loads it here, so every command takes
/// every input.

#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/amr/tree.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/pipeline/region.h"
#include "wavamr/pipeline/stages.h"
#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr {

/// What an input file holds.
enum class InputKind {
    Volume,   ///< a uniform volume (.npy, .raw, .vti, .nrrd/.nhdr, FILE.h5:/dataset)
    Wavelet,  ///< a wavamr wavelet file (*.wlt.h5)
    Wabbit,   ///< WABBIT solver output (HDF5 blocks)
};
const char* inputKindName(InputKind k);  ///< "volume", "wavelet", "wabbit"

/// The kind of @p path, by content where the extension is shared (.h5).
/// @throws InputError naming the file when it is none of them.
InputKind inputKind(const std::string& path);

/// Options of loadField().
struct LoadOptions {
    ReadOptions read;        ///< volume readers (.raw needs dims and dtype)
    EncodeOptions encode;    ///< how a volume is encoded (eps default 1e-2 there)
    /// Re-threshold to this eps when it is larger than the field's own (0: as
    /// stored; a volume is encoded at it when > 0). Default 0.
    double eps = 0.0;
    /// Keep no detail of a level finer than this (truncateLevels): the tree's
    /// finest cells are then of this level; WABBIT blocks finer than it are
    /// re-adapted (the tree is completed from the field). Negative: all levels. Default -1.
    int maxLevel = -1;
    /// Restrict the job to this box of the domain (world coordinates, region.h).
    /// The field of a volume or wavelet file is loaded whole (it is what is kept);
    /// of a WABBIT file only the blocks of the region and their halo are read
    /// (WabbitRegion), and the leaves come from those blocks. The tree is
    /// restricted by the consumer (convertField, render) before the node set.
    /// Checked against the domain after the load (fineRegion). Default none.
    std::optional<Region> region;
    /// Refuse (InputError, exit 2) when the load is predicted to need more
    /// resident bytes than this; <= 0: no check. Default 0.
    long long maxMemory = 0;
    /// WABBIT without eps: keep the blocks for node values (LoadedField::blocks). Default true.
    bool keepBlocks = true;
    /// Stage figures (seconds_read, seconds_encode, ...), if given.
    StageLog* log = nullptr;
    ProgressCallback progress;  ///< encoding progress. Default none.
};

/// A loaded field and what came with it.
struct LoadedField {
    InputKind kind = InputKind::Wavelet;
    WaveletField field;
    /// The input's own AMR leaves (WABBIT without eps: the blocks' cells); empty
    /// when the tree is to be completed from the field.
    AmrTree tree;
    /// WABBIT blocks, kept when `tree` comes from them: the node values as the
    /// solver wrote them (wabbitNodeValues). Null otherwise.
    std::unique_ptr<WabbitData> blocks;
    /// The region of LoadOptions::region, if any.
    std::optional<Region> region;
    /// Figures of the input: "input_kind", "region" (when given), and "solver"
    /// for WABBIT (with "blocks_read" of "file_blocks" under a region).
    nlohmann::json figures;
    /// The plan of the load stages (their predicted bytes), for the report.
    std::int64_t predictedLoadBytes = 0;
};

/// Loads @p path (InputKind) as a field, re-thresholded to options.eps when that
/// is larger than the field's own.
/// @throws InputError for bad input or a prediction above options.maxMemory
///         (before the large allocation); RuntimeError if interrupted.
LoadedField loadField(const std::string& path, const LoadOptions& options = {});

/// Predicted peak bytes of loadField(path, options) beyond what is resident,
/// from the file's header alone (sizes, block counts, detail counts).
std::int64_t loadFieldWorkBytes(const std::string& path, const LoadOptions& options = {});

}  // namespace wavamr
