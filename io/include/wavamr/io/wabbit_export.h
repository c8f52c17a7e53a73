#pragma once
/// @file wabbit_export.h
/// AMR files straight from WABBIT blocks: no wavelet field, no AMR tree of
/// cells, no node set. The blocks are the boxes; the values are those the
/// general path (wabbitField, then exportChombo) writes, to round-off
/// (docs/formats.md, "Chombo straight from the blocks"):
///
/// - a block node: the blocks' own value (the finest block that has the node,
///   as wabbitField and the dense lay-out take it); the general path writes the
///   inverse transform there, prediction plus detail, which is that value to
///   round-off;
/// - a point between a block's nodes: the interpolating prediction from the
///   nodes of the block's level, with the stencils and in the order of the
///   inverse transform (neighbours' values across the block's faces);
/// - a cell centre of the finest level: the trilinear mean of its corners.
///
/// Memory: the blocks, their hash, the box lists and one write batch
/// (wabbitChomboWorkBytes): for a file of B blocks of (Bs+1)^3 float64 nodes
/// the peak is about the values read, 8 (Bs+1)^3 B bytes, plus tens of MB.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wavamr/io/chombo_export.h"
#include "wavamr/io/htg.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/io/wabbit.h"

namespace wavamr {

/// Why exportWabbitChombo() cannot write @p data ("" when it can): a pruned
/// tree (holes), blocks not 2:1 graded (a neighbour more than one level
/// coarser: wabbitField adds prolongated stencil points there, which this path
/// does not reproduce), blocks coarser than Chombo's level 0, odd or small
/// block sizes (fewer than 4 cells), or non-cubic cells. The general path
/// (wabbitField, exportChombo) takes those files.
std::string wabbitChomboUnsupported(const WabbitData& data);

/// Bytes exportWabbitChombo() allocates beside @p data: the block hash, the
/// boxes of every level and the write batch (chomboStreamWorkBytes).
/// @throws InputError as exportWabbitChombo().
std::int64_t wabbitChomboWorkBytes(const WabbitData& data, const ChomboExportOptions& options = {});

/// The file exportWabbitChombo() writes, data included, without writing it
/// (tests and small files: the data is held whole).
/// @param figures [out] if not null, levels and boxes.
ChomboFile buildWabbitChombo(const WabbitData& data, const ChomboExportOptions& options = {}, ChomboExportFigures* figures = nullptr,
                             int component = 0);

/// Writes component @p component of @p data as a Chombo file at @p path
/// (atomically): level b is tree level isotropicLevel + b of wabbitGrid(data);
/// its boxes are the blocks of that level (Bs cells a side) and the regions of
/// the level that finer blocks refine (one box per block-sized tile, the
/// parents of WABBIT's tree), sorted by their lower corner (z, y, x). Box
/// efficiency is 1. options.boxes is not used; nodeCentred and progress are.
/// @throws InputError naming @p path when wabbitChomboUnsupported() is not
///         empty; RuntimeError if the progress callback asks to stop.
ChomboExportFigures exportWabbitChombo(const WabbitData& data, const std::string& path, const ChomboExportOptions& options = {},
                                       int component = 0);

/// exportWabbitChombo() split among writers (wavamr-mpi, docs/mpi.md): the
/// file's levels and boxes from the blocks' places alone, the blocks whose
/// values one writer's boxes read (its halo included), and those boxes'
/// values from these blocks only. The values are exportWabbitChombo()'s, the
/// same doubles (the same code sums them in the same order).
class WabbitChomboParts {
public:
    /// @param layout every block of the file, placed (wabbitLayout: values not needed)
    /// @param path the output, named in messages
    /// @param options nodeCentred is used
    /// @throws InputError naming @p path when wabbitChomboUnsupported(layout) is not empty.
    WabbitChomboParts(const WabbitData& layout, const std::string& path, const ChomboExportOptions& options = {});
    ~WabbitChomboParts();
    WabbitChomboParts(const WabbitChomboParts&) = delete;
    WabbitChomboParts& operator=(const WabbitChomboParts&) = delete;

