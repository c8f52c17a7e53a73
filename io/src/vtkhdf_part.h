#pragma once
// Internal: one partition of a VTKHDF UnstructuredGrid, written into an open
// HDF5 file. The serial writer (vtkhdf_writer.cpp) calls it with one
// partition; an MPI rank calls it with its own partition, the counts of all,
// and a collective transfer property list (every rank creates the same
// datasets and writes its hyperslab).

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/mesh.h"
#include "wavamr/io/vtkhdf.h"

namespace wavamr::detail {

/// Where partition @c part sits among all partitions of the file.
struct VtkHdfLayout {
    int part = 0;                      ///< this writer's partition
    std::vector<std::int64_t> nodes;   ///< nodes of every partition
    std::vector<std::int64_t> cells;   ///< cells of every partition
    std::vector<std::int64_t> ids;     ///< connectivity ids of every partition
    bool wideIds = false;              ///< int64 Connectivity/Offsets (the same for all partitions)
    std::string fieldName = "u";       ///< the field's array name (the same for all partitions)

    /// The layout of one partition holding @p mesh.
    static VtkHdfLayout single(const CellMesh& mesh);
};

/// The name the field's dataset gets in PointData: the field's name with '/'
/// replaced, and "level" (taken by the levels) suffixed with "_field".
std::string vtkHdfFieldDatasetName(const std::string& fieldName);

/// Writes the /VTKHDF group with partition @p layout.part from @p mesh.
/// @param file open HDF5 file, @param dxpl transfer property list (H5P_DEFAULT serial),
/// @param path for messages. @throws RuntimeError on any HDF5 failure or a stop.
void writeVtkHdfPartition(hid_t file, const CellMesh& mesh, const VtkHdfLayout& layout,
                          const VtkHdfWriteOptions& options, hid_t dxpl, const std::string& path);

/// Rows written per batch of Offsets and Types.
constexpr std::int64_t kVtkHdfBatch = 1 << 20;

}  // namespace wavamr::detail
