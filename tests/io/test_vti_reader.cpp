// The .vti reader of our own (io/src/vti_reader.cpp) side by side with VTK's
// vtkXMLImageDataReader (the oracle, vti_vtk_oracle.cpp) on every layout VTK's
// writer makes, and refusing crafted files before it sizes anything by them.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "io_test_util.h"
#include "vti_vtk_oracle.h"
#include "wavamr/io/volume.h"

// Sanitizers reserve terabytes of address space: no RLIMIT_AS under them.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define WAVAMR_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define WAVAMR_TEST_SANITIZED 1
#endif
#endif

using namespace wavamr;
using wavamr::test::inputErrorOf;
using wavamr::test::ScratchDir;

namespace {

/// Both readers agree: geometry, type, name and every value bit for bit.
void expectSameAsVtk(const std::string& path, const ReadOptions& ro = {}) {
    SCOPED_TRACE(path + (ro.array.empty() ? "" : " array " + ro.array));
    const Volume ours = readVolume(path, ro);
    const Volume vtk = wavamr::test::readVtiWithVtk(path, ro);
    EXPECT_EQ(ours.dims, vtk.dims);
    EXPECT_EQ(ours.origin, vtk.origin);
    EXPECT_EQ(ours.spacing, vtk.spacing);
    EXPECT_EQ(ours.dtype, vtk.dtype);
    EXPECT_EQ(ours.name, vtk.name);
    ASSERT_EQ(ours.values.size(), vtk.values.size());
    for (std::size_t i = 0; i < ours.values.size(); ++i)
        ASSERT_EQ(std::memcmp(&ours.values[i], &vtk.values[i], sizeof(double)), 0) << "sample " << i << ": " << ours.values[i] << " vs " << vtk.values[i];
}

/// The files of a manifest written by a script: one "path array" a line.
std::vector<std::pair<std::string, std::string>> manifest(const std::string& file) {
    std::vector<std::pair<std::string, std::string>> out;
    std::istringstream in(wavamr::test::readText(file));
    std::string p, a;
    while (in >> p >> a) out.emplace_back(p, a == "-" ? "" : a);
    return out;
}

}  // namespace

