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

/// True if @p path is an HDF5 file with WABBIT's `blocks` dataset and its attributes.
bool isWabbitFile(const std::string& path);

/// Reads one file, or several files of the same grid as components of one field.
/// Checks: dataset shapes agree, every block lies inside the domain, no two blocks
/// overlap, spacing matches level and block size, all files share the grid.
/// @throws InputError naming the file, the dataset and the block.
WabbitData readWabbit(const std::vector<std::string>& paths);

/// The field on the uniform fine grid (component @p component): finer blocks as
/// stored, coarser blocks prolongated by the order-4 interpolating subdivision
/// that WABBIT's CDF40 wavelet (and wavamr's order 4) uses; empty space (pruned
/// trees) is 0. Geometry: origin 0, spacing domain / fineCells.
/// @param[out] covered if given, 1 where a block covers the fine point.
Volume wabbitToVolume(const WabbitData& data, int component = 0, std::vector<std::uint8_t>* covered = nullptr);

/// The wavelet field of a WABBIT file (component @p component): the fine-grid
/// volume of wabbitToVolume, transformed with order 4 (WABBIT's CDF40 is the
/// same interpolating wavelet), keeping every block node (and the points their
/// stencils need) whatever its detail. So the field equals the blocks' data at
/// every block node exactly, and the prolongation in between. eps is 0.
/// @throws InputError if the block size cannot be laid on wavamr's grid
///         hierarchy without padding (docs/formats.md).
WaveletField wabbitField(const WabbitData& data, int component = 0);

/// The AMR tree whose leaves are the blocks' cells, Bs^dim cells of the
/// block's level each (WABBIT level L is wavamr level J - (Lmax - L)).
/// Pruned trees leave holes: no leaf where no block is.
/// @param grid [in] wabbitField(data).grid.
AmrTree wabbitTree(const WabbitData& data, const GridHierarchy& grid);

/// Node values straight from the blocks' data (finer blocks last), one per
/// node of @p nodes. Used to check nodeValues() of the field against the file.
std::vector<double> wabbitNodeValues(const WabbitData& data, const AmrNodes& nodes, int component = 0);

}  // namespace wavamr
