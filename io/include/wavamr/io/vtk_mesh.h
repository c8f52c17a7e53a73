#pragma once
/// @file vtk_mesh.h
/// Defined in the target wavamr::io_vtk (links VTK); parseVtkCompression and vtkCompressionName of vtk_mesh.h are in wavamr::io.
/// Writes a CellMesh (amr/mesh.h) as a VTK unstructured grid with VTK's own
/// writers: XML `.vtu` (binary, appended, raw, 64-bit block headers, zlib by
/// default) or legacy `.vtk` (binary). The mesh's arrays are handed to VTK
/// without copying (vtkAOSDataArrayTemplate::SetArray with save=1), so the
/// mesh is held once; the XML writer streams it block by block. The legacy
/// writer cannot: it converts the cells to its own 64-bit layout and
/// byte-swaps them, about 1.5 extra copies of (nodes per cell + 1) * 8 bytes
/// per cell while it writes.
///
/// Legacy files are version 4.2 (32-bit cell arrays, read by every VTK-based
/// tool) unless the ids need 64 bits (then 5.1).
///
/// Arrays written: points (float32); point data: the field under its name
/// (float64) and `level` (uint8, the node's level); cell data: `level` (uint8,
/// the leaf's level). Connectivity is Int32 in the file when the mesh uses
/// 32-bit ids, Int64 otherwise.

#include <string>

#include "wavamr/amr/mesh.h"
#include "wavamr/parallel.h"

namespace wavamr {

/// Block compression of .vtu files.
enum class VtkCompression { Zlib, Lz4, None };
/// "zlib", "lz4" or "none". @throws InputError otherwise.
VtkCompression parseVtkCompression(const std::string& name);
const char* vtkCompressionName(VtkCompression c);

/// Options of writeVtkMesh().
struct VtkWriteOptions {
    VtkCompression compression = VtkCompression::Zlib;  ///< .vtu only. Default zlib.
    /// 1 (fastest) .. 9 (smallest); 0: VTK's default (5). .vtu only. Default 1:
    /// on AMR meshes level 1 files are a few per cent larger and written 3-4x faster.
    int compressionLevel = 1;
    ProgressCallback progress;  ///< optional progress (0..100); cannot interrupt VTK.
};

/// True for the extensions writeVtkMesh() knows: .vtu, .vtk.
bool isVtkMeshPath(const std::string& path);

/// Writes @p mesh to @p path atomically (temporary file beside it, renamed when
/// complete); the format is chosen by the extension (.vtu or .vtk).
/// @throws InputError for another extension or a missing folder;
///         RuntimeError when VTK fails to write (disk full...).
void writeVtkMesh(const std::string& path, const CellMesh& mesh, const VtkWriteOptions& options = {});

}  // namespace wavamr