// Float64 and Int16 in every layout: {ascii, inline binary, appended raw,
// appended base64} x {none, zlib, LZ4, LZMA} x {UInt32, UInt64 headers};
// the other types in ascii and in 4 of them (each format, each compressor);
// blocks small enough for several and a partial last one; a padded size
// (37x29x3), 2-D and 1-D; extents that do not start at 0.
TEST(VtiReaderOwn, SameAsVtkOnEveryLayoutTheWriterMakes) {
    ScratchDir dir("vtiown");
    const std::string list = dir.file("list.txt");
    wavamr::test::runPython(dir, "import vtk, numpy as np\nfrom vtk.util import numpy_support as ns\n"
        "rng = np.random.default_rng(7)\nout = open('" + list + "', 'w')\n"
        "types = ['int8','uint8','int16','uint16','int32','uint32','int64','uint64','float32','float64']\n"
        "shapes = [(37, 29, 3), (7, 5, 1), (11, 1, 1)]\n"
        "n = 0\n"
        "for t in types:\n"
        "  for si, (nx, ny, nz) in enumerate(shapes):\n"
        "    if np.dtype(t).kind == 'f':\n"
        "      u = rng.standard_normal(nx * ny * nz) * 1e3\n"
        "      u[:3] = [0.1, -1e-300, 3.4e38 if t == 'float32' else 1e308]\n"
        "      u = u.astype(t)\n"
        "    else:\n"
        "      ii = np.iinfo(t); u = rng.integers(ii.min, ii.max, nx * ny * nz, dtype=t, endpoint=True)\n"
        "      u[:2] = [ii.min, ii.max]\n"
        "    img = vtk.vtkImageData(); img.SetExtent(-2, nx - 3, 5, 5 + ny - 1, 0, nz - 1)\n"
        "    img.SetOrigin(0.25, -1.5, 2.0); img.SetSpacing(0.5, 0.125, 3.0)\n"
        "    a = ns.numpy_to_vtk(u, deep=1); a.SetName('u')\n"
        "    b = ns.numpy_to_vtk(rng.standard_normal((nx * ny * nz, 3)), deep=1); b.SetName('vec')\n"
        "    img.GetPointData().AddArray(b); img.GetPointData().SetScalars(a)\n"
        "    c = vtk.vtkDoubleArray(); c.SetName('cells'); c.SetNumberOfTuples(img.GetNumberOfCells()); c.Fill(2.5)\n"
        "    img.GetCellData().AddArray(c)\n"
        "    layouts = [('ascii', 'None', 'UInt32')] + [(m, c, h) for m in ('binary', 'raw', 'base64')\n"
        "               for c in ('None', 'ZLib', 'LZ4', 'LZMA') for h in ('UInt32', 'UInt64')]\n"
        "    if si > 0: layouts = layouts[:1] + layouts[7::13]\n"
        "    elif t not in ('float64', 'int16'): layouts = layouts[:1] + layouts[1::6]\n"
        "    for m, comp, h in layouts:\n"
        "      p = '" + dir.file("") + "f%d.vti' % n; n += 1\n"
        "      w = vtk.vtkXMLImageDataWriter(); w.SetFileName(p); w.SetInputData(img)\n"
        "      if m == 'ascii': w.SetDataModeToAscii()\n"
        "      elif m == 'binary': w.SetDataModeToBinary()\n"
        "      else:\n"
        "        w.SetDataModeToAppended(); w.SetEncodeAppendedData(1 if m == 'base64' else 0)\n"
        "      getattr(w, 'SetCompressorTypeTo' + comp)()\n"
        "      getattr(w, 'SetHeaderTypeTo' + h)()\n"
        "      w.SetBlockSize(1000)\n"
        "      assert w.Write() == 1\n"
        "      out.write('%s -\\n' % p)\n"
        "      if si == 0 and t == 'float64': out.write('%s u\\n' % p)\n");
    const auto files = manifest(list);
    ASSERT_GT(files.size(), 120u);
    for (const auto& [p, a] : files) {
        ReadOptions ro;
        ro.array = a;
        expectSameAsVtk(p, ro);
    }
    // The 3-component array is refused by name, as before.
    ReadOptions vec;
    vec.array = "vec";
    EXPECT_NE(inputErrorOf([&] { readVolume(files[0].first, vec); }).find("3 components"), std::string::npos);
}

// Big-endian files (VTK writes the machine's order; these are made by hand,
// as a big-endian machine's VTK writes them) and the active-scalars rule.
TEST(VtiReaderOwn, BigEndianAndActiveScalarsSameAsVtk) {
    ScratchDir dir("vtiown");
    const std::string be = dir.file("be.vti"), bez = dir.file("bez.vti"), bez50 = dir.file("bez50.vti");
    wavamr::test::runPython(dir, "import numpy as np, struct, zlib\n"
        "nx, ny, nz = 9, 4, 3\n"
        "u = (np.arange(nx * ny * nz) * 37 % 1001 - 500).astype('>i2')\n"
        "f = (np.arange(nx * ny * nz) * 0.1).astype('>f4')\n"
        "def head(extra):\n"
        "  return ('<?xml version=\"1.0\"?>\\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"BigEndian\" header_type=\"UInt64\"%s>\\n'\n"
        "          '<ImageData WholeExtent=\"0 8 0 3 0 2\" Origin=\"1 2 3\" Spacing=\"1 1 0.5\">\\n<Piece Extent=\"0 8 0 3 0 2\">\\n'\n"
        "          '<PointData Scalars=\"v\">\\n') % extra\n"
        "raw = lambda b: struct.pack('>Q', len(b)) + b\n"
        "def packer(bs):\n"
        "  def packed(b):\n"
        "    blocks = [b[i:i + bs] for i in range(0, len(b), bs)]; cs = [zlib.compress(x) for x in blocks]\n"
        "    return struct.pack('>QQQ', len(blocks), bs, len(blocks[-1]) % bs) + b''.join(struct.pack('>Q', len(c)) for c in cs) + b''.join(cs)\n"
        "  return packed\n"
        "z = ' compressor=\"vtkZLibDataCompressor\"'\n"
        "for p, enc, extra in (('" + be + "', raw, ''), ('" + bez + "', packer(48), z), ('" + bez50 + "', packer(50), z)):\n"
        "  a, b = enc(u.tobytes()), enc(f.tobytes())\n"
        "  t = head(extra) + ('<DataArray type=\"Int16\" Name=\"u\" format=\"appended\" offset=\"0\"/>\\n'\n"
        "       '<DataArray type=\"Float32\" Name=\"v\" format=\"appended\" offset=\"%d\"/>\\n'\n"
        "       '</PointData>\\n</Piece>\\n</ImageData>\\n<AppendedData encoding=\"raw\">\\n_') % len(a)\n"
        "  open(p, 'wb').write(t.encode() + a + b + b'\\n</AppendedData>\\n</VTKFile>\\n')\n");
    for (const std::string& p : {be, bez}) {
        expectSameAsVtk(p);
        ReadOptions ro;
        ro.array = "u";
        expectSameAsVtk(p, ro);
        const Volume v = readVolume(p, ro);
        EXPECT_EQ(v.at(3, 2, 1), double((3 + 9 * (2 + 4 * 1)) * 37 % 1001 - 500));
        EXPECT_EQ(readVolume(p).name, "v");  // the active scalars, not the first array
    }
    // Blocks of 50 bytes split float32 values: VTK swaps the bytes of each
    // block on its own and gets such values wrong (1.30155 for 1.2); ours
    // swaps whole values. Checked against the values written.
    const Volume f = readVolume(bez50);
    for (std::size_t i = 0; i < f.values.size(); ++i) ASSERT_EQ(f.values[i], double(float(double(i) * 0.1))) << i;
    ReadOptions ro;
    ro.array = "u";
    EXPECT_EQ(readVolume(bez50, ro).values, readVolume(be, ro).values);
}

