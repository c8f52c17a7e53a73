// VTK XML image data (.vti): inline ascii/binary and appended raw/base64 payloads.
#include "fuzz_util.h"
#include "wavamr/io/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = wavamr::fuzz::writeScratch("in.vti", data, size);
    wavamr::fuzz::expectCleanOutcome([&] { readVolume(path); });
    return 0;
}
