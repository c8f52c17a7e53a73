// .vti written by VTK's own Python writer and read through VTK's reader;
// .nrrd/.nhdr headers written here, read by our own NRRD reader; the real
// headsq CT scan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io_test_util.h"
#include "wavamr/io/volume.h"

using namespace wavamr;
using wavamr::test::inputErrorOf;
using wavamr::test::ScratchDir;

namespace {

// The pattern the Python writer stores: u(i, j, k) = i + 10 j + 100 k - 300
// (as int16 in 'density'), and 0.5 * that in 'half' (float32).
double pattern(int i, int j, int k) { return i + 10 * j + 100 * k - 300; }

// Writes an image with extent [2, 2+nx) x [0, ny) x [0, nz) so that the origin
// shifts by 2 * spacing along x, and extra arrays.
std::string vtiScript(const std::string& path, int nx, int ny, int nz, const std::string& extra = "",
                      const std::string& mode = "SetDataModeToAppended()") {
    return "import vtk, numpy as np\n"
           "from vtk.util import numpy_support as ns\n"
           "nx, ny, nz = " + std::to_string(nx) + ", " + std::to_string(ny) + ", " + std::to_string(nz) + "\n"
           "img = vtk.vtkImageData()\n"
           "img.SetExtent(2, 2 + nx - 1, 0, ny - 1, 0, nz - 1)\n"
           "img.SetOrigin(1.0, -2.0, 3.5)\n"
           "img.SetSpacing(0.5, 0.25, 2.0)\n"
           "k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing='ij')\n"
           "u = (i + 10 * j + 100 * k - 300).astype(np.int16).ravel()\n"
           "a = ns.numpy_to_vtk(u, deep=1); a.SetName('density')\n"
           "b = ns.numpy_to_vtk((0.5 * u).astype(np.float32), deep=1); b.SetName('half')\n"
           "img.GetPointData().AddArray(b)\n"
           "img.GetPointData().AddArray(a)\n"
           "img.GetPointData().SetActiveScalars('density')\n" +
           extra +
           "w = vtk.vtkXMLImageDataWriter()\n"
           "w.SetFileName('" + path + "')\n"
           "w.SetInputData(img)\n"
           "w." + mode + "\n"
           "assert w.Write() == 1\n";
}

}  // namespace

TEST(VtiReader, ValuesGeometryAndType) {
    ScratchDir dir("vti");
    const std::string path = dir.file("a.vti");
    wavamr::test::runPython(dir, vtiScript(path, 6, 5, 4));
    const Volume v = readVolume(path);
    EXPECT_EQ(v.dims, (std::array<int, 3>{6, 5, 4}));
    EXPECT_EQ(v.dtype, "int16");
    EXPECT_EQ(v.name, "density");
    EXPECT_DOUBLE_EQ(v.origin[0], 1.0 + 2 * 0.5);  // the extent starts at 2
    EXPECT_DOUBLE_EQ(v.origin[1], -2.0);
    EXPECT_DOUBLE_EQ(v.origin[2], 3.5);
    EXPECT_EQ(v.spacing, (std::array<double, 3>{0.5, 0.25, 2.0}));
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 6; ++i) ASSERT_EQ(v.at(i, j, k), pattern(i, j, k));
    // A named array instead of the active scalars.
    ReadOptions ro;
    ro.array = "half";
    const Volume h = readVolume(path, ro);
    EXPECT_EQ(h.dtype, "float32");
    EXPECT_EQ(h.name, "half");
    EXPECT_EQ(h.at(5, 4, 3), 0.5 * pattern(5, 4, 3));
}

TEST(VtiReader, AsciiAndCompressedBinaryAndTwoD) {
    ScratchDir dir("vti");
    for (const char* mode : {"SetDataModeToAscii()", "SetDataModeToBinary()"}) {
        const std::string path = dir.file(std::string(mode).substr(13, 5) + ".vti");
        wavamr::test::runPython(dir, vtiScript(path, 7, 3, 1, "", mode));
        const Volume v = readVolume(path);
        EXPECT_EQ(v.dims, (std::array<int, 3>{7, 3, 1})) << mode;
        EXPECT_EQ(v.at(6, 2, 0), pattern(6, 2, 0)) << mode;
    }
}

TEST(VtiReader, FirstOneComponentArrayWhenNoActiveScalars) {
    ScratchDir dir("vti");
    const std::string path = dir.file("b.vti");
    wavamr::test::runPython(dir, vtiScript(path, 3, 3, 3, "img.GetPointData().SetActiveScalars(None)\n"));
    const Volume v = readVolume(path);
    EXPECT_EQ(v.name, "half");  // added first
    EXPECT_EQ(v.at(2, 1, 0), 0.5 * pattern(2, 1, 0));
}

