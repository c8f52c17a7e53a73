#pragma once
/// @file chombo.h
/// Chombo's HDF5 AMR layout ("VanillaAMRFileType"), as VisIt, yt and ChomboVis
/// read it. Format-level writer: levels of boxes with their data; building the
/// boxes from an AMR tree is amr's and the converter's job.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wavamr/amr/cluster.h"

namespace wavamr {

/// One refinement level.
struct ChomboLevel {
    double dx = 1.0;            ///< cell width (the same on every axis: Chombo's cells are cubes)
    IndexBox probDomain;             ///< the level's whole domain, inclusive cell indices
    std::vector<IndexBox> boxes;     ///< boxes of this level (cell indices of this level)
    /// Per box, all components one after another, each in Fortran order (i
    /// fastest), over the box's cells (cell-centred) or nodes (node-centred:
    /// hi+1 along each used axis).
    std::vector<double> data;
};

/// A whole file.
struct ChomboFile {
    int spaceDim = 3;                     ///< 2 or 3
    std::vector<std::string> components;  ///< names, e.g. {"u"}
    double time = 0.0;
    int iteration = 0;
    int refRatio = 2;
    bool nodeCentred = false;             ///< data_centering = 7 (NodeAMRIO) instead of cells
    std::array<bool, 3> periodic{false, false, false};
    std::vector<ChomboLevel> levels;
    /// Extra root attributes (provenance: e.g. "wavamr_padded_dims"), fixed strings.
    std::vector<std::pair<std::string, std::string>> notes;
};

/// Values a box holds per component: cells, or nodes when node-centred.
std::int64_t chomboBoxValues(const IndexBox& b, int spaceDim, bool nodeCentred);

/// Writes @p file atomically. @throws InputError if it is inconsistent (data
/// sizes, boxes outside the level's domain, a level not nested in the one
/// below when @p checkNesting).
void writeChombo(const std::string& path, const ChomboFile& file, bool checkNesting = true);

/// Writes the values of boxes [first, end) of level @p level to @p out, box
/// after box in the file's order (ChomboLevel::data's layout).
using ChomboFill = std::function<void(std::size_t level, std::size_t first, std::size_t end, double* out)>;

/// writeChombo() with each level's values made by @p fill (ChomboLevel::data
/// left empty) and written in batches of about @p batchValues: the data of a
/// level is never held whole. Batches end on the dataset's chunk boundaries,
/// so the file is byte-identical to writeChombo() of the same values.
/// @throws as writeChombo(); whatever @p fill throws (no file is left).
void writeChombo(const std::string& path, const ChomboFile& file, const ChomboFill& fill, bool checkNesting = true,
                 std::int64_t batchValues = std::int64_t(1) << 22);

/// One writer's part of a Chombo file written by several (MPI ranks through
/// the parallel HDF5, wavamr-mpi, docs/mpi.md): who writes which box, and the
/// transfer property list of the collective writes.
struct ChomboShare {
    int writer = 0;                        ///< this writer's number (the MPI rank)
    int writers = 1;                       ///< how many write (every one calls writeChomboShared)
    /// Per level, per box in the file's order: the writer of its values
    /// (also stored as the level's Processors dataset).
    std::vector<std::vector<int>> owner;
    std::int64_t dxpl = 0;                  ///< hid_t of the collective data transfer list (H5FD_MPIO_COLLECTIVE)
};

/// Writes @p file into @p root, an HDF5 file open by every writer of
/// @p share (MPI-IO driver): every writer calls it with the same @p file
/// (data empty) and @p share and creates the same groups, attributes and
/// datasets; writer w fills and writes only the boxes it owns, at their
/// offsets, with collective transfers (every writer makes the same number of
/// write calls, known from @p share without communication). The datasets are
/// contiguous (parallel HDF5 writes no filtered data independently), so the
/// file holds the same boxes and values as writeChombo() but not its bytes.
/// @p fill is called on runs of consecutive boxes that this writer owns.
/// @throws InputError as writeChombo(); RuntimeError if HDF5 fails.
void writeChomboShared(std::int64_t root, const std::string& path, const ChomboFile& file, const ChomboFill& fill, const ChomboShare& share,
                       bool checkNesting = true, std::int64_t batchValues = std::int64_t(1) << 22);

/// Bytes writeChombo(path, file, fill, ..., batchValues) holds beside @p file:
/// the batch and its carry (no more than the largest level's values,
/// @p largestLevelValues, and a box), and HDF5's chunk cache and compression buffers.
std::int64_t chomboStreamWorkBytes(std::int64_t batchValues = std::int64_t(1) << 22, std::int64_t largestLevelValues = std::int64_t(1) << 40);

}  // namespace wavamr
