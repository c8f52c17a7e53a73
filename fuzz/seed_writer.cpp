// Writes the seeds that need wavamr's own writers: *.wlt.h5 files (orders 2,
// 4, 6; 1-, 2- and 3-D; periodic and bounded axes) and PNGs of 1 to 4
// channels. Usage: fuzz_seed_writer CORPUS_ROOT (scripts/fuzz runs it).
#include <cmath>
#include <filesystem>
#include <iostream>

#include "wavamr/io/wavelet_file.h"
#include "wavamr/render/png.h"
#include "wavamr/wavelet/threshold.h"

int main(int argc, char** argv) {
    using namespace wavamr;
    if (argc != 2) {
        std::cerr << "usage: fuzz_seed_writer CORPUS_ROOT\n";
        return 2;
    }
    const std::filesystem::path root = argv[1];
    std::filesystem::create_directories(root / "wavelet_file");
    std::filesystem::create_directories(root / "png");
    int n = 0;
    for (int order : {2, 4, 6})
        for (const std::array<int, 3> dims : {std::array<int, 3>{9, 1, 1}, std::array<int, 3>{7, 6, 1}, std::array<int, 3>{5, 6, 7}}) {
            Volume v;
            v.dims = dims;
            v.values.resize(std::size_t(v.count()));
            for (std::size_t i = 0; i < v.values.size(); ++i) v.values[i] = std::sin(0.7 * double(i)) + 0.1 * double(i % 5);
            v.origin = {0.5, -1, 2};
            v.spacing = {0.25, 1, 2};
            EncodeOptions o;
            o.order = order;
            o.eps = order == 4 ? 1e-4 : 1e-2;
            o.periodic = {order == 6, false, order == 2};
            writeWaveletFile((root / "wavelet_file" / ("seed" + std::to_string(n++) + ".wlt.h5")).string(), encode(v, o));
        }
    for (int c = 1; c <= 4; ++c) {
        PixelImage img;
        img.width = 5 + c;
        img.height = 4;
        img.channels = c;
        img.pixels.resize(std::size_t(img.width * img.height * c));
        for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 37);
        writePng((root / "png" / ("seed" + std::to_string(c) + ".png")).string(), img);
    }
    return 0;
}