TEST(VtiReader, BadInputNamesTheFile) {
    ScratchDir dir("vti");
    const std::string path = dir.file("c.vti");
    const std::string vectors =
        "vec = ns.numpy_to_vtk(np.zeros((nx * ny * nz, 3), dtype=np.float32), deep=1); vec.SetName('velocity')\n"
        "img.GetPointData().AddArray(vec)\n"
        "nan = (0.5 * u).astype(np.float64); nan[7] = np.nan\n"
        "c = ns.numpy_to_vtk(nan, deep=1); c.SetName('withnan')\n"
        "img.GetPointData().AddArray(c)\n";
    wavamr::test::runPython(dir, vtiScript(path, 4, 4, 4, vectors));
    ReadOptions ro;
    ro.array = "nope";
    std::string msg = inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("'velocity'"), std::string::npos) << msg;  // lists what there is
    ro.array = "velocity";
    msg = inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("3 components"), std::string::npos) << msg;
    ro.array = "withnan";
    msg = inputErrorOf([&] { readVolume(path, ro); });
    EXPECT_NE(msg.find("NaN"), std::string::npos) << msg;
    EXPECT_NE(msg.find("sample 7"), std::string::npos) << msg;

    // Truncated: the appended data cut in half.
    const std::string whole = wavamr::test::readText(path);
    const std::string cut = dir.file("cut.vti");
    wavamr::test::writeText(cut, whole.substr(0, whole.size() / 2));
    msg = inputErrorOf([&] { readVolume(cut); });
    EXPECT_NE(msg.find(cut), std::string::npos) << msg;
    // Not XML at all, missing, and cell data only.
    const std::string junk = dir.file("junk.vti");
    wavamr::test::writeText(junk, "this is not a VTK file\n");
    msg = inputErrorOf([&] { readVolume(junk); });
    EXPECT_NE(msg.find(junk), std::string::npos) << msg;
    msg = inputErrorOf([&] { readVolume(dir.file("none.vti")); });
    EXPECT_NE(msg.find("none.vti"), std::string::npos) << msg;
    const std::string cells = dir.file("cells.vti");
    wavamr::test::runPython(dir, "import vtk\n"
                                 "img = vtk.vtkImageData(); img.SetDimensions(3, 3, 3)\n"
                                 "a = vtk.vtkFloatArray(); a.SetName('c'); a.SetNumberOfTuples(8); a.Fill(1.0)\n"
                                 "img.GetCellData().AddArray(a)\n"
                                 "w = vtk.vtkXMLImageDataWriter(); w.SetFileName('" + cells + "'); w.SetInputData(img)\n"
                                 "assert w.Write() == 1\n");
    msg = inputErrorOf([&] { readVolume(cells); });
    EXPECT_NE(msg.find("point-data"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- NRRD

namespace {

std::vector<unsigned char> int16Bytes(int nx, int ny, int nz, bool big) {
    std::vector<unsigned char> out;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::int16_t v = std::int16_t(pattern(i, j, k));
                unsigned char b[2];
                std::memcpy(b, &v, 2);
                if (big) std::swap(b[0], b[1]);
                out.push_back(b[0]);
                out.push_back(b[1]);
            }
    return out;
}

}  // namespace

TEST(NrrdReader, AttachedHeader) {
    ScratchDir dir("nrrd");
    for (bool big : {false, true}) {
        const std::string path = dir.file(big ? "be.nrrd" : "le.nrrd");
        wavamr::test::writeText(path, std::string("NRRD0004\n# a comment\ntype: short\ndimension: 3\nsizes: 12 4 3\n") +
                                          "spacings: 0.5 0.75 1.25\nendian: " + (big ? "big" : "little") +
                                          "\nencoding: raw\n\n");
        wavamr::test::writeBytes(path, int16Bytes(12, 4, 3, big), /*append=*/true);
        const Volume v = readVolume(path);
        EXPECT_EQ(v.dims, (std::array<int, 3>{12, 4, 3}));
        EXPECT_EQ(v.dtype, "int16");
        EXPECT_EQ(v.spacing, (std::array<double, 3>{0.5, 0.75, 1.25}));
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 12; ++i) ASSERT_EQ(v.at(i, j, k), pattern(i, j, k)) << "big=" << big;
    }
}

