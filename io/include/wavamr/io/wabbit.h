#pragma once
/// @file wabbit.h
/// Reader for the HDF5 output of the WABBIT wavelet-adaptive solver
/// (github adaptive-cfd/WABBIT); layout in docs/formats.md.
///
/// A WABBIT file holds blocks of a quad/octree: each block of level L has Bs
/// cells per axis (Bs+1 nodes: node-centred data on a point-based grid) of width
/// domain / (2^L Bs). wavamr places every block on one fine index space, the
/// grid of the finest level present: fine cells per axis = 2^Lmax * Bs.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr {

/// One block placed on the fine index space.
struct WabbitBlock {
    int level = 0;                       ///< tree level L (0: one block for the domain)
    std::array<int, 3> index{0, 0, 0};   ///< block index on its level (x, y, z)
    std::array<int, 3> lower{0, 0, 0};   ///< fine index of its first node (x, y, z)
    int stride = 1;                      ///< fine cells per block cell: 2^(Lmax - L)
    std::int64_t treecode = 0;           ///< as stored (numeric form), or -1 for the old form
};

/// The blocks of one or several WABBIT files of the same grid.
struct WabbitData {
    std::string path;                      ///< first file
    std::vector<std::string> fieldNames;   ///< one per file (from the dataset name / file stem)
    int dim = 3;                           ///< 2 or 3
    int version = 0;                       ///< the file's `version` attribute (0 if absent)
    std::array<int, 3> bs{1, 1, 1};        ///< cells per block per axis (1 for the unused axis)
    int ghosts = 0;                        ///< ghost points stored around each block (stripped)
    std::array<double, 3> domain{1, 1, 1}; ///< domain size per axis
    std::array<bool, 3> periodic{false, false, false};
    double time = 0.0;
    int iteration = 0;
    int maxLevel = 0;                      ///< Lmax: finest level present
    int minLevel = 0;
    std::array<int, 3> fineCells{1, 1, 1}; ///< 2^Lmax * Bs per used axis
    std::vector<WabbitBlock> blocks;
    /// values[c][b * nodesPerBlock + i + (Bs+1)*(j + (Bs+1)*k)]: component c, block b, x fastest.
    std::vector<std::vector<double>> values;
    bool pruned = false;                   ///< blocks do not cover the domain (mask fields)
    /// Blocks in the file; more than blocks.size() when a region was read
    /// (readWabbit with a WabbitRegion: the other blocks are not loaded).
    std::int64_t fileBlocks = 0;
    double sharedNodeMismatch = 0.0;       ///< largest difference of a node shared by two blocks
    std::string sharedNodeMismatchAt;      ///< where (blocks and fine index), if nonzero

    std::int64_t nodesPerBlock() const { return std::int64_t(bs[0] + 1) * (dim > 1 ? bs[1] + 1 : 1) * (dim > 2 ? bs[2] + 1 : 1); }
    /// Fine-grid points per axis: fineCells (+1 on bounded axes); 1 for the unused axis.
    std::array<int, 3> finePoints() const;
};

/// The `time` attribute of a WABBIT file (0 if absent). @throws InputError.
double wabbitTime(const std::string& path);

/// The warning to print when blocks disagree on shared nodes ("" when they agree):
/// the file, the largest difference and where it is.
std::string sharedNodeWarning(const WabbitData& data);

/// A part of a WABBIT domain to read, in the file's world coordinates (origin
/// 0, extent domain-size per axis; the unused axis of a 2-D file is ignored).
/// The blocks read are those whose closed box meets the box [lo, hi] widened by
/// a halo of 16 cells of the finest such block on every side (periodic axes
/// wrap): every point of the region then has, in the blocks read, all the
/// blocks its value depends on (its owner, the blocks of its prediction
/// stencils and theirs), so wabbitField and wabbitNodeValues give there the
/// values the whole file gives.
struct WabbitRegion {
    std::array<double, 3> lo{0, 0, 0};
    std::array<double, 3> hi{0, 0, 0};
};

/// Sizes of a WABBIT file from its header (no block data read).
struct WabbitShape {
    int dim = 3;                 ///< 2 or 3
    std::int64_t blocks = 0;     ///< N
    std::int64_t storedPerBlock = 0;  ///< points stored per block (with ghosts)
    /// Bytes of the stored dataset read as float64 (the ghosts are stripped, so
    /// the blocks' values in memory take at most this much).
    std::int64_t valueBytes() const { return 8 * blocks * storedPerBlock; }
};
/// @param region [in] if given, `blocks` counts only the blocks readWabbit
///        would read for it (the tree codes and block coordinates are read).
/// @throws InputError if @p path has no readable `blocks` dataset of rank 3 or 4.
WabbitShape wabbitShape(const std::string& path, const WabbitRegion* region = nullptr);

