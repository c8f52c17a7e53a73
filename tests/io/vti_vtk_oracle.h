#pragma once
// The oracle of the .vti tests: VTK's vtkXMLImageDataReader (vti_vtk_oracle.cpp).
#include <string>

#include "wavamr/io/volume.h"

namespace wavamr::test {

/// Reads @p path with VTK's reader, choosing the array as readVolume does
/// (options.array, else the active scalars, else the first one-component
/// point array). Geometry as readVolume gives it (origin shifted by the
/// extent's start). No check for NaN. @pre a valid .vti file.
/// @throws InputError on what VTK reports.
Volume readVtiWithVtk(const std::string& path, const ReadOptions& options = {});

}  // namespace wavamr::test
