// PNG reader (render --compare references, tests).
#include "fuzz_util.h"
#include "wavamr/render/png.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = fuzz::writeScratch("in.png", data, size);
    fuzz::expectCleanOutcome([&] { readPng(path); });
    return 0;
}
