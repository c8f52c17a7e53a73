// Transfer-function JSON (render --tf).
#include "fuzz_util.h"
#include "wavamr/render/transfer_function.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string json(reinterpret_cast<const char*>(data), size);
    fuzz::expectCleanOutcome([&] { parseTransferFunction(json, "fuzz.json"); });
    const std::string path = fuzz::writeScratch("tf.json", data, size);
    fuzz::expectCleanOutcome([&] { readTransferFunction(path); });
    return 0;
}
