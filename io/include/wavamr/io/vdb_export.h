#pragma once
/// @file vdb_export.h
/// Defined in the target wavamr::io_vdb (links OpenVDB).
/// A wavelet field as OpenVDB FloatGrids (docs/formats.md, "OpenVDB").
///
/// Levels (default): one fog-volume grid per tree level from
/// isotropicLevel(grid) to the finest (coarser leaves are split down to it,
/// as refineTo does), holding as active voxels the corners of that level's
/// leaves inside the cropped domain (amr/levels.h), with the field's decoded
/// values there (exact: the corners are fine grid points; only they are
/// evaluated, by one sparse inverse bit-identical to decode()). Voxel (i, j, k) of
/// tree level j is the fine point (i, j, k) * 2^(J-j), so its world position
/// is origin + spacing * 2^(J-j) * (i, j, k): voxel size spacing * 2^(J-j),
/// voxel (0,0,0) centred on the field's origin. Grids follow OpenVDB's
/// MultiResGrid convention, level n = J - j (0 the finest): named
/// `<field>_level_<n>`, with metadata MultiResGrid_Level = n and
/// MultiResGrid_Levels = J - isotropicLevel + 1 (int64), plus
/// wavamr_tree_level = j. A level without leaves gives an empty grid, so the
/// levels stay contiguous.
///
/// Single: one grid named `<field>` sampled from the field on a uniform lattice
/// of `resolution` voxels along the longest axis (fine step s = (size-1) /
/// (resolution-1) on that axis, the same step on the others), trilinear in the
/// decoded grid (equal to Eq. (1) summation), evaluated a batch of slabs at a
/// time from the corners it reads; a voxel is active where
/// |u| > activeThreshold * ||u|| (||u|| the field's own norm, normValue).

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/tree.h"
#include "wavamr/io/vdb.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Which grids exportVdb() writes.
enum class VdbMode {
    Levels,  ///< one grid per AMR level
    Single,  ///< one resampled grid
};

/// Options of exportVdb().
struct VdbExportOptions {
    VdbMode mode = VdbMode::Levels;  ///< Default Levels.
    /// Single: voxels along the longest axis (2..4096). Default 256.
    int resolution = 256;
    /// Single: active where |u| > activeThreshold * ||u||; negative means the
    /// field's own eps (below it values are within the thresholding error), or
    /// 1e-3 for an unthresholded field. Default -1.
    double activeThreshold = -1;
    bool blosc = true;          ///< Blosc compression (else zip). Default true.
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// Figures of one written grid.
struct VdbGridFigures {
    std::string name;
    int treeLevel = -1;             ///< -1 for the single grid
    double voxelSize = 0;
    std::int64_t activeVoxels = 0;
};

/// What exportVdb() wrote.
struct VdbExportFigures {
    std::vector<VdbGridFigures> grids;
    double activeThreshold = 0;     ///< single mode: the relative threshold used
    std::array<int, 3> lattice{0, 0, 0};  ///< single mode: samples per axis
    long long bytes = 0;
};

/// The per-level grids of exportVdb() (VdbMode::Levels), without writing.
/// @param field [in] the field. @param tree [in] an AMR tree over its grid.
/// @throws InputError "OpenVDB: ..." for non-cubic cells (VDB voxels are cubes)
///         or a tree that is not over the field's grid or does not tile it.
std::vector<VdbGrid> vdbLevelGrids(const WaveletField& field, const AmrTree& tree, const VdbExportOptions& options = {});

/// The resampled grid of exportVdb() (VdbMode::Single), without writing.
/// @param threshold [out] if not null, the relative active threshold used.
/// @param lattice [out] if not null, samples per axis.
/// @throws InputError "OpenVDB: ..." for non-cubic cells or a resolution out of range.
VdbGrid vdbResampledGrid(const WaveletField& field, const VdbExportOptions& options = {}, double* threshold = nullptr,
                         std::array<int, 3>* lattice = nullptr);

/// Peak bytes exportVdb() allocates for @p field, @p tree and @p options,
/// beside its inputs. Levels: the tree's levels (9 bytes per cell), the grids'
/// voxels (16 bytes each), the largest of the corner keys of one level, the
/// point list while it is collected, the sparse inverse over it
/// (valuesAtWorkBytes) and the looked-up points; then the grids with their
/// OpenVDB trees (writeVdbWorkBytes). It derives the grids as the export does.
/// Single: an upper bound, a batch of lattice slabs plus every lattice sample
/// active (the active count is only known once the field is evaluated).
/// @throws InputError as exportVdb().
std::int64_t vdbExportWorkBytes(const WaveletField& field, const AmrTree& tree, const VdbExportOptions& options = {});

/// Builds the grids for options.mode and writes them to @p path atomically.
/// @param tree [in] used in Levels mode only.
VdbExportFigures exportVdb(const WaveletField& field, const AmrTree& tree, const std::string& path, const VdbExportOptions& options = {});

}  // namespace wavamr
