// The compression names shared by the .vtu and .vtkhdf writers (no VTK here:
// wavamr-mpi compiles this file without VTK).
#include "wavamr/error.h"
#include "wavamr/io/vtk_mesh.h"

namespace wavamr {

VtkCompression parseVtkCompression(const std::string& name) {
    if (name == "zlib") return VtkCompression::Zlib;
    if (name == "lz4") return VtkCompression::Lz4;
    if (name == "none") return VtkCompression::None;
    throw InputError("unknown compression '" + name + "' (expected zlib, lz4 or none)");
}

const char* vtkCompressionName(VtkCompression c) {
    switch (c) {
        case VtkCompression::Zlib: return "zlib";
        case VtkCompression::Lz4: return "lz4";
        case VtkCompression::None: return "none";
    }
    return "?";
}

}  // namespace wavamr
