// `wavamr convert` to Chombo (.hdf5), OpenVDB (.vdb) and HyperTreeGrid (.htg):
// figures, files the real readers open, options, exit codes, no partial output,
// thread-count independence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "test_env.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string sourceDir() { return wavamr::test::sourceDir(); }

struct ExportCli : ::testing::Test {
    fs::path dir;
    std::string field;  ///< 41 x 37 x 33 blob, eps 1e-3
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_cli_exports_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
        field = writeField("f.wlt.h5", {41, 37, 33}, {0.5, 0.5, 0.5});
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }

    std::string writeField(const std::string& name, std::array<int, 3> n, std::array<double, 3> spacing) const {
        wavamr::Volume v;
        v.dims = n;
        v.spacing = spacing;
        v.values.resize(std::size_t(v.count()));
        std::size_t t = 0;
        for (int k = 0; k < n[2]; ++k)
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i)
                    v.values[t++] = std::exp(-((i - 0.6 * n[0]) * (i - 0.6 * n[0]) + (j - 0.4 * n[1]) * (j - 0.4 * n[1]) +
                                               (k - 0.5 * n[2]) * (k - 0.5 * n[2])) / 30.0);
        wavamr::EncodeOptions o;
        o.eps = 1e-3;
        wavamr::writeWaveletFile(p(name), wavamr::encode(v, o));
        return p(name);
    }
    int python(const std::string& script, const std::string& file, const json& expect) const {
        static int n = 0;
        const std::string ej = p("expect" + std::to_string(n++) + ".json");
        std::ofstream(ej) << expect.dump();
        return std::system(("/usr/bin/python3 " + sourceDir() + "/tests/interop/" + script + " " + file + " " + ej).c_str());
    }
};

