// .npy: the whole reader and the plane reader (encodeStream's source).
#include "fuzz_util.h"
#include "wavamr/io/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = fuzz::writeScratch("in.npy", data, size);
    fuzz::expectCleanOutcome([&] { readVolume(path); });
    fuzz::expectCleanOutcome([&] {
        auto planes = openVolumePlanes(path);
        if (!planes) return;
        const Volume& h = planes->header();
        std::vector<double> plane(std::size_t(h.dims[0]) * std::size_t(h.dims[1]));
        for (int z = 0; z < h.dims[2] && z < 4; ++z) planes->readPlane(z, plane.data());
    });
    return 0;
}
