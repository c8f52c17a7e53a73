// "FILE.h5:/dataset" volumes, written by h5py: every numeric type, both byte
// orders, ranks 1 to 3, the geometry attributes, and the errors.
#include <gtest/gtest.h>

#include "io_test_util.h"
#include "wavamr/io/volume.h"

using namespace wavamr;
using wavamr::test::inputErrorOf;
using wavamr::test::ScratchDir;

namespace {

// u(i, j, k) = i + 4 j + 20 k (fits every type), stored as numpy (nz, ny, nx).
double pattern(int i, int j, int k) { return i + 4 * j + 20 * k; }

void writeSamples(const ScratchDir& dir, const std::string& path) {
    wavamr::test::runPython(dir,
        "import h5py, numpy as np\n"
        "k, j, i = np.meshgrid(np.arange(3), np.arange(4), np.arange(5), indexing='ij')\n"
        "u = i + 4 * j + 20 * k\n"
        "with h5py.File('" + path + "', 'w') as f:\n"
        "    for t in ['u1', 'i1', '<u2', '>i2', '<u4', '>i4', '<i8', '>u8', '<f2', '<f4', '>f4', '<f8', '>f8']:\n"
        "        f.create_dataset('types/' + t.replace('<', 'le').replace('>', 'be'), data=u.astype(t))\n"
        "    g = f.create_group('grid')\n"
        "    d = g.create_dataset('temperature', data=u.astype('f4'), chunks=(1, 2, 5), compression='gzip')\n"
        "    d.attrs['origin'] = [1.0, 2.0, 3.0]\n"
        "    d.attrs['spacing'] = [0.5, 0.25, 2.0]\n"
        "    e = g.create_dataset('iso', data=u[0].astype('i2'))\n"
        "    e.attrs['spacing'] = 0.1\n"
        "    f.create_dataset('line', data=np.arange(7, dtype='f8'))\n"
        "    f.create_dataset('rank4', data=np.zeros((2, 2, 2, 2)))\n"
        "    f.create_dataset('empty', data=np.zeros((0, 4, 5)))\n"
        "    f.create_dataset('scalar', data=3.0)\n"
        "    f.create_dataset('words', data=np.array([b'a', b'b']))\n"
        "    n = u.astype('f8'); n[1, 2, 3] = np.inf\n"
        "    f.create_dataset('withinf', data=n)\n"
        "    b = f.create_dataset('badspacing', data=u.astype('f4'))\n"
        "    b.attrs['spacing'] = [1.0, 2.0]\n");
}

}  // namespace

TEST(Hdf5Reader, EveryNumericTypeAndByteOrder) {
    ScratchDir dir("h5");
    const std::string path = dir.file("s.h5");
    writeSamples(dir, path);
    const std::pair<const char*, const char*> types[] = {
        {"u1", "uint8"}, {"i1", "int8"}, {"leu2", "uint16"}, {"bei2", "int16"}, {"leu4", "uint32"},
        {"bei4", "int32"}, {"lei8", "int64"}, {"beu8", "uint64"}, {"lef2", "float16"}, {"lef4", "float32"},
        {"bef4", "float32"}, {"lef8", "float64"}, {"bef8", "float64"}};
    for (const auto& [name, dtype] : types) {
        const Volume v = readVolume(path + ":/types/" + name);
        EXPECT_EQ(v.dims, (std::array<int, 3>{5, 4, 3})) << name;
        EXPECT_EQ(v.dtype, dtype) << name;
        EXPECT_EQ(v.name, name);
        EXPECT_EQ(v.origin, (std::array<double, 3>{0, 0, 0}));
        EXPECT_EQ(v.spacing, (std::array<double, 3>{1, 1, 1}));
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 5; ++i) ASSERT_EQ(v.at(i, j, k), pattern(i, j, k)) << name;
    }
}

TEST(Hdf5Reader, GeometryAttributesAndRanks) {
    ScratchDir dir("h5");
    const std::string path = dir.file("s.h5");
    writeSamples(dir, path);
    const Volume t = readVolume(path + ":/grid/temperature");  // chunked, gzip
    EXPECT_EQ(t.origin, (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(t.spacing, (std::array<double, 3>{0.5, 0.25, 2.0}));  // x, y, z order
    EXPECT_EQ(t.at(4, 3, 2), pattern(4, 3, 2));
    const Volume iso = readVolume(path + ":grid/iso");  // no leading slash, rank 2
    EXPECT_EQ(iso.dims, (std::array<int, 3>{5, 4, 1}));
    EXPECT_DOUBLE_EQ(iso.spacing[0], 0.1);
    EXPECT_DOUBLE_EQ(iso.spacing[1], 0.1);
    EXPECT_EQ(iso.spacing[2], 1.0);
    EXPECT_EQ(iso.at(3, 2, 0), pattern(3, 2, 0));
    const Volume line = readVolume(path + ":/line");
    EXPECT_EQ(line.dims, (std::array<int, 3>{7, 1, 1}));
    EXPECT_EQ(line.values[6], 6.0);
}

TEST(Hdf5Reader, BadInputNamesTheFileAndDataset) {
    ScratchDir dir("h5");
    const std::string path = dir.file("s.h5");
    writeSamples(dir, path);
    struct Case {
        std::string dataset, expect;
    };
    const Case cases[] = {
        {"/nothing", "datasets: /"},       // lists what there is
        {"/grid", "not a dataset"},
        {"/rank4", "rank 4"},
        {"/empty", "zero-size axis z"},
        {"/scalar", "rank 0"},
        {"/words", "not a numeric"},
        {"/withinf", "infinite value at sample 33"},  // (k, j, i) = (1, 2, 3): 3 + 5 * (2 + 4 * 1)
        {"/badspacing", "expected 1 or 3"},
        {"", "no dataset named"},
    };
    for (const Case& c : cases) {
        const std::string msg = inputErrorOf([&] { readVolume(path + ":" + c.dataset); });
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.dataset << ": " << msg;
    }
    // Missing, not HDF5, truncated.
    std::string msg = inputErrorOf([&] { readVolume(dir.file("none.h5") + ":/x"); });
    EXPECT_NE(msg.find("none.h5"), std::string::npos) << msg;
    wavamr::test::writeText(dir.file("text.h5"), "plain text\n");
    msg = inputErrorOf([&] { readVolume(dir.file("text.h5") + ":/x"); });
    EXPECT_NE(msg.find("not an HDF5"), std::string::npos) << msg;
    const std::string whole = wavamr::test::readText(path);
    wavamr::test::writeText(dir.file("cut.h5"), whole.substr(0, whole.size() * 2 / 3));
    msg = inputErrorOf([&] {
        for (const char* d : {"/grid/temperature", "/types/bef8", "/line", "/withinf"}) readVolume(dir.file("cut.h5") + ":" + d);
    });
    EXPECT_NE(msg.find("cut.h5"), std::string::npos) << msg;
}
