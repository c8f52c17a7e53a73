#pragma once
/// @file chombo_export.h
/// A wavelet field and its AMR tree as a Chombo HDF5 file (docs/formats.md,
/// "Chombo HDF5"): block levels from amr/boxes.h, values from the field.
///
/// Chombo level 0 is tree level isotropicLevel(grid) over the cropped domain
/// (amr/levels.h); level b holds tree level isotropicLevel + b, refinement
/// ratio 2. Cell-centred values (default) are the field at each cell's centre,
/// exactly: the trilinear interpolant of the decoded grid, which equals Eq. (1)
/// summation (wavelet/evaluate.h); at every level but the finest a cell centre
/// is a fine grid point, so the value is the decoded sample itself. Node-centred
/// values (data_centering = 7, Chombo's NodeAMRIO) are the decoded samples at
/// the boxes' nodes. Only those fine points are evaluated (one sparse inverse,
/// bit-identical to decode()), so memory follows the values written
/// (chomboExportWorkBytes). dx is the world spacing times the level's stride; world
/// coordinates are the root attribute wavamr_origin plus Chombo's (which start
/// at 0). A 2-D field uses its two non-unit axes in order as Chombo's i, j.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/boxes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/io/chombo.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of exportChombo().
struct ChomboExportOptions {
    BoxOptions boxes;           ///< clustering (efficiency default 0.7, see amr/boxes.h)
    bool nodeCentred = false;   ///< write node values, data_centering = 7. Default false (cell centres).
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// Figures of one Chombo level.
struct ChomboLevelFigures {
    int treeLevel = 0;
    double dx = 0;
    std::vector<IndexBox> boxes;         ///< in Chombo's axes (i, j[, k]), cell indices of the level
    std::int64_t treeCells = 0;     ///< cells of the tree on the level (inside the domain)
    std::int64_t boxCells = 0;
    double efficiency = 1;          ///< treeCells / boxCells
};

/// What exportChombo() wrote.
struct ChomboExportFigures {
    std::vector<ChomboLevelFigures> levels;
    std::array<int, 3> axes{0, 1, 2};   ///< field axis of Chombo axis i, j, k (2-D: the two used axes)
    std::array<int, 3> domainCells{1, 1, 1};  ///< level-0 cells per Chombo axis
    bool embedded = false;          ///< the domain reaches past the input's last sample on some axis
    std::int64_t values = 0;        ///< values written, all levels
    long long bytes = 0;            ///< file size
};

/// Builds the Chombo file of @p field over @p tree without writing it.
/// @param field [in] the field (its grid is the tree's).
/// @param tree [in] an AMR tree over the field's grid (amr/complete.h).
/// @param options [in] see ChomboExportOptions.
/// @param figures [out] if not null, levels, boxes and efficiencies.
/// @throws InputError "Chombo: ..." for a 1-D field, non-cubic cells (Chombo has
///         one dx per level), a tree that is not over the field's grid or does
///         not tile it. RuntimeError if the progress callback asks to stop.
ChomboFile buildChombo(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options = {},
                       ChomboExportFigures* figures = nullptr);

/// Peak bytes buildChombo() / exportChombo() allocate for @p field, @p tree
/// and @p options, beside their inputs: the tree's levels (9 bytes per cell),
/// the boxes, and the largest of the point list while it is collected, the
/// sparse inverse over it (valuesAtWorkBytes) and the written values (8 bytes
/// each) with the looked-up points. Follows the tree and the values written,
/// never the fine grid. It derives the levels, boxes and point list as the
/// export does (so it costs about as much time, and less memory).
/// @throws InputError as buildChombo().
std::int64_t chomboExportWorkBytes(const WaveletField& field, const AmrTree& tree, const ChomboExportOptions& options = {});

/// buildChombo() then writeChombo() to @p path, atomically (no file on failure).
/// @return the figures, bytes included.
ChomboExportFigures exportChombo(const WaveletField& field, const AmrTree& tree, const std::string& path,
                                 const ChomboExportOptions& options = {});

}  // namespace wavamr