TEST(NrrdReader, DetachedHeaderAndFloatsAndOrigin) {
    ScratchDir dir("nrrd");
    std::vector<float> f(24);
    for (int t = 0; t < 24; ++t) f[std::size_t(t)] = 0.25f * float(t) - 2.0f;
    std::vector<unsigned char> bytes(f.size() * 4);
    std::memcpy(bytes.data(), f.data(), bytes.size());
    wavamr::test::writeBytes(dir.file("payload.bin"), bytes);
    const std::string path = dir.file("d.nhdr");
    wavamr::test::writeText(path, "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nspace: left-posterior-superior\n"
                                  "space directions: (2,0,0) (0,3,0) (0,0,4)\nspace origin: (10,20,30)\n"
                                  "endian: little\nencoding: raw\ndata file: payload.bin\n");
    const Volume v = readVolume(path);
    EXPECT_EQ(v.dims, (std::array<int, 3>{4, 3, 2}));
    EXPECT_EQ(v.dtype, "float32");
    EXPECT_EQ(v.spacing, (std::array<double, 3>{2, 3, 4}));
    EXPECT_EQ(v.origin, (std::array<double, 3>{10, 20, 30}));
    for (int t = 0; t < 24; ++t) EXPECT_EQ(v.values[std::size_t(t)], f[std::size_t(t)]);
}

