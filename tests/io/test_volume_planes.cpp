// The plane readers (openVolumePlanes) against the whole-volume readers: the
// same header and the same samples, bit for bit, for every layout they take;
// null for the layouts that are read whole; the same errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io_test_util.h"
#include "wavamr/io/volume.h"

using namespace wavamr;
using wavamr::test::ScratchDir;

namespace {

void makeVolumes(const ScratchDir& dir, int nx, int ny, int nz) {
    std::string log;
    const int rc = wavamr::test::runCommand("/usr/bin/python3 '" + std::string(WAVAMR_TEST_SOURCE_DIR) + "/tests/io/make_volumes.py' '" +
                                                dir.path().string() + "' " + std::to_string(nx) + " " + std::to_string(ny) + " " +
                                                std::to_string(nz),
                                            &log);
    ASSERT_EQ(rc, 0) << log;
}

void expectSamePlanes(const std::string& path, const ReadOptions& ro = {}) {
    SCOPED_TRACE(path);
    const Volume whole = readVolume(path, ro);
    std::unique_ptr<PlaneSource> planes = openVolumePlanes(path, ro);
    ASSERT_TRUE(planes);
    const Volume& h = planes->header();
    EXPECT_EQ(h.dims, whole.dims);
    EXPECT_EQ(h.dtype, whole.dtype);
    EXPECT_EQ(h.name, whole.name);
    EXPECT_EQ(h.origin, whole.origin);
    EXPECT_EQ(h.spacing, whole.spacing);
    EXPECT_TRUE(h.values.empty());
    const std::int64_t plane = std::int64_t(h.dims[0]) * h.dims[1];
    std::vector<double> buf(static_cast<std::size_t>(plane));
    // Out of order, as the encoder may ask near periodic ends.
    for (int z = h.dims[2] - 1; z >= 0; z -= 2) {
        planes->readPlane(z, buf.data());
        EXPECT_EQ(std::memcmp(buf.data(), whole.values.data() + plane * z, std::size_t(plane) * 8), 0) << "plane " << z;
    }
    for (int z = 0; z < h.dims[2]; ++z) {
        planes->readPlane(z, buf.data());
        EXPECT_EQ(std::memcmp(buf.data(), whole.values.data() + plane * z, std::size_t(plane) * 8), 0) << "plane " << z;
    }
}

}  // namespace

TEST(VolumePlanes, SameSamplesAsTheWholeVolumeReaders) {
    for (const std::array<int, 3> n : {std::array<int, 3>{37, 29, 31}, std::array<int, 3>{65, 33, 1}}) {
        ScratchDir dir("planes");
        makeVolumes(dir, n[0], n[1], n[2]);
        for (const char* f : {"f32.npy", "f64.npy", "u8.npy", "f64big.npy"}) expectSamePlanes(dir.file(f));
        ReadOptions ro;
        ro.dims = n;
        ro.dtype = "float32";
        expectSamePlanes(dir.file("f32.raw"), ro);
        ro.dtype = "float64";
        ro.endian = "big";
        expectSamePlanes(dir.file("f64big.raw"), ro);
        expectSamePlanes(dir.file("vol.h5") + ":/u");
        expectSamePlanes(dir.file("vol.h5") + ":/grp/c");
        // Read whole: no plane reader.
        EXPECT_EQ(openVolumePlanes(dir.file("fortran.npy")), nullptr);
    }
}

TEST(VolumePlanes, BadFilesFailAtOpenAsTheReadersDo) {
    ScratchDir dir("planes");
    makeVolumes(dir, 20, 10, 8);
    // Truncated .npy: cut the last plane short.
    const std::string npy = wavamr::test::readText(dir.file("f32.npy"));
    wavamr::test::writeText(dir.file("short.npy"), npy.substr(0, npy.size() - 7));
    const std::string a = wavamr::test::inputErrorOf([&] { openVolumePlanes(dir.file("short.npy")); });
    const std::string b = wavamr::test::inputErrorOf([&] { readVolume(dir.file("short.npy")); });
    EXPECT_EQ(a, b);
    ReadOptions ro;
    ro.dims = {20, 10, 9};
    ro.dtype = "float32";
    EXPECT_EQ(wavamr::test::inputErrorOf([&] { openVolumePlanes(dir.file("f32.raw"), ro); }),
              wavamr::test::inputErrorOf([&] { readVolume(dir.file("f32.raw"), ro); }));
    EXPECT_EQ(wavamr::test::inputErrorOf([&] { openVolumePlanes(dir.file("vol.h5") + ":/nope"); }),
              wavamr::test::inputErrorOf([&] { readVolume(dir.file("vol.h5") + ":/nope"); }));
    // A NaN is named with its sample index when its plane is read.
    std::vector<double> v = readVolume(dir.file("f64.npy")).values;
    v[20 * 10 * 5 + 13] = std::nan("");
    writeNpy(dir.file("nan.npy"), v, {20, 10, 8}, true);
    auto planes = openVolumePlanes(dir.file("nan.npy"));
    std::vector<double> buf(200);
    planes->readPlane(4, buf.data());
    const std::string e = wavamr::test::inputErrorOf([&] { planes->readPlane(5, buf.data()); });
    EXPECT_EQ(e, wavamr::test::inputErrorOf([&] { readVolume(dir.file("nan.npy")); }));
}