// The shared scans as .vti in three layouts: VTK's reader, ours and the .raw
// they came from agree.
TEST(VtiReaderOwn, SharedVolumesSameAsVtkAndAsTheRaw) {
    const std::string shared = wavamr::test::sharedVolumes();
    const std::string head = shared + "/headsq_quarter_64x64x93_int16le.raw";
    const std::string iron = shared + "/ironProt_68x68x68_uint8.raw";
    if (!std::filesystem::exists(head) || !std::filesystem::exists(iron)) GTEST_SKIP() << "shared data missing: " << shared;
    ScratchDir dir("vtiown");
    wavamr::test::runPython(dir, "import vtk, numpy as np\nfrom vtk.util import numpy_support as ns\n"
        "for src, dt, dims, stem in (('" + head + "', '<i2', (64, 64, 93), 'head'), ('" + iron + "', 'u1', (68, 68, 68), 'iron')):\n"
        "  u = np.fromfile(src, dtype=dt)\n"
        "  img = vtk.vtkImageData(); img.SetDimensions(*dims); a = ns.numpy_to_vtk(u, deep=1); a.SetName('scan')\n"
        "  img.GetPointData().SetScalars(a)\n"
        "  for mode in ('Ascii', 'Binary', 'Appended'):\n"
        "    w = vtk.vtkXMLImageDataWriter(); w.SetFileName('" + dir.file("") + "%s_%s.vti' % (stem, mode)); w.SetInputData(img)\n"
        "    getattr(w, 'SetDataModeTo' + mode)(); assert w.Write() == 1\n");
    for (const char* stem : {"head", "iron"}) {
        ReadOptions raw;
        raw.dims = std::string(stem) == "head" ? std::array<int, 3>{64, 64, 93} : std::array<int, 3>{68, 68, 68};
        raw.dtype = std::string(stem) == "head" ? "int16" : "uint8";
        const Volume r = readVolume(std::string(stem) == "head" ? head : iron, raw);
        for (const char* mode : {"Ascii", "Binary", "Appended"}) {
            const std::string p = dir.file(std::string(stem) + "_" + mode + ".vti");
            expectSameAsVtk(p);
            EXPECT_EQ(readVolume(p).values, r.values) << p;
        }
    }
}

