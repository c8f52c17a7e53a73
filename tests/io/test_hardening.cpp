// Issue 15, part A: every reader refuses a bad file before it allocates for it
// or hands it to a library, with an InputError that names the file and the
// problem (and exit 2 through the tool). Each bad file is built here from a
// good one or from scratch; none is shipped.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "io_test_util.h"
#include "test_env.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/vtk_read_mesh.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
using namespace std::string_literals;
using wavamr::test::inputErrorOf;
using wavamr::test::ScratchDir;
using wavamr::test::writeBytes;
using wavamr::test::writeText;

namespace {

/// A .npy: magic, version 1, the dict padded to 64 bytes, then @p dataBytes zero bytes.
void writeNpy(const std::string& path, const std::string& dict, std::size_t dataBytes, bool nulInHeader = false) {
    std::string d = dict;
    const std::size_t total = 10 + d.size() + 1;
    d.append((64 - total % 64) % 64, ' ');
    if (nulInHeader) d[d.size() - 2] = '\0';
    d += '\n';
    std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
    bytes += char(d.size() & 0xff);
    bytes += char(d.size() >> 8);
    bytes += d;
    bytes.append(dataBytes, '\0');
    writeText(path, bytes);
}

/// Expects an InputError whose message names @p path and holds @p problem.
void expectRefused(const std::function<void()>& read, const std::string& path, const std::string& problem) {
    const std::string msg = inputErrorOf(read);
    EXPECT_NE(msg.find(path), std::string::npos) << "the message does not name the file: " << msg;
    EXPECT_NE(msg.find(problem), std::string::npos) << "the message does not say '" << problem << "': " << msg;
}

/// Runs the tool; expects exit 2 and the file named in its output.
void expectExitTwo(const std::string& args, const std::string& named) {
    const std::string bin = wavamr::test::wavamrBinary();
    ASSERT_FALSE(bin.empty()) << "WAVAMR_BINARY is not set (run through ctest): the command-line checks need the tool";
    ASSERT_TRUE(std::filesystem::exists(bin)) << bin << " is missing";
    std::string log;
    EXPECT_EQ(wavamr::test::runCommand("timeout 60 '" + bin + "' " + args, &log), 2) << args << "\n" << log;
    EXPECT_NE(log.find(named), std::string::npos) << log;
}

}  // namespace

// ---------------------------------------------------------------- .npy

TEST(Hardening, NpyShapeIsCheckedBeforeAllocation) {
    ScratchDir dir("hard");
    const std::string p = dir.file("a.npy");
    // 2^32 + 33 along x: read as 33 before (narrowed to 32 bits).
    writeNpy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (4294967329,), }", 132);
    expectRefused([&] { readVolume(p); }, p, "points (at most 2147483647)");
    // (1e5)^3 with 64 data bytes: more samples than any volume may have.
    writeNpy(p, "{'descr': '<f8', 'fortran_order': False, 'shape': (100000, 100000, 100000), }", 64);
    expectRefused([&] { readVolume(p); }, p, "samples (at most 2^40)");
    // 1000^3 declared, 64 bytes there: refused by length, before the 8 GB buffer.
    writeNpy(p, "{'descr': '<f8', 'fortran_order': False, 'shape': (1000, 1000, 1000), }", 64);
    expectRefused([&] { readVolume(p); }, p, "truncated");
    expectRefused([&] { openVolumePlanes(p); }, p, "truncated");
    // A shape entry beyond 64 bits, and a product that overflows 64 bits.
    writeNpy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (18446744073709551617, 1), }", 4);
    expectRefused([&] { readVolume(p); }, p, "bad .npy header");
    writeNpy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (2147483647, 2147483647, 2147483647), }", 4);
    expectRefused([&] { readVolume(p); }, p, "sample count overflows 64 bits");
    // Trailing bytes after the samples.
    writeNpy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", 28);
    expectRefused([&] { readVolume(p); }, p, "size mismatch");
}

