// The command-line contract of convert: figures, VTK files opened by VTK's own
// Python readers (tests/interop/vtk_check.py), bad input refused with exit 2
// and no file left behind, thread-count independence.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "wavamr/io/volume.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The checkout (test_env.h: the environment, else the path CMake compiled in), so the test runs from any folder.
std::string sourceDir() { return wavamr::test::sourceDir(); }

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

struct ConvertFixture : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_convert_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }

    /// A plume and a thin layer on an nx*ny*nz grid (a padded size by default).
    std::string volume(const std::string& name, std::array<int, 3> n) const {
        std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
        std::size_t t = 0;
        for (int k = 0; k < n[2]; ++k)
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i) {
                    const double x = double(i) / n[0], y = double(j) / n[1], z = n[2] > 1 ? double(k) / (n[2] - 1) : 0.5;
                    v[t++] = std::exp(-((x - 0.6) * (x - 0.6) + (y - 0.4) * (y - 0.4)) / 0.01) * z +
                             std::tanh((z - 0.3 - 0.1 * std::sin(6.28 * x)) * 20) + 0.2 * std::cos(6.28 * y);
                }
        const std::string path = p(name);
        wavamr::writeNpy(path, v, n, true);
        return path;
    }

    json convert(const std::string& args) const {
        RunResult r = runWavamr("convert " + args + " --json");
        EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
        return r.status == 0 ? json::parse(r.out) : json();
    }

    /// Writes the expectations of the VTK interop check of a mesh with figures
    /// @p fig against @p reference (float64 .npy); returns "MESH EXPECT.json".
    std::string expectation(const std::string& mesh, const json& fig, const std::string& reference,
                            const std::string& compression, long long cellsDelta = 0) const {
        json e = {{"reference", reference},
                  {"field", fig["field"]},
                  {"cell_type", fig["cell_type"]},
                  {"cells", fig["cells"].get<long long>() + cellsDelta},
                  {"points", fig["mesh_points"]},
                  {"origin", fig["origin"]},
                  {"spacing", fig["spacing"]},
                  {"dims", fig["dims"]},
                  {"periodic", fig["periodic"]},
                  {"levels", fig["levels"]},
                  {"compression", compression}};
        const std::string ej = mesh + ".expect.json";
        std::ofstream(ej) << e.dump();
        return mesh + " " + ej;
    }
    /// Runs tests/interop/vtk_check.py on "MESH EXPECT" pairs; its exit status.
    int vtkCheck(const std::string& pairs) const {
        const std::string cmd = "/usr/bin/python3 " + sourceDir() + "/tests/interop/vtk_check.py " + pairs;
        return std::system(cmd.c_str());
    }
};

}  // namespace

