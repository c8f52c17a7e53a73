#pragma once
/// @file vtk_read_mesh.h
/// Defined in the target wavamr::io (no VTK).
/// Reads a VTK unstructured grid (XML .vtu or legacy .vtk, recognised by
/// content) into a CellMesh (amr/mesh.h), for `wavamr check` and the tests,
/// by strict readers of our own (VTK's crashed on mutated files): every
/// count is checked against the file's real length before anything is sized
/// by it. Layouts read and refused: docs/inputs.md, "Meshes read by check".
/// The mesh must hold one cell type among those CellMesh knows (VTK_LINE,
/// VTK_TRIANGLE, VTK_PIXEL, VTK_TETRA, VTK_VOXEL).

#include <string>

#include "wavamr/amr/mesh.h"

namespace wavamr {

/// Options of readVtkMesh().
struct VtkReadOptions {
    /// Cell type every cell must have, or none (any one supported type). Default none.
    bool requireCellType = false;
    CellType required = CellType::Tetra;  ///< used when requireCellType. Default Tetra.
    /// Point array read as the mesh's values; empty: the first one-component
    /// point array other than "level" (values are 0 when there is none). Default empty.
    std::string fieldName;
};

/// Reads @p path. Points become float32, ids 32-bit when they fit. Point and
/// cell arrays named "level" fill nodeLevel and cellLevel (else zeros).
/// @throws InputError naming the file when it is missing, not a regular file or
///         unreadable, not a VTK file, a VTK file of another data type (image
///         data, poly data...), a layout not read (several pieces, string
///         arrays...), truncated or inconsistent (counts past the end, offsets
///         that decrease, ids past the points, wrong compressed sizes), has a
///         coordinate that is not finite in float32, holds several cell
///         types, a type CellMesh does not know, or not the required one.
CellMesh readVtkMesh(const std::string& path, const VtkReadOptions& options = {});

}  // namespace wavamr