TEST(Hardening, NpyHeaderIsParsedStrictly) {
    ScratchDir dir("hard");
    const std::string p = dir.file("b.npy");
    const struct {
        const char* dict;
        const char* problem;
    } cases[] = {
        {"{'descr': '<f4', 'fortran_order': Maybe, 'shape': (2, 3), }", "fortran_order"},
        {"{'descr': '<f4', 'shape': (2, 3), }", "needs 'descr', 'fortran_order' and 'shape'"},
        {"{'descr': '<f4', 'fortran_order': False, 'fortran_order': True, 'shape': (2, 3), }", "repeated key"},
        {"{'descr': '<f2', 'fortran_order': False, 'shape': (2, 3), }", "unsupported .npy dtype"},
        {"{'descr': '|f4', 'fortran_order': False, 'shape': (2, 3), }", "byte order"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }", "bad .npy header"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), 'extra': 1, }", "unexpected or repeated key"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), } trailing", "after the closing"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (), }", "1 to 3 axes"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 0), }", "zero-size axis"},
    };
    for (const auto& c : cases) {
        writeNpy(p, c.dict, 24);
        expectRefused([&] { readVolume(p); }, p, c.problem);
    }
    writeNpy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", 24, /*nulInHeader=*/true);
    expectRefused([&] { readVolume(p); }, p, "NUL byte");
    // The good one still reads, Fortran order included.
    writeNpy(p, "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", 24);
    EXPECT_EQ(readVolume(p).dims, (std::array<int, 3>{3, 2, 1}));
}

// A FIFO named like an input must not block: every reader stats first.
TEST(Hardening, FifosAreRefusedWithoutBlocking) {
    ScratchDir dir("hard");
    for (const char* name : {"f.npy", "f.raw", "f.vti", "f.nrrd", "f.nhdr", "f.wlt.h5", "f.vtu", "f.vtk", "f.png", "f.h5"}) {
        const std::string p = dir.file(name);
        ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
        const std::string ext = std::filesystem::path(p).extension().string();
        std::function<void()> read;
        if (ext == ".vtu" || ext == ".vtk") read = [&] { readVtkMesh(p); };
        else if (std::string(name) == "f.wlt.h5") read = [&] { readWaveletFile(p); };
        else if (ext == ".h5") read = [&] { readVolume(p + ":/u"); };
        else if (ext == ".png") continue;  // render's reader: tests/render
        else if (ext == ".raw") {
            ReadOptions o;
            o.dims = {2, 2, 2};
            o.dtype = "uint8";
            read = [&, o] { readVolume(p, o); };
        } else read = [&] { readVolume(p); };
        expectRefused(read, p, "not a regular file (a FIFO)");
        EXPECT_FALSE(isWaveletFile(p));
        EXPECT_FALSE(isWabbitFile(p));
    }
    expectExitTwo("info '" + dir.file("f.npy") + "'", dir.file("f.npy"));
}

// ---------------------------------------------------------------- .raw

TEST(Hardening, RawDimsAreCheckedAgainstLimits) {
    ScratchDir dir("hard");
    const std::string p = dir.file("r.raw");
    writeBytes(p, std::vector<unsigned char>(64, 0));
    ReadOptions o;
    o.dtype = "float64";
    o.dims = {2147483647, 2147483647, 2147483647};  // the product overflows 64 bits as int64 * int
    expectRefused([&] { readVolume(p, o); }, p, "sample count overflows 64 bits");
    o.dims = {1 << 20, 1 << 20, 1 << 10};
    expectRefused([&] { readVolume(p, o); }, p, "samples (at most 2^40)");
    o.dims = {1 << 10, 1 << 10, 1 << 10};
    expectRefused([&] { readVolume(p, o); }, p, "size mismatch");
    o.dims = {2, 2, 2};
    EXPECT_EQ(readVolume(p, o).values.size(), 8u);
}

// ---------------------------------------------------------------- NRRD