TEST_F(ConvertFixture, VolumeToVtuReportsTheContractFigures) {
    const std::string vol = volume("v.npy", {40, 30, 20});
    const json j = convert(vol + " -o " + p("m.vtu") + " --eps 1e-3 --check");
    ASSERT_FALSE(j.is_null());
    for (const char* key : {"sigma", "sigma_amr", "amr_nodes", "leaf_cells", "leaf_cells_per_level", "cells", "cell_type",
                            "bytes", "seconds", "peak_rss_bytes", "seconds_encode", "seconds_complete", "seconds_values",
                            "seconds_mesh", "seconds_write", "predicted_peak_bytes"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j["complete"].get<bool>());
    EXPECT_EQ(j["cell_type"], "VTK_TETRA");
    long long leaves = 0;
    for (const auto& n : j["leaf_cells_per_level"]) leaves += n.get<long long>();
    EXPECT_EQ(leaves, j["leaf_cells"].get<long long>());
    EXPECT_EQ(j["cells"].get<long long>(), 6 * leaves);
    EXPECT_EQ(j["bytes"].get<long long>(), (long long)fs::file_size(p("m.vtu")));
    EXPECT_NEAR(j["sigma_amr"].get<double>(), j["amr_nodes"].get<double>() / (40 * 30 * 20), 1e-15);
    EXPECT_GT(j["amr_nodes"].get<long long>(), j["points_kept"].get<long long>() / 2);
    EXPECT_LE(j["amr_nodes"].get<long long>(), 40 * 30 * 20);
    EXPECT_GE(j["tree_leaf_cells"].get<long long>(), leaves);  // padding cropped
    EXPECT_EQ(temporaryFilesIn(dir), 0);
}

// Every format and cell kind, read back by VTK's Python readers, values checked
// against the field decoded by the CLI: a padded 3-D grid, a periodic one (with
// the duplicate plane) and a 2-D one.
TEST_F(ConvertFixture, VtkReadersFindTheCellsCountsAndValues) {
    struct Grid {
        std::array<int, 3> dims;
        const char* periodic;
    };
    for (const Grid& g : {Grid{{40, 30, 20}, "none"}, Grid{{32, 24, 16}, "x"}, Grid{{45, 38, 1}, "none"}}) {
        const std::string vol = volume("g.npy", g.dims);
        RunResult enc = runWavamr("encode " + vol + " -o " + p("g.wlt.h5") + " --eps 1e-3 --periodic " + g.periodic);
        ASSERT_EQ(enc.status, 0) << enc.err;
        RunResult dec = runWavamr("decode " + p("g.wlt.h5") + " -o " + p("ref.npy") + " --dtype float64");
        ASSERT_EQ(dec.status, 0) << dec.err;
        std::string pairs;
        for (const char* cells : {"tetra", "voxel"})
            for (const char* out : {"vtu zlib", "vtu lz4", "vtu none", "vtk zlib"}) {
                const std::string ext(out, 3), comp(out + 4);
                const std::string mesh = p(std::string(cells) + "_" + comp + "." + ext);
                const json j = convert(p("g.wlt.h5") + " -o " + mesh + " --cells " + cells + " --compression " + comp);
                ASSERT_FALSE(j.is_null());
                const bool flat = g.dims[2] == 1;
                EXPECT_EQ(j["cell_type"], std::string(cells) == "tetra" ? (flat ? "VTK_TRIANGLE" : "VTK_TETRA")
                                                                        : (flat ? "VTK_PIXEL" : "VTK_VOXEL"));
                pairs += " " + expectation(mesh, j, p("ref.npy"), comp);
            }
        EXPECT_EQ(vtkCheck(pairs), 0) << pairs;
    }
    // The checker does fail on a wrong expectation.
    const json j = convert(p("g.wlt.h5") + " -o " + p("w.vtu"));
    EXPECT_NE(vtkCheck(expectation(p("w.vtu"), j, p("ref.npy"), "zlib", 1)), 0);
}

// .vtkhdf: VTK 9.1's vtkHDFReader finds the same mesh as the .vtu reader, cell
// for cell, for every cell kind and compression, on a padded, a periodic and a
// 2-D grid; the values equal the decoded field at every point (vtk_check.py).
TEST_F(ConvertFixture, VtkHdfIsTheVtuCellForCell) {
    struct Grid {
        std::array<int, 3> dims;
        const char* periodic;
    };
    const auto compare = [&](const std::string& triples) {
        return std::system(("/usr/bin/python3 " + sourceDir() + "/tests/interop/vtkhdf_compare.py " + triples).c_str());
    };
    for (const Grid& g : {Grid{{40, 30, 20}, "none"}, Grid{{32, 24, 16}, "x"}, Grid{{45, 38, 1}, "none"}}) {
        const std::string vol = volume("g.npy", g.dims);
        ASSERT_EQ(runWavamr("encode " + vol + " -o " + p("g.wlt.h5") + " --eps 1e-3 --periodic " + g.periodic).status, 0);
        ASSERT_EQ(runWavamr("decode " + p("g.wlt.h5") + " -o " + p("ref.npy") + " --dtype float64").status, 0);
        const bool flat = g.dims[2] == 1;
        std::string pairs, triples;
        for (const char* cells : {"tetra", "voxel", "conforming", "delaunay"}) {
            if (flat && std::string(cells) != "tetra" && std::string(cells) != "voxel") continue;
            const std::string vtu = p(std::string(cells) + ".vtu");
            const json jv = convert(p("g.wlt.h5") + " -o " + vtu + " --cells " + cells);
            for (const char* comp : {"zlib", "lz4", "none"}) {
                const std::string hdf = p(std::string(cells) + "_" + comp + ".vtkhdf");
                const json jh = convert(p("g.wlt.h5") + " -o " + hdf + " --cells " + cells + " --compression " + comp);
                ASSERT_FALSE(jh.is_null());
                EXPECT_EQ(jh["cells"], jv["cells"]);
                EXPECT_EQ(jh["mesh_points"], jv["mesh_points"]);
                EXPECT_EQ(jh["compression"], comp);
                EXPECT_EQ(jh["bytes"].get<long long>(), (long long)fs::file_size(hdf));
                triples += " " + hdf + " " + vtu + " " + comp;
                if (std::string(cells) == "tetra" || std::string(cells) == "voxel") pairs += " " + expectation(hdf, jh, p("ref.npy"), comp);
            }
        }
        EXPECT_EQ(compare(triples), 0) << triples;
        EXPECT_EQ(vtkCheck(pairs), 0) << pairs;
    }
    // The comparison does fail on a different mesh and on the wrong filter.
    EXPECT_NE(compare(p("voxel_zlib.vtkhdf") + " " + p("tetra.vtu") + " zlib"), 0);
    EXPECT_NE(compare(p("tetra_zlib.vtkhdf") + " " + p("tetra.vtu") + " lz4"), 0);
    EXPECT_EQ(temporaryFilesIn(dir), 0);
}

// .vtkhdf bytes do not depend on the thread count (no times in the file), and a
// time series of .vtkhdf steps gets ParaView's .vtkhdf.series listing them.
TEST_F(ConvertFixture, VtkHdfSameBytesAndSeries) {
    const std::string vol = volume("v.npy", {48, 40, 36});
    ASSERT_EQ(runWavamr("encode " + vol + " -o " + p("f.wlt.h5") + " --eps 3e-4").status, 0);
    for (const char* comp : {"zlib", "none"}) {
        const json ja = convert(p("f.wlt.h5") + " -o " + p("t1.vtkhdf") + " --threads 1 --compression " + comp);
        const json jb = convert(p("f.wlt.h5") + " -o " + p("t2.vtkhdf") + " --threads 2 --compression " + comp);
        ASSERT_FALSE(ja.is_null());
        EXPECT_EQ(slurp(p("t1.vtkhdf")), slurp(p("t2.vtkhdf"))) << comp;
    }
    const std::string vol2 = volume("v2.npy", {33, 33, 17});
    ASSERT_EQ(runWavamr("encode " + vol2 + " -o " + p("s_0010.wlt.h5") + " --eps 1e-3").status, 0);
    ASSERT_EQ(runWavamr("encode " + vol2 + " -o " + p("s_0020.wlt.h5") + " --eps 1e-2").status, 0);
    RunResult r = runWavamr("convert " + p("s_0010.wlt.h5") + " " + p("s_0020.wlt.h5") + " -o " + p("ts.vtkhdf") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json series = json::parse(std::ifstream(p("ts.vtkhdf.series")));
    EXPECT_EQ(series["file-series-version"], "1.0");
    ASSERT_EQ(series["files"].size(), 2u);
    for (const auto& f : series["files"]) EXPECT_TRUE(fs::exists(dir / f["name"].get<std::string>())) << f.dump();
    EXPECT_EQ(json::parse(r.out)["collection"], p("ts.vtkhdf.series"));

    // Without HDF5's LZ4 plugin (an empty plugin path), lz4 is refused before any work.
    fs::create_directories(dir / "no_plugins");
    ::setenv("HDF5_PLUGIN_PATH", (dir / "no_plugins").c_str(), 1);
    RunResult noLz4 = runWavamr("convert " + p("f.wlt.h5") + " -o " + p("lz4.vtkhdf") + " --compression lz4");
    ::unsetenv("HDF5_PLUGIN_PATH");
    EXPECT_EQ(noLz4.status, 2) << noLz4.err;
    EXPECT_NE(noLz4.err.find("hdf5-filter-plugin"), std::string::npos) << noLz4.err;
    EXPECT_FALSE(fs::exists(p("lz4.vtkhdf")));
    EXPECT_EQ(temporaryFilesIn(dir), 0);
}

// A larger --eps re-thresholds the file: the kept set is the one encode makes
// at that eps; a smaller one is refused with a warning and ignored.
TEST_F(ConvertFixture, LargerEpsRethresholdsSmallerIsIgnored) {
    const std::string vol = volume("v.npy", {33, 33, 17});
    // Exact values (version 1): a quantised fine file moves details at the
    // threshold by up to half a step, so its re-threshold may keep one point
    // more or less than encode at 1e-2 does.
    ASSERT_EQ(runWavamr("encode " + vol + " -o " + p("fine.wlt.h5") + " --eps 1e-4 --format-version 1").status, 0);
    RunResult coarse = runWavamr("encode " + vol + " -o " + p("coarse.wlt.h5") + " --eps 1e-2 --json");
    ASSERT_EQ(coarse.status, 0);
    const json c = json::parse(coarse.out);
    const json r = convert(p("fine.wlt.h5") + " -o " + p("a.vtu") + " --eps 1e-2");
    EXPECT_EQ(r["points_kept"], c["points_kept"]);
    EXPECT_DOUBLE_EQ(r["eps"].get<double>(), 1e-2);
    const json direct = convert(p("coarse.wlt.h5") + " -o " + p("b.vtu"));
    EXPECT_EQ(r["cells"], direct["cells"]);
    EXPECT_EQ(r["amr_nodes"], direct["amr_nodes"]);
    RunResult smaller = runWavamr("convert " + p("coarse.wlt.h5") + " -o " + p("c.vtu") + " --eps 1e-3 --json");
    ASSERT_EQ(smaller.status, 0) << smaller.err;
    EXPECT_NE(smaller.err.find("warning"), std::string::npos);
    EXPECT_EQ(json::parse(smaller.out)["cells"], direct["cells"]);
}

TEST_F(ConvertFixture, BadInputExitsTwoAndLeavesNoFile) {
    const std::string vol = volume("v.npy", {24, 20, 12});
    ASSERT_EQ(runWavamr("encode " + vol + " -o " + p("f.wlt.h5") + " --eps 1e-3").status, 0);
    {
        std::ofstream bad(p("corrupt.wlt.h5"), std::ios::binary);
        bad << "this is not an HDF5 file at all, just bytes";
    }
    ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import h5py; h5py.File('" + p("foreign.wlt.h5") +
                           "', 'w').create_dataset('x', data=[1, 2, 3])\"").c_str()),
              0);
    struct Bad {
        std::string args, mention;
    };
    const std::vector<Bad> cases = {
        {p("f.wlt.h5") + " -o " + p("out.xyz"), "out.xyz"},
        {p("f.wlt.h5") + " -o " + p("missing/out.vtu"), "missing"},
        {p("corrupt.wlt.h5") + " -o " + p("out.vtu"), "corrupt.wlt.h5"},
        {p("foreign.wlt.h5") + " -o " + p("out.vtu"), "foreign.wlt.h5"},
        {p("nothere.wlt.h5") + " -o " + p("out.vtu"), "nothere.wlt.h5"},
        {p("f.wlt.h5") + " -o " + p("out.vtu") + " --max-memory 1M", "--max-memory"},
        {vol + " -o " + p("out.vtk") + " --max-memory 100k", "--max-memory"},
        {p("f.wlt.h5") + " -o " + p("out.vtu") + " --max-memory lots", "--max-memory"},
        {p("f.wlt.h5") + " -o " + p("out.vtu") + " --cells bricks", "bricks"},
        {p("f.wlt.h5") + " -o " + p("out.vtu") + " --compression gzip", "gzip"},
    };
    for (const Bad& b : cases) {
        RunResult r = runWavamr("convert " + b.args);
        EXPECT_EQ(r.status, 2) << b.args << "\n" << r.err;
        EXPECT_NE(r.err.find(b.mention), std::string::npos) << b.args << "\n" << r.err;
        EXPECT_FALSE(fs::exists(p("out.vtu")) || fs::exists(p("out.vtk")) || fs::exists(p("out.xyz"))) << b.args;
        EXPECT_EQ(temporaryFilesIn(dir), 0) << b.args;
    }
}

TEST_F(ConvertFixture, SameBytesWhateverTheThreadCount) {
    const std::string vol = volume("v.npy", {48, 40, 36});
    ASSERT_EQ(runWavamr("encode " + vol + " -o " + p("f.wlt.h5") + " --eps 3e-4").status, 0);
    for (const char* out : {"vtu --compression zlib", "vtu --compression lz4", "vtk"}) {
        const std::string ext(out, 3);
        const std::string a = p("t1." + ext), b = p("t2." + ext);
        const json ja = convert(p("f.wlt.h5") + " -o " + a + " --threads 1 --compression-level 1 " + (out + 3));
        const json jb = convert(p("f.wlt.h5") + " -o " + b + " --threads 2 --compression-level 1 " + (out + 3));
        ASSERT_FALSE(ja.is_null());
        EXPECT_GT(ja["bytes"].get<long long>(), 1 << 19) << "large enough for several zlib slices";
        EXPECT_EQ(slurp(a), slurp(b)) << out;
    }
}
