// NRRD: the input is an attached .nrrd, or (first byte odd) a detached .nhdr
// whose data file, when the header names "data.raw", is the part after a
// line "--data--".
#include <cstring>

#include "fuzz_util.h"
#include "wavamr/io/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    if (size < 1) return 0;
    const bool detached = data[0] & 1;
    ++data, --size;
    if (!detached) {
        const std::string path = fuzz::writeScratch("in.nrrd", data, size);
        fuzz::expectCleanOutcome([&] { readVolume(path); });
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::string mark = "\n--data--\n";
    const auto at = text.find(mark);
    const std::size_t head = at == std::string::npos ? size : at + 1;
    if (at != std::string::npos)
        fuzz::writeScratch("data.raw", data + at + mark.size(), size - at - mark.size());
    const std::string path = fuzz::writeScratch("in.nhdr", data, head);
    fuzz::expectCleanOutcome([&] { readVolume(path); });
    return 0;
}
