// `check`'s reader of unstructured grids: legacy .vtk (first byte even) or XML
// .vtu, read by our own strict readers (io/src/vtu_reader.cpp,
// io/src/vtk_legacy_reader.cpp; no VTK since issue 15).
#include "fuzz_util.h"
#include "wavamr/io/vtk_read_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    if (size < 1) return 0;
    const std::string path = fuzz::writeScratch(data[0] & 1 ? "in.vtu" : "in.vtk", data + 1, size - 1);
    fuzz::expectCleanOutcome([&] { readVtkMesh(path); });
    return 0;
}