/// True if @p path is an HDF5 file with WABBIT's `blocks` dataset and its attributes.
bool isWabbitFile(const std::string& path);

/// Reads one file, or several files of the same grid as components of one field.
/// Checks: dataset shapes agree, every block lies inside the domain, no two blocks
/// overlap, spacing matches level and block size, all files share the grid.
/// @param region [in] if given, only the blocks of the region and its halo
///        (WabbitRegion) are read, by hyperslabs of runs of consecutive blocks,
///        kept in file order; the grid (finest level, fine cells) is still the
///        whole file's. The checks of the block layout cover every block.
/// @throws InputError naming the file, the dataset and the block; or when the
///         region holds no block.
WabbitData readWabbit(const std::vector<std::string>& paths, const WabbitRegion* region = nullptr);

/// The blocks of @p path placed and checked as readWabbit does, without their
/// values (`values` empty): tree codes, levels and coordinates only, O(blocks).
/// @throws InputError as readWabbit.
WabbitData wabbitLayout(const std::string& path);

/// Reads only the blocks of @p path whose indices in the file are @p blocks
/// (ascending), by hyperslabs of runs of consecutive blocks: one rank's share
/// of an MPI conversion. The grid is the whole file's; the shared-node check
/// covers the blocks read. @throws InputError as readWabbit.
WabbitData readWabbitBlocks(const std::string& path, const std::vector<std::size_t>& blocks);

/// The field on the uniform fine grid (component @p component): finer blocks as
/// stored, coarser blocks prolongated by the order-4 interpolating subdivision
/// that WABBIT's CDF40 wavelet (and wavamr's order 4) uses; empty space (pruned
/// trees) is 0. Geometry: origin 0, spacing domain / fineCells.
/// @param[out] covered if given, 1 where a block covers the fine point.
Volume wabbitToVolume(const WabbitData& data, int component = 0, std::vector<std::uint8_t>* covered = nullptr);

/// The grid hierarchy of a WABBIT file: the fine grid of its finest level
/// (finePoints()), its periodic axes, order 4 (WABBIT's CDF40 is the same
/// interpolating wavelet).
/// @throws InputError if the block size cannot be laid on the hierarchy without
///         padding, or a block's cells are not cells of one level (docs/formats.md).
GridHierarchy wabbitGrid(const WabbitData& data);

/// The wavelet field of a WABBIT file (component @p component), built block by
/// block without any array of the fine grid: every block node is kept (and the
/// points the prediction stencils need) whatever its detail, so the field equals
/// the blocks' data at every block node and the prolongation in between. eps 0.
///
/// The same field as wabbitFieldDense bit for bit (coarse values, kept points,
/// details: the same sums in the same order), except for the scale and range:
/// normValue, inputMin and inputMax are taken over the block nodes (and 0 where a
/// pruned tree has holes), not over the dense prolongation, which can overshoot
/// the nodes between them.
/// Work: about wabbitFieldWorkBytes(data) beyond the data itself.
/// @throws InputError as wabbitGrid.
WaveletField wabbitField(const WabbitData& data, int component = 0);

/// Peak bytes wabbitField allocates: 32 per kept point (block nodes), and the
/// block hash.
std::int64_t wabbitFieldWorkBytes(const WabbitData& data);

/// The reference for wabbitField (tests only): the fine-grid volume of
/// wabbitToVolume, transformed whole with order 4 and encodeWithMask keeping
/// every block node. Needs ~27 bytes per fine point.
WaveletField wabbitFieldDense(const WabbitData& data, int component = 0);

/// The AMR tree whose leaves are the blocks' cells, Bs^dim cells of the
/// block's level each (WABBIT level L is wavamr level J - (Lmax - L)).
/// Pruned trees leave holes: no leaf where no block is.
/// @param grid [in] wabbitField(data).grid.
AmrTree wabbitTree(const WabbitData& data, const GridHierarchy& grid);

/// Bytes wabbitTree allocates: 8 per leaf (the tree itself) and a little per block.
std::int64_t wabbitTreeWorkBytes(const WabbitData& data);

/// Node values straight from the blocks' data (finer blocks last), one per
/// node of @p nodes. Used to check nodeValues() of the field against the file.
std::vector<double> wabbitNodeValues(const WabbitData& data, const AmrNodes& nodes, int component = 0);

}  // namespace wavamr
