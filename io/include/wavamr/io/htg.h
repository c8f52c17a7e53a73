#pragma once
/// @file htg.h
/// Defined in the target wavamr::io_vtk (links VTK).
/// A wavelet field and its AMR tree as a VTK HyperTreeGrid, written with VTK's
/// XML writer (`.htg`; docs/formats.md, "VTK HyperTreeGrid").
///
/// Branch factor 2. The root grid is the level-isotropicLevel(grid) cells of
/// the cropped domain (amr/levels.h), one hyper tree per root cell; coarser
/// leaves are split down to that level, finer ones are the tree's own. A 2-D
/// or 1-D field gives a 2-D or 1-D HyperTreeGrid over its non-unit axes.
/// Root coordinates are world coordinates (origin + spacing * fine index), one
/// array per axis, so cells that are not cubes (different spacing per axis)
/// are expressed as they are: HyperTreeGrid bisects each root cell along every
/// axis, whatever its shape. Every tree node (leaf or not) carries the field at
/// its centre, exactly (trilinear in the decoded grid, which equals Eq. (1)
/// summation; only the fine points those centres read are evaluated, by one
/// sparse inverse bit-identical to decode()), in a cell array named after the field; the leaves' values are
/// the data, the others serve level-of-detail views.

#include <array>
#include <cstdint>
#include <string>

#include "wavamr/amr/tree.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of exportHtg().
struct HtgExportOptions {
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// What exportHtg() wrote.
struct HtgExportFigures {
    std::array<int, 3> rootCells{1, 1, 1};  ///< root cells per field axis
    std::int64_t trees = 0;
    std::int64_t leaves = 0;
    std::int64_t vertices = 0;   ///< tree nodes, leaves included (values written)
    int depth = 0;               ///< levels below the roots, plus one
    long long bytes = 0;
};

/// Peak bytes exportHtg() allocates for @p field and @p tree beside them: the
/// tree's levels (9 bytes per cell), and the largest of the point list while
/// it is collected, the sparse inverse over it (valuesAtWorkBytes), and the
/// looked-up points with VTK's HyperTreeGrid and writer (per tree and per node;
/// measured figures, VTK does not declare them). Follows the tree's cells,
/// never the fine grid. It lists the points as the export does.
/// @throws InputError as exportHtg().
std::int64_t htgExportWorkBytes(const WaveletField& field, const AmrTree& tree, const HtgExportOptions& options = {});

/// Builds the HyperTreeGrid and writes it to @p path (.htg) atomically.
/// @param field [in] the field. @param tree [in] an AMR tree over its grid.
/// @throws InputError "HyperTreeGrid: ..." for a tree that is not over the
///         field's grid or does not tile it; RuntimeError if VTK fails to write.
HtgExportFigures exportHtg(const WaveletField& field, const AmrTree& tree, const std::string& path, const HtgExportOptions& options = {});

}  // namespace wavamr
