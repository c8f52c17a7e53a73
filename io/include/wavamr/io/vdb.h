#pragma once
/// @file vdb.h
/// Defined in the target wavamr::io_vdb (links OpenVDB).
/// OpenVDB output: FloatGrids of active voxels. Format-level writer; the
/// converter decides which voxels (AMR levels, or a resampled grid).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wavamr/parallel.h"

namespace wavamr {

/// One grid: a uniform transform (voxel size, world position of voxel (0,0,0))
/// and its active voxels.
struct VdbGrid {
    std::string name;                        ///< e.g. "u_level_3"
    double voxelSize = 1.0;                  ///< world units; VDB voxels are cubes
    std::array<double, 3> origin{0, 0, 0};   ///< world position of voxel (0,0,0)'s centre
    std::vector<std::array<int, 3>> coords;  ///< active voxels
    std::vector<float> values;               ///< one per voxel
    float background = 0.0f;
    std::vector<std::pair<std::string, std::int64_t>> intMeta;     ///< e.g. MultiResGrid_Level
    std::vector<std::pair<std::string, std::string>> stringMeta;
};

/// Options of writeVdb().
struct VdbOptions {
    bool blosc = true;  ///< Blosc compression (else zip). Default true.
    /// Called with 100 once the grids are written and checked, before the
    /// file takes its name: returning true stops (RuntimeError
    /// "interrupted", no file left). Default none.
    ProgressCallback progress;
};

/// Writes the grids (class fog volume) atomically.
void writeVdb(const std::string& path, const std::vector<VdbGrid>& grids, const VdbOptions& options = {});

/// A grid whose active voxels are produced in parts, never listed whole
/// (writeVdb below): the metadata of VdbGrid and a function of the part.
struct VdbGridSource {
    std::string name;
    double voxelSize = 1.0;
    std::array<double, 3> origin{0, 0, 0};
    float background = 0.0f;
    std::vector<std::pair<std::string, std::int64_t>> intMeta;
    std::vector<std::pair<std::string, std::string>> stringMeta;
    std::int64_t parts = 0;  ///< number of parts
    /// Appends the voxels of part @p part and their values (a voxel that several
    /// parts give must have one value). Called from several threads at once.
    std::function<void(std::int64_t part, std::vector<std::array<int, 3>>& coords, std::vector<float>& values)> voxels;
};

/// Writes the grids atomically, each tree built from its parts: the parts of a
/// batch are computed in parallel and inserted in part order, so the file is
/// the same whatever the thread count, and the same as writeVdb() of the grids
/// listed whole.
/// @return active voxels per grid.
std::vector<std::int64_t> writeVdb(const std::string& path, const std::vector<VdbGridSource>& grids, const VdbOptions& options = {});

/// Bytes of an OpenVDB FloatTree (5-4-3) with @p leaves leaf nodes (8^3
/// voxels), @p lower lower internal nodes (16^3 leaves) and @p upper upper
/// internal nodes (32^3 lower nodes): the nodes' sizes from OpenVDB's own
/// types, the leaves' value buffers and the root's table entries.
std::int64_t vdbTreeBytes(std::int64_t leaves, std::int64_t lower, std::int64_t upper);

/// Peak bytes writeVdb() allocates for @p grids beside them: every grid's
/// OpenVDB tree (built before the file is written), from the nodes their
/// active voxels fall in.
std::int64_t writeVdbWorkBytes(const std::vector<VdbGrid>& grids);

}  // namespace wavamr
