// .raw with the header options: the first 8 bytes choose --dims, --dtype and
// --endian, the rest is the file.
#include "fuzz_util.h"
#include "wavamr/io/volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    if (size < 8) return 0;
    static const char* types[] = {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64", "int64", "", "f16"};
    ReadOptions opt;
    for (int a = 0; a < 3; ++a) {
        // Mostly small sizes, sometimes huge or negative ones.
        const int b = std::int8_t(data[a]);
        // unsigned arithmetic: wraps instead of overflowing (the harness's own UB, found by the first run)
        opt.dims[a] = data[6] & (1 << a) ? int(std::int32_t(std::uint32_t(b) * 0x1000001u)) : b;
    }
    opt.dtype = types[data[3] % 11];
    opt.endian = data[4] & 1 ? "big" : (data[4] & 2 ? "little" : "middle");
    const std::string path = fuzz::writeScratch("in.raw", data + 8, size - 8);
    fuzz::expectCleanOutcome([&] { readVolume(path, opt); });
    fuzz::expectCleanOutcome([&] {
        auto planes = openVolumePlanes(path, opt);
        if (!planes) return;
        const Volume& h = planes->header();
        std::vector<double> plane(std::size_t(h.dims[0]) * std::size_t(h.dims[1]));
        for (int z = 0; z < h.dims[2] && z < 4; ++z) planes->readPlane(z, plane.data());
    });
    return 0;
}
