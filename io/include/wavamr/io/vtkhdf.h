#pragma once
/// @file vtkhdf.h
/// Writes a CellMesh (amr/mesh.h) as a VTKHDF file: VTK's HDF5 layout,
/// version 1.0, type UnstructuredGrid, read by VTK 9.1's vtkHDFReader (and
/// ParaView 5.10+). The layout (docs/formats.md, "VTKHDF"):
///
///     /VTKHDF                 attributes Version = [1, 0] (int64), Type = "UnstructuredGrid"
///       NumberOfPoints        int64 [parts]   nodes of each partition
///       NumberOfCells         int64 [parts]
///       NumberOfConnectivityIds int64 [parts]
///       Points                float32 [sum nodes, 3]
///       Connectivity          int32 or int64 [sum ids]   ids local to the partition
///       Offsets               same type [sum (cells + 1)] each partition starts at 0
///       Types                 uint8 [sum cells]           VTK cell type ids
///       PointData/<field>     float64 [sum nodes]
///       PointData/level       uint8 [sum nodes]           the node's level
///       CellData/level        uint8 [sum cells]           the leaf's level
///
/// This writer is the serial case: one partition, written from the mesh's own
/// arrays (no copy of points, connectivity or values); Offsets and Types are
/// made in batches. The same partition writer serves one rank of an MPI run
/// (each rank its hyperslab of every dataset).
///
/// Compression: "none" (contiguous datasets), "zlib" (chunked, shuffle +
/// deflate at the given level) or "lz4" (chunked, HDF5's registered LZ4 filter
/// 32004 from the filter plugin: Debian's hdf5-filter-plugin; a reader needs
/// the same plugin). Same input, same bytes: no modification times are stored.

#include <cstdint>
#include <string>

#include "wavamr/amr/mesh.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/parallel.h"

namespace wavamr {

/// True when HDF5 can encode with the LZ4 filter (the plugin is installed).
bool vtkHdfLz4Available();
/// Refuses a compression this HDF5 cannot write (lz4 without the plugin).
/// @throws InputError naming @p path and the remedy.
void checkVtkHdfCompression(const std::string& path, VtkCompression compression);

/// Options of writeVtkHdfMesh().
struct VtkHdfWriteOptions {
    /// Dataset filters (the names of the .vtu's, parseVtkCompression): zlib (shuffle
    /// + deflate), lz4 (shuffle + LZ4) or none (contiguous). Default zlib.
    VtkCompression compression = VtkCompression::Zlib;
    int compressionLevel = 1;             ///< deflate level 1..9 (zlib only). Default 1.
    std::int64_t chunkElements = 1 << 16; ///< chunk length in rows when compressed. Default 65536.
    ProgressCallback progress;            ///< optional progress (0..100); returning true stops the write.
};

/// True for the extension writeVtkHdfMesh() writes: .vtkhdf.
bool isVtkHdfPath(const std::string& path);

/// Writes @p mesh to @p path atomically (temporary file beside it, renamed
/// when complete) as one VTKHDF partition.
/// @throws InputError for a missing folder or an unavailable filter (lz4
///         without the plugin); RuntimeError when HDF5 fails to write (disk
///         full...) or the progress callback stops it. Nothing is left behind then.
void writeVtkHdfMesh(const std::string& path, const CellMesh& mesh, const VtkHdfWriteOptions& options = {});

/// Bytes writeVtkHdfMesh() allocates beside the mesh: the Offsets and Types
/// batches and, when compressed, HDF5's chunk buffers, for a mesh of @p cells
/// cells (@p wideIds: 64-bit ids).
std::int64_t vtkHdfWriteWorkBytes(std::int64_t cells, bool wideIds, const VtkHdfWriteOptions& options = {});

}  // namespace wavamr