TEST(NrrdReader, BadInputNamesTheFile) {
    ScratchDir dir("nrrd");
    const std::string hdr = "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: raw\n\n";
    const std::string cut = dir.file("cut.nrrd");
    wavamr::test::writeText(cut, hdr);
    std::vector<unsigned char> bytes = int16Bytes(5, 4, 3, false);
    bytes.resize(bytes.size() - 10);
    wavamr::test::writeBytes(cut, bytes, true);
    std::string msg = inputErrorOf([&] { readVolume(cut); });
    EXPECT_NE(msg.find(cut), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;

    const std::string lost = dir.file("lost.nhdr");
    wavamr::test::writeText(lost, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: raw\n"
                                  "data file: nowhere.raw\n");
    msg = inputErrorOf([&] { readVolume(lost); });
    EXPECT_NE(msg.find(lost), std::string::npos) << msg;
    EXPECT_NE(msg.find("nowhere.raw"), std::string::npos) << msg;

    const std::string junk = dir.file("junk.nrrd");
    wavamr::test::writeText(junk, "P5 not a nrrd\n");
    msg = inputErrorOf([&] { readVolume(junk); });
    EXPECT_NE(msg.find("not a NRRD"), std::string::npos) << msg;
    msg = inputErrorOf([&] { readVolume(dir.file("none.nrrd")); });
    EXPECT_NE(msg.find("none.nrrd"), std::string::npos) << msg;

    const std::string nan = dir.file("nan.nrrd");
    wavamr::test::writeText(nan, "NRRD0004\ntype: double\ndimension: 2\nsizes: 10 2\nendian: little\nencoding: raw\n\n");
    std::vector<double> vals(20, 1.0);
    vals[7] = std::nan("");
    std::vector<unsigned char> nb(160);
    std::memcpy(nb.data(), vals.data(), 160);
    wavamr::test::writeBytes(nan, nb, true);
    msg = inputErrorOf([&] { readVolume(nan); });
    EXPECT_NE(msg.find("NaN value at sample 7"), std::string::npos) << msg;

    // Headers VTK's NRRD reader crashed on, or that are not scalar volumes.
    for (const char* sizes : {"dimension: 1\nsizes: 12", "dimension: 2\nsizes: 5 4", "dimension: 3\nsizes: 5 0 3",
                              "dimension: 4\nsizes: 3 5 4 3"}) {
        const std::string odd = dir.file("odd.nrrd");
        wavamr::test::writeText(odd, std::string("NRRD0004\ntype: short\n") + sizes + "\nendian: little\nencoding: raw\n\n");
        wavamr::test::writeBytes(odd, std::vector<unsigned char>(360, 0), true);
        msg = inputErrorOf([&] { readVolume(odd); });
        EXPECT_NE(msg.find(odd), std::string::npos) << sizes << ": " << msg;
    }
}

// vtkNrrdReader (no longer used) took a short x axis as vector components: a
// 3-D header with 5 samples along x gives a 5x4x3 scalar volume, spacing included.
TEST(NrrdReader, ShortXAxisIsNotComponents) {
    ScratchDir dir("nrrd");
    const std::string path = dir.file("short.nrrd");
    wavamr::test::writeText(path, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nspacings: 0.5 2 3\n"
                                  "endian: little\nencoding: raw\n\n");
    wavamr::test::writeBytes(path, int16Bytes(5, 4, 3, false), true);
    const Volume v = readVolume(path);
    EXPECT_EQ(v.dims, (std::array<int, 3>{5, 4, 3}));
    EXPECT_EQ(v.spacing, (std::array<double, 3>{0.5, 2, 3}));
    EXPECT_EQ(v.at(4, 3, 2), pattern(4, 3, 2));
}

// The real CT head: its .nhdr names the 93 original slice files (quarter.1 ...),
// which the shared folder holds joined into one .raw; a header written here
// points at that file instead. The values must be those of the .raw itself.
TEST(NrrdReader, HeadsqThroughADetachedHeader) {
    const std::string shared = wavamr::test::sharedVolumes();
    if (shared.empty()) GTEST_SKIP() << "WAVAMR_SHARED_DATA/volumes is missing: the real headsq file is not checked "
                                        "(NrrdReader.DetachedHeaderAndFloatsAndOrigin covers the same code)";
    const std::string raw = shared + "/headsq_quarter_64x64x93_int16le.raw";
    ScratchDir dir("nrrd");
    const std::string path = dir.file("headsq.nhdr");
    std::string header = wavamr::test::readText(shared + "/headsq_quarter.nhdr");
    const auto at = header.find("data file:");
    ASSERT_NE(at, std::string::npos);
    header = header.substr(0, at) + "data file: " + raw + "\n";
    wavamr::test::writeText(path, header);
    const Volume v = readVolume(path);
    EXPECT_EQ(v.dims, (std::array<int, 3>{64, 64, 93}));
    EXPECT_EQ(v.dtype, "int16");
    EXPECT_EQ(v.spacing, (std::array<double, 3>{3.2, 3.2, 1.5}));
    ReadOptions ro;
    ro.dims = {64, 64, 93};
    ro.dtype = "int16";
    const Volume r = readVolume(raw, ro);
    ASSERT_EQ(r.values.size(), v.values.size());
    EXPECT_TRUE(r.values == v.values);
    // And against numpy.
    wavamr::test::runPython(dir, "import numpy as np\n"
                                 "u = np.fromfile('" + raw + "', dtype='<i2').reshape(93, 64, 64)\n"
                                 "open('" + dir.file("ref.txt") + "', 'w').write('%d %d %d %d' % (u.min(), u.max(), u[50, 32, 20], u.astype(np.int64).sum()))\n");
    std::stringstream ref(wavamr::test::readText(dir.file("ref.txt")));
    double mn, mx, a, sum;
    ref >> mn >> mx >> a >> sum;
    double mySum = 0;
    for (double x : v.values) mySum += x;
    EXPECT_EQ(*std::min_element(v.values.begin(), v.values.end()), mn);
    EXPECT_EQ(*std::max_element(v.values.begin(), v.values.end()), mx);
    EXPECT_EQ(v.at(20, 32, 50), a);
    EXPECT_EQ(mySum, sum);
    // The original header, as shipped, names slice files that are not there.
    const std::string msg = inputErrorOf([&] { readVolume(shared + "/headsq_quarter.nhdr"); });
    EXPECT_NE(msg.find("quarter.1"), std::string::npos) << msg;
}

// Hand-written XML: an empty axis, and too few ASCII values for the extent.
TEST(VtiReader, ZeroSizeAxisAndShortData) {
    ScratchDir dir("vti");
    auto vti = [](const std::string& extent, const std::string& values) {
        return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
               "<ImageData WholeExtent=\"" + extent + "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"" + extent +
               "\">\n<PointData Scalars=\"u\">\n<DataArray type=\"Float32\" Name=\"u\" format=\"ascii\">" + values +
               "</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
    };
    const std::string empty = dir.file("empty.vti"), shortData = dir.file("short.vti"), good = dir.file("good.vti");
    wavamr::test::writeText(empty, vti("0 3 0 -1 0 2", ""));
    wavamr::test::writeText(shortData, vti("0 1 0 1 0 1", "1 2 3"));
    wavamr::test::writeText(good, vti("0 1 0 1 0 1", "1 2 3 4 5 6 7 8"));
    std::string msg = inputErrorOf([&] { readVolume(empty); });
    EXPECT_NE(msg.find("zero-size axis y"), std::string::npos) << msg;
    EXPECT_NE(msg.find(empty), std::string::npos) << msg;
    msg = inputErrorOf([&] { readVolume(shortData); });
    EXPECT_NE(msg.find(shortData), std::string::npos) << msg;
    EXPECT_EQ(readVolume(good).at(1, 1, 1), 8.0);
}