json parse(const RunResult& r) { return json::parse(r.out); }

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_F(ExportCli, ChomboOutputOpensInYtWithTheReportedLevelsAndBoxes) {
    const RunResult r = runWavamr("convert " + field + " -o " + p("o.hdf5") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = parse(r);
    EXPECT_EQ(j["format"], "chombo");
    ASSERT_GE(j["chombo_levels"].size(), 3u);
    EXPECT_EQ(j["bytes"], fs::file_size(p("o.hdf5")));
    json grids = json::array();
    for (const json& l : j["chombo_levels"]) {
        grids.push_back(l["boxes"]);
        EXPECT_NEAR(l["efficiency"].get<double>(), l["tree_cells"].get<double>() / l["box_cells"].get<double>(), 1e-12);
    }
    const json expect = {{"levels", j["chombo_levels"].size()}, {"grids", grids}, {"dim", 3}, {"component", "u"},
                         {"samples", json::array()}, {"tolerance", 0.0}};
    EXPECT_EQ(python("chombo_check.py", p("o.hdf5"), expect), 0);
    // --box-efficiency changes the boxes; --format chombo takes any extension; node centring.
    const RunResult tight = runWavamr("convert " + field + " -o " + p("t.h5") + " --format chombo --box-efficiency 0.95 --centering node --json");
    ASSERT_EQ(tight.status, 0) << tight.err;
    const json jt = parse(tight);
    EXPECT_EQ(jt["centering"], "node");
    std::size_t boxes = 0, tightBoxes = 0;
    for (std::size_t l = 0; l < j["chombo_levels"].size(); ++l) {
        boxes += j["chombo_levels"][l]["boxes"].get<std::size_t>();
        tightBoxes += jt["chombo_levels"][l]["boxes"].get<std::size_t>();
    }
    EXPECT_GT(tightBoxes, boxes);
    EXPECT_EQ(python("chombo_node_check.py", p("t.h5"), {{"dim", 3}, {"centering", "node"}, {"int_attrs", {{"data_centering", 7}}}}), 0);
}

TEST_F(ExportCli, VdbLevelsAndSingleGridOpenInPyopenvdb) {
    const RunResult r = runWavamr("convert " + field + " -o " + p("o.vdb") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = parse(r);
    json expect = {{"tolerance", 0.0}, {"grids", json::object()}};
    const int levels = int(j["vdb_grids"].size());
    ASSERT_GE(levels, 3);
    for (const json& g : j["vdb_grids"])
        expect["grids"][g["name"].get<std::string>()] = {{"voxel_size", g["voxel_size"]}, {"origin", {0, 0, 0}},
                                                         {"active", g["active_voxels"]}, {"samples", json::array()},
                                                         {"meta", {{"MultiResGrid_Levels", levels}}}};
    EXPECT_EQ(python("vdb_check.py", p("o.vdb"), expect), 0);
    const RunResult s = runWavamr("convert " + field + " -o " + p("s.vdb") + " --vdb single --vdb-resolution 30 --vdb-threshold 0.01 --json");
    ASSERT_EQ(s.status, 0) << s.err;
    const json js = parse(s);
    ASSERT_EQ(js["vdb_grids"].size(), 1u);
    EXPECT_EQ(js["vdb_lattice"][0], 30);
    EXPECT_DOUBLE_EQ(js["vdb_threshold"].get<double>(), 0.01);
    const json e2 = {{"tolerance", 0.0},
                     {"grids", {{"u", {{"voxel_size", js["vdb_grids"][0]["voxel_size"]}, {"origin", {0, 0, 0}},
                                       {"active", js["vdb_grids"][0]["active_voxels"]}, {"samples", json::array()}}}}}};
    EXPECT_EQ(python("vdb_check.py", p("s.vdb"), e2), 0);
}

TEST_F(ExportCli, HtgOutputOpensInVtkWithTheReportedLeaves) {
    const RunResult r = runWavamr("convert " + field + " -o " + p("o.htg") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = parse(r);
    EXPECT_GT(j["htg_leaves"].get<long long>(), 0);
    const std::string code =
        "from vtkmodules.vtkIOXML import vtkXMLHyperTreeGridReader as R; r = R(); r.SetFileName('" + p("o.htg") +
        "'); r.Update(); h = r.GetOutput(); import sys; sys.exit(0 if h.GetNumberOfLeaves() == " + std::to_string(j["htg_leaves"].get<long long>()) +
        " and h.GetMaxNumberOfTrees() == " + std::to_string(j["htg_trees"].get<long long>()) + " else 1)";
    EXPECT_EQ(std::system(("/usr/bin/python3 -c \"" + code + "\"").c_str()), 0);
}

TEST_F(ExportCli, SameBytesWhateverTheThreadCount) {
    for (const char* ext : {".hdf5", ".htg"}) {
        ASSERT_EQ(runWavamr("convert " + field + " -o " + p(std::string("a") + ext) + " --threads 1").status, 0);
        ASSERT_EQ(runWavamr("convert " + field + " -o " + p(std::string("b") + ext) + " --threads 2").status, 0);
        EXPECT_TRUE(bytesOf(p(std::string("a") + ext)) == bytesOf(p(std::string("b") + ext))) << ext;
    }
}

TEST_F(ExportCli, GeometryAFormatCannotHoldAndBadOptionsExitTwoWithNoOutput) {
    const std::string aniso = writeField("aniso.wlt.h5", {33, 33, 17}, {1, 1, 2});
    const std::string line = writeField("line.wlt.h5", {65, 1, 1}, {1, 1, 1});
    struct Case {
        std::string args, out, needle;
    };
    const std::vector<Case> cases = {
        {aniso, "o.hdf5", "Chombo: the cells are not cubes"},
        {aniso, "o.vdb", "OpenVDB: the cells are not cubes"},
        {aniso + " --vdb single", "o.vdb", "OpenVDB: the cells are not cubes"},
        {line, "o.hdf5", "Chombo: a 1-D field"},
        {field + " --centering edge", "o.hdf5", "--centering"},
        {field + " --box-efficiency 0", "o.hdf5", "--box-efficiency"},
        {field + " --vdb fancy", "o.vdb", "--vdb"},
        {field + " --vdb single --vdb-resolution 1", "o.vdb", "--vdb-resolution"},
        {field + " --format zarr", "o.hdf5", "--format"},
        {field + " --format vtu", "o.hdf5", "needs a .vtu output"},
    };
    for (const Case& c : cases) {
        const RunResult r = runWavamr("convert " + c.args + " -o " + p(c.out));
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_FALSE(fs::exists(p(c.out))) << c.args;
        EXPECT_EQ(temporaryFilesIn(dir), 0) << c.args;
    }
    // HyperTreeGrid holds non-cubic cells: its root coordinates are per axis.
    const RunResult h = runWavamr("convert " + aniso + " -o " + p("aniso.htg") + " --json");
    EXPECT_EQ(h.status, 0) << h.err;
}