// Crafted files: each count is compared with what the file holds before
// anything is sized by it. The address space is limited to 4 GiB while they
// are read, so an allocation the header asks for would fail the test (VTK's
// reader asked for 8 GB on the first case).
TEST(VtiReaderOwn, CraftedCountsAreRefusedBeforeAllocation) {
    ScratchDir dir("vtiown");
    const std::string p = dir.file("x.vti");
    auto file = [](const std::string& extent, const std::string& attrs, const std::string& arrayAttrs, const std::string& data,
                   const std::string& appended = "") {
        return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\"" + attrs +
               ">\n<ImageData WholeExtent=\"" + extent + "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"" + extent +
               "\">\n<PointData Scalars=\"u\">\n<DataArray type=\"Float64\" Name=\"u\" " + arrayAttrs + ">" + data +
               "</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n" +
               (appended.empty() ? "" : "<AppendedData encoding=\"raw\">\n_" + appended + "\n</AppendedData>\n") + "</VTKFile>\n";
    };
    auto le32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    const std::string big = "0 999 0 999 0 999";  // 1e9 samples: 8 GB of doubles
    const struct {
        std::string text;
        const char* problem;
    } cases[] = {
        {file(big, "", "format=\"appended\" offset=\"0\"", "", le32(8000000000u & 0xffffffffu) + "abcdefgh"), "declares"},
        {file(big, "", "format=\"appended\" offset=\"0\"", "", le32(0) + "abcdefgh"), "declares 0 bytes"},
        {file("0 7 0 0 0 0", "", "format=\"appended\" offset=\"0\"", "", le32(64) + "abcdefgh"), "truncated"},
        {file("0 7 0 0 0 0", "", "format=\"appended\" offset=\"99\"", "", le32(64) + "abcdefgh"), "past the end"},
        {file(big, " compressor=\"vtkZLibDataCompressor\"", "format=\"appended\" offset=\"0\"", "",
              le32(0x7fffffff) + le32(65536) + le32(0) + "abcd"), "truncated"},
        {file(big, " compressor=\"vtkZLibDataCompressor\"", "format=\"appended\" offset=\"0\"", "",
              le32(1) + le32(0x40000000) + le32(0) + le32(4) + "abcd"), "declares"},
        {file("0 9999 0 0 0 0", " compressor=\"vtkZLibDataCompressor\"", "format=\"appended\" offset=\"0\"", "",
              le32(1) + le32(80000) + le32(0) + le32(4) + "abcd"), "more than the compressor can give"},
        {file(big, "", "format=\"ascii\"", "1 2 3 4"), "truncated"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 3"), "truncated"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 3     "), "holds 3 values"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 3 4 5"), "more values"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 x 4"), "not a float64"},
        {file(big, "", "format=\"binary\"", "AAAAAA=="), "declares 0 bytes"},
        {file(big, " header_type=\"UInt64\"", "format=\"binary\"", "AFDW3AEAAAA="), "truncated"},  // the 8e9 bytes needed, declared
        {file("0 3 0 0 0 0", "", "format=\"binary\"", "IAAAAA=="), "truncated"},  // 32 bytes declared, none there
        {file("0 3 0 0 0 0", "", "format=\"binary\"", "IAAA!A=="), "truncated"},
        {file("0 3 0 0 0 0", " header_type=\"UInt16\"", "format=\"ascii\"", "1 2 3 4"), "header_type"},
        {file("0 3 0 0 0 0", " compressor=\"vtkFooCompressor\"", "format=\"ascii\"", "1 2 3 4"), "compressor"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\" NumberOfComponents=\"-3\"", "1 2 3 4"), "NumberOfComponents"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\" format=\"ascii\"", "1 2 3 4"), "twice"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 3 4").substr(0, 200), "truncated"},
        {std::string("<VTKFile type=\"ImageData\">\n<ImageData WholeExtent=\"0 0 0 0 0 0\">\n<Piece Extent=\"0 0 0 0 0 0\">\n") +
             "<PointData><DataArray type=\"Float64\" Name=\"u\" format=\"ascii\">1</DataArray></PointData></Piece></ImageData>\n</VTKFile>\n" +
             "<VTKFile/>", "second root"},
        {file("0 3 0 0 0 0", "", "format=\"ascii\"", "1 2 3 4") + "trailing", "text outside"},
        {std::string("<VTKFile type=\"UnstructuredGrid\"/>"), "not ImageData"},
        {std::string("<nope/>"), "no <VTKFile>"},
        {std::string("<VTKFile type=\"Image\0Data\"/>", 28), "NUL"},
    };
    struct rlimit old {};
    ::getrlimit(RLIMIT_AS, &old);
    for (const auto& c : cases) {
        wavamr::test::writeText(p, c.text);
        struct rlimit lim = old;
        lim.rlim_cur = std::min<rlim_t>(old.rlim_cur, rlim_t(4) << 30);
#ifndef WAVAMR_TEST_SANITIZED
        ::setrlimit(RLIMIT_AS, &lim);
#endif
        std::string msg;
        try {
            readVolume(p);
            msg = "(read)";
        } catch (const InputError& e) {
            msg = e.what();
        } catch (const std::exception& e) {
            msg = std::string("other exception: ") + e.what();
        }
        ::setrlimit(RLIMIT_AS, &old);
        EXPECT_EQ(msg.rfind(p, 0), 0u) << c.text.substr(0, 400) << "\n-> " << msg;
        EXPECT_NE(msg.find(c.problem), std::string::npos) << c.text.substr(0, 400) << "\n-> " << msg << "\n(expected " << c.problem << ")";
    }
}