    /// The file's structure: levels, boxes, notes (ChomboLevel::data empty).
    const ChomboFile& file() const;
    /// Levels and boxes as exportWabbitChombo() reports them (bytes 0).
    const ChomboExportFigures& figures() const;
    /// Sets the file's wavamr_norm note: @p norm, the largest |value| of all
    /// blocks' nodes (under MPI the maximum over the ranks' shares). Default 0.
    void setNorm(double norm);
    /// The writer of each box (per level, in the file's order) when block b's
    /// writer is blockWriter[b]: a block's box goes with the block, a refined
    /// tile with the block at its lower corner (its first descendant in
    /// Morton order, so a curve partition keeps a tile with most of its blocks).
    std::vector<std::vector<int>> boxWriters(const std::vector<int>& blockWriter) const;
    /// Per level, per box in the file's order: the block it is (index into
    /// layout.blocks), or -1 for a tile that finer blocks refine.
    const std::vector<std::vector<int>>& boxBlocks() const;
    /// The blocks (ascending layout indices) whose values fill() reads for the
    /// boxes with owner[level][box] == @p writer: found by a dry run of the
    /// fill that reads no values, so exactly the blocks the real one needs.
    /// Costs about as much as filling those boxes.
    std::vector<std::size_t> blocksRead(const std::vector<std::vector<int>>& owner, int writer) const;
    /// Gives the values fill() reads: @p values holds block b's nodes (one
    /// component, WabbitData::values' layout) at slot[b] * nodesPerBlock, slot
    /// -1 for blocks not held. Both must outlive the fills.
    void setValues(const std::vector<double>& values, const std::vector<int>& slot);
    /// Writes the values of boxes [first, end) of @p level to @p out (ChomboFill).
    /// @pre setValues() was called with every block blocksRead() lists for these boxes.
    /// @throws std::logic_error if a block read has no slot (a halo too small).
    void fill(std::size_t level, std::size_t first, std::size_t end, double* out) const;
    /// Bytes this object and its fills hold while @p blocksHeld blocks' values
    /// are given: the layout's copy and block hash, the boxes, the dry run's
    /// flags (one byte a block), the values, a block array per thread.
    std::int64_t workBytes(std::size_t blocksHeld) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// ---- OpenVDB ------------------------------------------------------------------
// Levels mode only (VdbMode::Levels): grid n = J - t holds, as active voxels,
// the nodes of the blocks of tree level t (the corners of that level's leaves,
// as the general path has them) with the blocks' own values (float). A node
// is a block node, so no prediction is involved and any tree without holes
// whose blocks lie on levels >= Chombo's level 0 can be written (2:1 grading
// is not needed).

// The four OpenVDB functions below are defined in the target wavamr::io_vdb
// (io/vdb/wabbit_vdb.cpp, links OpenVDB); the rest of this header in wavamr::io.

/// Why exportWabbitVdb() cannot write @p data ("" when it can): holes (a
/// pruned tree), blocks coarser than isotropicLevel, non-cubic cells.
std::string wabbitVdbUnsupported(const WabbitData& data);

/// Bytes exportWabbitVdb() allocates beside @p data: the block hash, the
/// OpenVDB trees of every level (from the VDB nodes the blocks touch) and a
/// batch of 256 blocks' voxels.
/// @throws InputError as exportWabbitVdb().
std::int64_t wabbitVdbWorkBytes(const WabbitData& data);

/// The grids exportWabbitVdb() writes, listed whole (tests): voxels sorted
/// (z, y, x) and unique, as vdbLevelGrids() lists them.
std::vector<VdbGrid> wabbitVdbLevelGrids(const WabbitData& data, int component = 0);

/// Writes the level grids of component @p component to @p path atomically,
/// each tree built from the blocks directly (writeVdb of VdbGridSource).
/// options.mode must be Levels; blosc and progress are used.
/// @throws InputError naming @p path when wabbitVdbUnsupported() is not empty.
VdbExportFigures exportWabbitVdb(const WabbitData& data, const std::string& path, const VdbExportOptions& options = {}, int component = 0);

// ---- VTK HyperTreeGrid --------------------------------------------------------
// One hyper tree per cell of Chombo's level 0 (isotropicLevel), its vertices
// the cells of every level inside it (the Chombo path's boxes: blocks and
// refined tiles), each with the value at its centre, as the Chombo path
// computes it (to round-off the general path's exportHtg). Written by wavamr's
// own streaming writer of VTK's XML HyperTreeGrid format version 2.0 (raw
// appended data, UInt64 headers): the structure (descriptor bits, vertices per
// depth) is found first, then the values are computed block by block in the
// trees' breadth-first order and written as they come, so only the blocks and
// a batch of block values are held.

/// Why exportWabbitHtg() cannot write @p data ("" when it can): what
/// wabbitChomboUnsupported() refuses, and block sizes that are not powers of
/// two (a block's cells are then not one run of the breadth-first order).
std::string wabbitHtgUnsupported(const WabbitData& data);

/// Bytes exportWabbitHtg() allocates beside @p data: the plan of Chombo's path,
/// the descriptor bits and per-tree counts, and a batch of block values.
/// @throws InputError as exportWabbitHtg().
std::int64_t wabbitHtgWorkBytes(const WabbitData& data);

/// Writes component @p component as a `.htg` file at @p path, atomically.
/// @throws InputError naming @p path when wabbitHtgUnsupported() is not empty;
///         RuntimeError if the file cannot be written or progress asks to stop.
HtgExportFigures exportWabbitHtg(const WabbitData& data, const std::string& path, const HtgExportOptions& options = {}, int component = 0);

}  // namespace wavamr