TEST(Hardening, NrrdHeadersAreParsedStrictly) {
    ScratchDir dir("hard");
    const std::string p = dir.file("n.nrrd");
    const std::string good = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n";
    const std::vector<unsigned char> data(48, 1);
    const struct {
        std::string header;
        const char* problem;
    } cases[] = {
        {"NRRD0004\ntype: short\ndimen\0sion: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n\n"s, "NUL byte"},  // VTK looped forever
        {"NRRD0004\ntype: short\ndimension: 1\nsizes: 1099511627776\nendian: little\nencoding: raw\n\n", "points (at most"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 1099511627776 1099511627776 1\nendian: little\nencoding: raw\n\n", "points (at most"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2 7\nendian: little\nencoding: raw\n\n", "as many 'sizes'"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 x\nendian: little\nencoding: raw\n\n", "not an integer"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 -2\nendian: little\nencoding: raw\n\n", "zero-size axis"},
        {good + "encoding: raw\n\n", "appears twice"},
        {good + "encodingx: raw\n\n", "unknown NRRD header field"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: bzip2\n\n", "encoding 'bzip2' is not read"},
        {"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n", "no 'endian'"},
        {"NRRD0004\ntype: quaternion\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n\n", "unsupported NRRD type"},
        {good + "spacings: nan 1e200 1\n\n", "spacing along y"},
        {good + "spacings: 1 1\n\n", "one entry per axis"},
        {good + "space origin: (1e200,0,0)\n\n", "coordinates along x"},
        {"NRRD0004\ntype: short\ndimension: 4\nsizes: 3 4 3 2\nendian: little\nencoding: raw\n\n", "1 to 3 scalar axes"},
        {good, "bad NRRD header line"},
    };
    for (const auto& c : cases) {
        writeText(p, c.header);
        writeBytes(p, data, true);
        expectRefused([&] { readVolume(p); }, p, c.problem);
    }
}

TEST(Hardening, NrrdDataIsCheckedAgainstTheHeader) {
    ScratchDir dir("hard");
    const std::string p = dir.file("e.nrrd");
    // ascii over binary data: read as zeros before.
    writeText(p, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nencoding: ascii\n\n");
    std::vector<unsigned char> bin(48);
    for (std::size_t i = 0; i < bin.size(); ++i) bin[i] = static_cast<unsigned char>(0x80 + i);
    writeBytes(p, bin, true);
    expectRefused([&] { readVolume(p); }, p, "encoding is ascii but the data holds");
    // ascii: too few, too many, and the right count (values checked).
    writeText(p, "NRRD0004\ntype: float\ndimension: 2\nsizes: 3 2\nencoding: ascii\n\n1 2 3\n4 5\n");
    expectRefused([&] { readVolume(p); }, p, "truncated: 5 ascii values");
    writeText(p, "NRRD0004\ntype: float\ndimension: 2\nsizes: 3 2\nencoding: ascii\n\n1 2 3\n4 5 6 7\n");
    expectRefused([&] { readVolume(p); }, p, "more ascii values");
    writeText(p, "NRRD0004\ntype: float\ndimension: 2\nsizes: 3 2\nspacings: 0.5 2\nencoding: ascii\n\n1 2 3\n4 5 6.5\n");
    const Volume v = readVolume(p);
    EXPECT_EQ(v.dims, (std::array<int, 3>{3, 2, 1}));
    EXPECT_EQ(v.values, (std::vector<double>{1, 2, 3, 4, 5, 6.5}));
    EXPECT_EQ(v.spacing[1], 2);
    // 1-D data, which VTK's reader could not read, is read in file order.
    writeText(p, "NRRD0004\ntype: uchar\ndimension: 1\nsizes: 5\nencoding: raw\n\n");
    writeBytes(p, {9, 8, 7, 6, 5}, true);
    EXPECT_EQ(readVolume(p).values, (std::vector<double>{9, 8, 7, 6, 5}));
    // Raw data longer than the header needs.
    writeText(p, "NRRD0004\ntype: uchar\ndimension: 1\nsizes: 4\nencoding: raw\n\n");
    writeBytes(p, {9, 8, 7, 6, 5}, true);
    expectRefused([&] { readVolume(p); }, p, "size mismatch");
}

TEST(Hardening, NrrdDetachedDataFileMustBeARegularFile) {
    ScratchDir dir("hard");
    const std::string p = dir.file("d.nhdr");
    const std::string head = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
    writeText(p, head + "data file: \n");  // an empty data-file line: VTK read the header as data
    expectRefused([&] { readVolume(p); }, p, "empty 'data file' line");
    std::filesystem::create_directories(dir.file("sub"));
    writeText(p, head + "data file: sub\n");
    expectRefused([&] { readVolume(p); }, p, "not a regular file (a folder)");
    writeText(p, head + "data file: /dev/zero\n");
    expectRefused([&] { readVolume(p); }, p, "not a regular file (a device)");
    ASSERT_EQ(::mkfifo(dir.file("pipe").c_str(), 0600), 0);
    writeText(p, head + "data file: pipe\n");
    expectRefused([&] { readVolume(p); }, p, "not a regular file (a FIFO)");
    writeText(p, head + "data file: LIST\nq.1\nq.2\n");
    expectRefused([&] { readVolume(p); }, p, "q.1: cannot open the file (missing)");
    writeText(p, head + "data file: q.%03d 1 2 1\n");
    expectRefused([&] { readVolume(p); }, p, "q.001: cannot open the file (missing)");
    writeText(p, head + "data file: q.%d%d 1 2 1\n");
    expectRefused([&] { readVolume(p); }, p, "exactly one %d");
    // With the data there, line and byte skips are honoured.
    writeText(dir.file("data.bin"), std::string("skip me\nXY") + std::string("\x01\x02\x03\x04\x05\x06\x07\x08", 8));
    writeText(p, head + "line skip: 1\nbyte skip: 2\ndata file: data.bin\n");
    EXPECT_EQ(readVolume(p).values, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
    // Several files, joined in order, each with the skips.
    writeText(dir.file("q.001"), std::string("skip\nXY\x01\x02\x03\x04", 11));
    writeText(dir.file("q.002"), std::string("skip\nXY\x05\x06\x07\x08", 11));
    writeText(p, head + "line skip: 1\nbyte skip: 2\ndata file: q.%03d 1 2 1 2\n");
    EXPECT_EQ(readVolume(p).values, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
    writeText(p, head + "line skip: 1\nbyte skip: 2\ndata file: LIST\nq.001\nq.002\n");
    EXPECT_EQ(readVolume(p).values, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
}

// gzip: the inflated length must be what the header needs, and a header that
// needs more than deflate could pack into the file is refused before inflating.
TEST(Hardening, NrrdGzipLengthIsChecked) {
    ScratchDir dir("hard");
    const std::string p = dir.file("z.nrrd");
    std::vector<unsigned char> raw(4 * 3 * 2 * 2);
    for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<unsigned char>(i * 7);
    std::vector<unsigned char> packed(compressBound(uLong(raw.size())));
    uLongf n = uLongf(packed.size());
    ASSERT_EQ(compress(packed.data(), &n, raw.data(), uLong(raw.size())), Z_OK);
    packed.resize(n);
    const std::string head = "NRRD0004\ntype: ushort\ndimension: 3\nendian: little\nencoding: gzip\n";
    writeText(p, head + "sizes: 4 3 2\n\n");
    writeBytes(p, packed, true);
    const Volume v = readVolume(p);
    ASSERT_EQ(v.values.size(), 24u);
    for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(v.values[i], raw[2 * i] + 256 * raw[2 * i + 1]);
    writeText(p, head + "sizes: 4 3 3\n\n");
    writeBytes(p, packed, true);
    expectRefused([&] { readVolume(p); }, p, "truncated: the gzip");
    writeText(p, head + "sizes: 4 3 1\n\n");
    writeBytes(p, packed, true);
    expectRefused([&] { readVolume(p); }, p, "longer than the header");
    writeText(p, head + "sizes: 1000 1000 1000\n\n");
    writeBytes(p, packed, true);
    expectRefused([&] { readVolume(p); }, p, "cannot hold");
    writeText(p, head + "sizes: 4 3 2\n\n");
    packed[packed.size() / 2] ^= 0xff;
    writeBytes(p, packed, true);
    const std::string msg = inputErrorOf([&] { readVolume(p); });
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
}

// ---------------------------------------------------------------- .vti

namespace {
std::string vtiText(const std::string& extent, const std::string& origin, const std::string& spacing, const std::string& values) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
           "<ImageData WholeExtent=\"" + extent + "\" Origin=\"" + origin + "\" Spacing=\"" + spacing + "\">\n<Piece Extent=\"" +
           extent + "\">\n<PointData Scalars=\"u\">\n<DataArray type=\"Float32\" Name=\"u\" format=\"ascii\">" + values +
           "</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
}
}  // namespace

TEST(Hardening, VtiGeometryAndExtentAreChecked) {
    ScratchDir dir("hard");
    const std::string p = dir.file("v.vti");
    const std::string vals = "1 2 3 4";
    const struct {
        std::string text;
        const char* problem;
    } cases[] = {
        {vtiText("0 2147483647 0 0 0 0", "0 0 0", "1 1 1", vals), "integers within +-2^30"},  // crashed VTK
        {vtiText("-2147483647 2147483647 0 0 0 0", "0 0 0", "1 1 1", vals), "integers within +-2^30"},
        {vtiText("0 3 0 0 0 0", "0 0 0", "nan 1 1", vals), "Spacing holds 'nan'"},  // read as 1 before
        {vtiText("0 3 0 0 0 0", "0 0 0", "1e200 1 1", vals), "spacing along x"},
        {vtiText("0 3 0 0 0 0", "1e200 0 0", "1 1 1", vals), "coordinates along x"},
        {vtiText("0 3 0 0 0 0", "0 0 0", "1 1", vals), "Spacing has 2 values"},
        {vtiText("0 3 0 0 0", "0 0 0", "1 1 1", vals), "WholeExtent has 5 values"},
        {vtiText("3 0 0 0 0 0", "0 0 0", "1 1 1", vals), "zero-size axis x"},
    };
    for (const auto& c : cases) {
        writeText(p, c.text);
        expectRefused([&] { readVolume(p); }, p, c.problem);
    }
    writeText(p, vtiText("0 3 0 0 0 0", "0.5 0 0", "0.25 1 1", vals));
    const Volume v = readVolume(p);
    EXPECT_EQ(v.values, (std::vector<double>{1, 2, 3, 4}));
    EXPECT_EQ(v.origin[0], 0.5);
}

// VTK's own writer, appended raw data, cut short: VTK read a third of the data
// and exited 0 before.
TEST(Hardening, VtiTruncatedAppendedDataIsRefused) {
    ScratchDir dir("hard");
    const std::string plain = dir.file("app_None.vti"), packed = dir.file("app_ZLib.vti");
    wavamr::test::runPython(dir, "import vtk, numpy as np\nfrom vtk.util import numpy_support\n"
                                 "img = vtk.vtkImageData(); img.SetDimensions(20, 18, 16)\n"
                                 "a = numpy_support.numpy_to_vtk(np.sin(0.37 * np.arange(20*18*16)), deep=True); a.SetName('u')\n"
                                 "img.GetPointData().SetScalars(a)\n"
                                 "for c, p in (('None', '" + plain + "'), ('ZLib', '" + packed + "')):\n"
                                 "    w = vtk.vtkXMLImageDataWriter(); w.SetFileName(p); w.SetInputData(img)\n"
                                 "    w.SetDataModeToAppended(); w.EncodeAppendedDataOff()\n"
                                 "    getattr(w, 'SetCompressorTypeTo' + c)()\n"
                                 "    assert w.Write() == 1\n");
    for (const std::string& p : {plain, packed}) {
        const Volume v = readVolume(p);
        ASSERT_EQ(v.values.size(), 20u * 18 * 16);
        EXPECT_DOUBLE_EQ(v.values[100], std::sin(0.37 * 100));
        const auto size = std::filesystem::file_size(p);
        std::filesystem::resize_file(p, size - size / 3);
        expectRefused([&] { readVolume(p); }, p, "truncated");
    }
}

// ---------------------------------------------------------------- legacy .vtk / .vtu

TEST(Hardening, MeshCountsAreCheckedBeforeAnythingIsSized) {
    ScratchDir dir("hard");
    const std::string vtk = dir.file("m.vtk");
    const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    const struct {
        std::string body;
        const char* problem;
    } cases[] = {
        {"POINTS -1 float\n", "not a non-negative integer"},  // crashed VTK
        {"POINTS 1000000000 float\n0 0 0\n", "more values than the file"},
        {"POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS 1 -4\n3 0 1 2\n", "not a non-negative integer"},
        {"POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 99999999999\n5\n", "more values than the file"},
        {"POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS x 4\n", "not a non-negative integer"},
        // Found by fuzz_vtk_mesh: a cell record longer than the list (VTK read past it).
        {"POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS 1 4\n1000 0 1 2\nCELL_TYPES 1\n5\n", "past the list"},
        {"POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS 1 5\n3 0 1 2\nCELL_TYPES 1\n5\n", "fill 4 values, not 5"},
    };
    for (const auto& c : cases) {
        writeText(vtk, head + c.body);
        expectRefused([&] { readVtkMesh(vtk); }, vtk, c.problem);
    }
    // Found by fuzz_vtk_mesh: cell types but no CELLS section (no cell array:
    // a null dereference in our reader before).
    writeText(vtk, "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n"
                   "CELL_TYPES 2\n10\n10\n\nPOINT_DATA 3\n");
    expectRefused([&] { readVtkMesh(vtk); }, vtk, "CELL_TYPES 2 without a CELLS section");
    // Found by fuzz_vtk_mesh: a version VTK cannot parse makes it read 5.0
    // OFFSETS as pre-5.0 cell records (it crashed).
    writeText(vtk, "# vtk DataFile Version 5.)\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n"
                   "CELLS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 2\nCELL_TYPES 1\n5\n");
    expectRefused([&] { readVtkMesh(vtk); }, vtk, "Version N.M");
    // A good triangle still reads.
    writeText(vtk, head + "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n");
    EXPECT_EQ(readVtkMesh(vtk).points.size(), 9u);

    const std::string vtu = dir.file("m.vtu");
    auto vtuText = [](const std::string& points, const std::string& cells) {
        return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
               "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" + points + "\" NumberOfCells=\"" + cells + "\">\n"
               "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray></Points>\n"
               "<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
               "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray>\n"
               "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5</DataArray></Cells>\n"
               "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    };
    writeText(vtu, vtuText("3", "-1"));  // crashed VTK
    expectRefused([&] { readVtkMesh(vtu); }, vtu, "NumberOfCells=\"-1\"");
    writeText(vtu, vtuText("99999999999999", "1"));
    expectRefused([&] { readVtkMesh(vtu); }, vtu, "NumberOfPoints=\"99999999999999\"");
    writeText(vtu, vtuText("3", "1"));
    EXPECT_EQ(readVtkMesh(vtu).points.size(), 9u);
    writeText(vtk, head + "POINTS -1 float\n");
    expectExitTwo("check '" + vtk + "'", vtk);
}

// ---------------------------------------------------------------- HDF5: *.wlt.h5, WABBIT, datasets

namespace {
/// A small good *.wlt.h5.
std::string goodWaveletFile(const ScratchDir& dir, const std::string& name) {
    Volume vol;
    vol.dims = {9, 7, 5};
    vol.values.resize(9 * 7 * 5);
    for (std::size_t i = 0; i < vol.values.size(); ++i) vol.values[i] = std::sin(0.3 * double(i));
    EncodeOptions opt;
    opt.order = 4;
    opt.eps = 1e-3;
    const std::string p = dir.file(name);
    WaveletFileOptions v1;  // the datasets of version 1 (version 2's coded stream has its own tests)
    v1.version = 1;
    writeWaveletFile(p, encode(vol, opt), v1);
    return p;
}
}  // namespace

TEST(Hardening, WaveletFileExtentsAreCheckedBeforeReading) {
    ScratchDir dir("hard");
    const struct {
        const char* edit;
        const char* problem;
    } cases[] = {
        // 2^40 declared, nothing stored: refused before the 8 TB buffer.
        {"del f['detail_index']; f.create_dataset('detail_index', shape=(2**40,), dtype='u8')", "dataset 'detail_index'"},
        {"del f['detail_value']; f.create_dataset('detail_value', shape=(2**40,), dtype='f8')", "dataset 'detail_value' has shape"},
        {"del f['coarse']; f.create_dataset('coarse', shape=(2**20, 2**20), dtype='f8')", "dataset 'coarse' has shape"},
        {"n = f['detail_value'].shape[0]; del f['detail_value']; f.create_dataset('detail_value', shape=(n,), dtype='f8')",
         "stores 0 bytes"},
        {"f.attrs['spacing'] = np.array([1e200, 1, 1])", "spacing along x"},
        {"f.attrs['origin'] = np.array([0, -1e200, 0])", "coordinates along y"},
        {"f.attrs['eps'] = np.nan", "non-finite eps"},
        {"f.attrs['field_name'] = np.array([b'a', b'b'])", "not a single string"},
    };
    // One Python run edits every copy (h5py), then each is read.
    std::string script = "import h5py, numpy as np\n";
    std::vector<std::string> paths;
    for (const auto& c : cases) {
        paths.push_back(goodWaveletFile(dir, "w" + std::to_string(paths.size()) + ".wlt.h5"));
        ASSERT_NO_THROW(readWaveletFile(paths.back()));
        script += "f = h5py.File('" + paths.back() + "', 'r+')\n" + c.edit + "\nf.close()\n";
    }
    wavamr::test::runPython(dir, script);
    for (std::size_t k = 0; k < paths.size(); ++k) expectRefused([&] { readWaveletFile(paths[k]); }, paths[k], cases[k].problem);
}

TEST(Hardening, Hdf5DatasetVolumesAreChecked) {
    ScratchDir dir("hard");
    const std::string p = dir.file("d.h5");
    wavamr::test::runPython(dir, "import h5py, numpy as np\nf = h5py.File('" + p + "', 'w')\n"
                                 "f.create_dataset('huge', shape=(2**20, 2**20), dtype='f8')\n"
                                 "g = f.create_dataset('far', data=np.zeros((3, 4))); g.attrs['spacing'] = 1e200\n"
                                 "g = f.create_dataset('nan', data=np.zeros((3, 4))); g.attrs['origin'] = [np.nan, 0]\n"
                                 "f.create_dataset('ok', data=np.arange(12.0).reshape(3, 4))\nf.close()\n");
    expectRefused([&] { readVolume(p + ":/huge"); }, p, "stores 0 bytes");
    expectRefused([&] { openVolumePlanes(p + ":/huge"); }, p, "stores 0 bytes");
    expectRefused([&] { readVolume(p + ":/far"); }, p, "spacing along x");
    expectRefused([&] { readVolume(p + ":/nan"); }, p, "not finite");
    EXPECT_EQ(readVolume(p + ":/ok").values.size(), 12u);
}

TEST(Hardening, WabbitExtentsAreCheckedBeforeReading) {
    ScratchDir dir("hard");
    const std::string src = wavamr::test::sourceDir();
    const struct {
        const char* edit;
        const char* problem;
    } cases[] = {
        {"del f['coords_origin']; f.create_dataset('coords_origin', shape=(2**40, 2), dtype='f8')", "dataset 'coords_origin' has shape"},
        {"a = dict(f['blocks'].attrs); del f['blocks']; b = f.create_dataset('blocks', shape=(2**30, 13, 13), dtype='f8')\n"
         "for k, v in a.items(): b.attrs[k] = v",
         "dataset 'blocks' declares"},
        {"del f['level']; f.create_dataset('level', shape=(2**40,), dtype='i4')", "dataset 'level' has"},
        {"f['coords_spacing'][0, 0] = 1e-300", "cells per block"},
        {"f['coords_origin'][1, 1] = np.nan", "non-finite"},
        {"f['blocks'].attrs['max_level'] = 40", "attribute 'max_level'"},
        {"f['blocks'].attrs['domain-size'] = [1e300, 1]", "attribute 'domain-size'"},
    };
    const std::string good = dir.file("good_000000000000.h5");
    std::string log;
    ASSERT_EQ(wavamr::test::runCommand("/usr/bin/python3 " + src + "/tests/io/make_wabbit.py " + good + " 2 new 2 full", &log), 0) << log;
    ASSERT_NO_THROW(readWabbit({good}));
    std::string script = "import h5py, numpy as np, shutil\n";
    std::vector<std::string> paths;
    for (const auto& c : cases) {
        paths.push_back(dir.file("u" + std::to_string(paths.size()) + "_000000000000.h5"));
        script += "shutil.copy('" + good + "', '" + paths.back() + "')\nf = h5py.File('" + paths.back() + "', 'r+')\n" + c.edit + "\nf.close()\n";
    }
    wavamr::test::runPython(dir, script);
    for (std::size_t k = 0; k < paths.size(); ++k) expectRefused([&] { readWabbit({paths[k]}); }, paths[k], cases[k].problem);
}

// ---------------------------------------------------------------- the tool

TEST(Hardening, TheToolExitsTwoNamingTheFile) {
    ScratchDir dir("hard");
    const std::string npy = dir.file("big.npy");
    writeNpy(npy, "{'descr': '<f8', 'fortran_order': False, 'shape': (100000, 100000, 100000), }", 64);
    expectExitTwo("info '" + npy + "'", npy);
    expectExitTwo("encode '" + npy + "' -o '" + dir.file("o.wlt.h5") + "'", npy);
    EXPECT_FALSE(std::filesystem::exists(dir.file("o.wlt.h5")));
    const std::string nrrd = dir.file("nul.nrrd");
    writeText(nrrd, "NRRD0004\ntype: short\ndimen\0sion: 3\n\n"s);
    expectExitTwo("info '" + nrrd + "'", nrrd);
}