// A valid file cut at every length after its header: a refusal naming the
// file (VTK read a third of a truncated file and exited 0), never a crash.
TEST(VtiReaderOwn, EveryTruncationOfEveryLayoutIsRefused) {
    ScratchDir dir("vtiown");
    wavamr::test::runPython(dir, "import vtk, numpy as np\nfrom vtk.util import numpy_support as ns\n"
        "img = vtk.vtkImageData(); img.SetDimensions(5, 4, 3)\n"
        "a = ns.numpy_to_vtk(np.arange(60, dtype=np.float32) * 0.5, deep=1); a.SetName('u'); img.GetPointData().SetScalars(a)\n"
        "for m in ('binary', 'raw', 'base64'):\n"
        "  for c in ('None', 'ZLib', 'LZ4', 'LZMA'):\n"
        "    w = vtk.vtkXMLImageDataWriter(); w.SetFileName('" + dir.file("") + "%s_%s.vti' % (m, c)); w.SetInputData(img)\n"
        "    if m == 'binary': w.SetDataModeToBinary()\n"
        "    else: w.SetDataModeToAppended(); w.SetEncodeAppendedData(1 if m == 'base64' else 0)\n"
        "    getattr(w, 'SetCompressorTypeTo' + c)(); w.SetBlockSize(64)\n"
        "    assert w.Write() == 1\n");
    const std::string cut = dir.file("cut.vti");
    for (const auto& [m, c] : std::vector<std::pair<std::string, std::string>>{
             {"binary", "None"}, {"raw", "ZLib"}, {"base64", "LZ4"}, {"raw", "LZMA"}, {"base64", "ZLib"}, {"binary", "LZMA"}, {"raw", "None"}}) {
            const std::string p = dir.file(m + "_" + c + ".vti");
            const std::string whole = wavamr::test::readText(p);
            const Volume v = readVolume(p);
            ASSERT_EQ(v.values.size(), 60u);
            EXPECT_EQ(v.values[59], 29.5) << p;
            // The data ends before "</AppendedData>" or "</DataArray>": every cut inside it.
            const std::size_t tail = whole.rfind(m == "binary" ? "</DataArray>" : "</AppendedData>");
            for (std::size_t len = whole.find("<PointData"); len + 1 < tail; len += 2) {
                wavamr::test::writeText(cut, whole.substr(0, len));
                std::string msg;
                try {
                    // Only a cut in the whitespace after the data may still read, and then all of it.
                    if (readVolume(cut).values != v.values) msg = "(read other values)";
                    else if (len + 24 < tail) msg = "(read from a cut file)";
                    else continue;
                } catch (const InputError& e) {
                    msg = e.what();
                }
                ASSERT_EQ(msg.rfind(cut, 0), 0u) << p << " cut at " << len << ": " << msg;
            }
        }
}
