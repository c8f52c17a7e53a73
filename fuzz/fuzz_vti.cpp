// VTK XML image data (.vti), read by our own strict reader (io/src/vti_reader.cpp,
// no VTK): inline ascii/base64, appended raw/base64, none/zlib/LZ4/LZMA, UInt32/UInt64 headers.
#include "fuzz_util.h"
#include "wavamr/io/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = wavamr::fuzz::writeScratch("in.vti", data, size);
    wavamr::fuzz::expectCleanOutcome([&] { readVolume(path); });
    return 0;
}
