#pragma once
/// @file vtk_read_mesh.h
/// Defined in the target wavamr::io_vtk (links VTK).
/// Reads a VTK unstructured grid (XML .vtu or legacy .vtk, recognised by
/// content) into a CellMesh (amr/mesh.h), for `wavamr check` and the tests.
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
/// @throws InputError naming the file when it is missing or unreadable, not a
///         VTK file, a VTK file of another data type (image data, poly data...),
///         holds several cell types, a type CellMesh does not know, or not the
///         required one.
CellMesh readVtkMesh(const std::string& path, const VtkReadOptions& options = {});

}  // namespace wavamr
