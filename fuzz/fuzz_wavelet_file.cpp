// *.wlt.h5 (wavamr's wavelet file) and FILE.h5:/dataset volumes, from HDF5 file images.
#include "fuzz_util.h"
#include "fuzz_hdf5.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace wavamr;
    const std::string path = fuzz::writeScratch("in.wlt.h5", data, size);
    fuzz::expectCleanOutcome([&] { waveletFileSizes(path); });
    fuzz::expectCleanOutcome([&] { readWaveletFile(path); });
    fuzz::expectCleanOutcome([&] { readVolume(path + ":/coarse"); });
    return 0;
}
