#pragma once
/// @file vtu_piece.h
/// A small writer of VTK XML unstructured grids without VTK: one `.vtu` piece
/// (raw appended binary, UInt64 block headers, no compression) and the `.pvtu`
/// that lists pieces. The MPI converter uses it (a process that links the
/// parallel HDF5 must not load VTK, docs/mpi.md); VTK's XML readers read both.
/// Arrays as in writeVtkMesh: points float32, point data the field (float64)
/// and `level` (uint8), cell data `level` (uint8), connectivity and offsets
/// Int32 (Int64 when the mesh has wide ids).

#include <string>
#include <vector>

#include "wavamr/amr/mesh.h"

namespace wavamr {

/// Writes @p mesh as a .vtu to @p path (not atomic: the caller writes to a
/// temporary name and renames; @p shownAs is the name in messages).
/// @throws RuntimeError when a write fails (the cause named).
void writeVtuPiece(const std::string& path, const CellMesh& mesh, const std::string& shownAs);

/// Writes the .pvtu at @p path listing @p pieces (names as written in the
/// file, relative to its folder) for meshes like @p mesh (its field name and
/// id width; the same for every piece). Not atomic. @throws RuntimeError.
void writePvtu(const std::string& path, const CellMesh& mesh, const std::vector<std::string>& pieces, const std::string& shownAs);

}  // namespace wavamr
