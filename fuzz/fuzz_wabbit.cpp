// WABBIT block files, from HDF5 file images: the reader, then the wavelet field
// and tree built from what it accepted.
#include "fuzz_util.h"
#include "fuzz_hdf5.h"
#include "wavamr/io/wabbit.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = fuzz::writeScratch("u_000000000000.h5", data, size);
    fuzz::expectCleanOutcome([&] { wabbitShape(path); });
    fuzz::expectCleanOutcome([&] {
        const WabbitData d = readWabbit({path});
        wabbitToVolume(d);
        wabbitField(d);
    });
    return 0;
}
