#pragma once
// Internal: the strict .vti (VTK XML ImageData) reader of our own, without VTK
// (docs/inputs.md, ".vti"). readVti (readers.h) is it; its pieces, shared with
// the .vtu reader, are in vtk_xml.h (Base64Reader is there, for the tests).
#include "vtk_xml.h"
