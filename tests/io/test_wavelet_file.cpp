#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "wavamr/error.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {
fs::path tempDir() {
    fs::path d = fs::temp_directory_path() / ("wavamr_io_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}
WaveletField sampleField(std::array<int, 3> n, std::array<bool, 3> periodic, int order) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) v[t++] = std::tanh((i - 0.4 * n[0] + 0.3 * j - 0.2 * k) / 2.0);
    EncodeOptions opt;
    opt.order = order;
    opt.eps = 1e-3;
    opt.periodic = periodic;
    Volume vol;
    vol.dims = n;
    vol.values = v;
    vol.origin = {1.5, -2, 0.25};
    vol.spacing = {0.5, 0.25, 2};
    vol.name = "temperature";
    vol.dtype = "float32";
    return encode(vol, opt);
}
}  // namespace

TEST(WaveletFile, RoundTripIsExact) {
    const fs::path dir = tempDir();
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{33, 20, 17}, std::array<int, 3>{40, 24, 1}}) {
            const WaveletField f = sampleField(n, {true, false, false}, order);
            const std::string path = (dir / "f.wlt.h5").string();
            writeWaveletFile(path, f);
            ASSERT_TRUE(isWaveletFile(path));
            const WaveletField g = readWaveletFile(path);
            EXPECT_EQ(g.coarse, f.coarse);
            EXPECT_EQ(g.index, f.index);
            EXPECT_EQ(g.value, f.value);
            EXPECT_EQ(g.groupOffset, f.groupOffset);
            EXPECT_EQ(g.origin, f.origin);
            EXPECT_EQ(g.spacing, f.spacing);
            EXPECT_EQ(g.name, "temperature");
            EXPECT_EQ(g.sourceType, "float32");
            EXPECT_EQ(g.eps, f.eps);
            EXPECT_EQ(g.normValue, f.normValue);
            EXPECT_EQ(g.grid.paddedDims(), f.grid.paddedDims());
            EXPECT_EQ(g.grid.axis(0).periodic, true);
            EXPECT_EQ(decode(g), decode(f));
        }
    fs::remove_all(dir);
}

TEST(WaveletFile, RejectsMissingTruncatedForeignAndInconsistentFiles) {
    const fs::path dir = tempDir();
    const std::string good = (dir / "good.wlt.h5").string();
    // Version 1 (uint64 keys), whose detail_index the broken copy swaps;
    // version 2's coded payloads: test_wavelet_coding.cpp.
    WaveletFileOptions v1;
    v1.version = 1;
    writeWaveletFile(good, sampleField({33, 17, 9}, {false, false, false}, 4), v1);
    auto expectInputError = [](const std::string& path, const std::string& needle) {
        try {
            readWaveletFile(path);
            ADD_FAILURE() << "no error for " << path;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;  // names the file
            EXPECT_NE(msg.find(needle), std::string::npos) << msg;
        }
    };
    expectInputError((dir / "missing.wlt.h5").string(), "cannot open");
    // Truncated: keep the first half of the bytes.
    {
        std::ifstream in(good, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream out((dir / "trunc.wlt.h5").string(), std::ios::binary);
        out.write(bytes.data(), std::streamsize(bytes.size() / 2));
    }
    expectInputError((dir / "trunc.wlt.h5").string(), "");
    // Not HDF5 at all.
    {
        std::ofstream out((dir / "text.wlt.h5").string());
        out << "hello";
    }
    expectInputError((dir / "text.wlt.h5").string(), "not an HDF5 file");
    EXPECT_FALSE(isWaveletFile((dir / "text.wlt.h5").string()));
    // HDF5, but foreign: written with h5py-free C API through our own util? Use a
    // copy of the good file with the format attribute changed by /usr/bin/python3.
    const std::string foreign = (dir / "foreign.h5").string();
    const std::string broken = (dir / "broken.wlt.h5").string();
    fs::copy_file(good, foreign);
    fs::copy_file(good, broken);
    const std::string py = "/usr/bin/python3 -c \"import h5py;f=h5py.File('" + foreign +
                           "','r+');f.attrs['format']=b'something-else';f.close();g=h5py.File('" + broken +
                           "','r+');d=g['detail_index'][...];d[0],d[1]=d[1],d[0];g['detail_index'][...]=d;g.close()\"";
    ASSERT_EQ(std::system(py.c_str()), 0) << "needs /usr/bin/python3 with h5py";
    expectInputError(foreign, "not a wavamr wavelet file");
    expectInputError(broken, "not sorted");
    fs::remove_all(dir);
}
