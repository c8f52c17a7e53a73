// `wavamr convert --cells conforming|delaunay` end to end: the files `check`
// finds crack-free (and the six-tetra split cracked), isosurfaces contoured by
// VTK's own Python filters (tests/interop/isosurface_check.py) closed inside
// the domain, values read back equal to the field, thread-count independence.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../converter/cli_test_util.h"
#include "test_env.h"
#include "wavamr/tetra/delaunay.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

struct CellsCli : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_cells_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }
    json run(const std::string& args) const {
        const RunResult r = runWavamr(args + " --json");
        EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
        return r.status == 0 ? json::parse(r.out) : json();
    }
    /// The hydrogen sample encoded, and its decoded field for value checks.
    std::string field(int n, const std::string& extra = "") const {
        EXPECT_EQ(runWavamr("sample hydrogen --n " + std::to_string(n) + " -o " + p("h.npy") + " " + extra).status, 0);
        EXPECT_EQ(runWavamr("encode " + p("h.npy") + " -o " + p("h.wlt.h5") + " --eps 1e-3").status, 0);
        EXPECT_EQ(runWavamr("decode " + p("h.wlt.h5") + " -o " + p("ref.npy") + " --dtype float64").status, 0);
        return p("h.wlt.h5");
    }
    int interop(const std::string& args) const {
        const std::string cmd = "/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/interop/isosurface_check.py " + args;
        return std::system(cmd.c_str());
    }
};

}  // namespace

TEST_F(CellsCli, ConformingAndDelaunayAreCrackFreeTheSixTetraSplitIsNot) {
    const std::string f = field(40);
    const bool cgal = wavamr::delaunayAvailable();
    std::vector<std::string> kinds = {"tetra", "conforming"};
    if (cgal) kinds.push_back("delaunay");
    std::map<std::string, json> conv, chk;
    for (const std::string& k : kinds) {
        conv[k] = run("convert " + f + " -o " + p(k + ".vtu") + " --cells " + k);
        chk[k] = run("check " + p(k + ".vtu"));
        ASSERT_FALSE(chk[k].is_null()) << k;
        EXPECT_EQ(chk[k]["inverted"], 0) << k;
        EXPECT_NEAR(chk[k]["volume"].get<double>(), chk[k]["domain_volume"].get<double>(), 1e-6 * chk[k]["domain_volume"].get<double>()) << k;
        EXPECT_EQ(chk[k]["cells"], conv[k]["cells"]) << k;
        EXPECT_EQ(chk[k]["points"], conv[k]["mesh_points"]) << k;
        EXPECT_EQ(chk[k]["cell_type"], "VTK_TETRA") << k;
    }
    EXPECT_GT(chk["tetra"]["unmatched_interior_faces"].get<long long>(), 0);
    EXPECT_FALSE(chk["tetra"]["conforming"].get<bool>());
    EXPECT_EQ(chk["conforming"]["unmatched_interior_faces"], 0);
    EXPECT_TRUE(chk["conforming"]["conforming"].get<bool>());
    // The conforming split: few added points, at most 1.5x the six-tetra cells.
    const json& cs = conv["conforming"]["conforming"];
    EXPECT_EQ(conv["conforming"]["mesh_points"].get<long long>(), conv["conforming"]["amr_nodes"].get<long long>() + cs["extra_points"].get<long long>());
    EXPECT_EQ(cs["five_split"].get<long long>() + cs["corner_cone"].get<long long>() + cs["centre_cone"].get<long long>(),
              conv["conforming"]["leaf_cells"].get<long long>());
    EXPECT_LE(conv["conforming"]["cells"].get<double>(), 1.5 * conv["tetra"]["cells"].get<double>());
    if (cgal) {
        EXPECT_EQ(chk["delaunay"]["unmatched_interior_faces"], 0);
        EXPECT_TRUE(chk["delaunay"]["conforming"].get<bool>());
        EXPECT_EQ(conv["delaunay"]["mesh_points"], conv["delaunay"]["amr_nodes"]);
        EXPECT_EQ(conv["delaunay"]["delaunay"]["flat_dropped"], 0);
    }
    // VTK's contour filter: closed isosurfaces on the crack-free meshes, holes
    // on the six-tetra split; values equal to the field at every point.
    std::string pairs = p("conforming.vtu") + " crackfree " + p("tetra.vtu") + " cracked";
    if (cgal) pairs += " " + p("delaunay.vtu") + " crackfree";
    EXPECT_EQ(interop("--reference " + p("ref.npy") + " " + pairs), 0);
}

TEST_F(CellsCli, SameBytesWhateverTheThreadCount) {
    const std::string f = field(33);
    std::vector<std::string> kinds = {"conforming"};
    if (wavamr::delaunayAvailable()) kinds.push_back("delaunay");
    for (const std::string& k : kinds) {
        run("convert " + f + " -o " + p(k + "1.vtu") + " --cells " + k + " --threads 1");
        run("convert " + f + " -o " + p(k + "2.vtu") + " --cells " + k + " --threads 2");
        EXPECT_EQ(slurp(p(k + "1.vtu")), slurp(p(k + "2.vtu"))) << k;
    }
}

// A padded, anisotropic volume straight from the CLI, and a periodic one.
TEST_F(CellsCli, PaddedPeriodicAndTwoDimensionalInputs) {
    ASSERT_EQ(runWavamr("sample convection --dims 40,30,21 -o " + p("c.npy")).status, 0);
    ASSERT_EQ(runWavamr("encode " + p("c.npy") + " -o " + p("c.wlt.h5") + " --eps 1e-3").status, 0);
    ASSERT_EQ(runWavamr("decode " + p("c.wlt.h5") + " -o " + p("cref.npy") + " --dtype float64").status, 0);
    json j = run("convert " + p("c.wlt.h5") + " -o " + p("c.vtu") + " --cells conforming");
    json c = run("check " + p("c.vtu"));
    EXPECT_TRUE(c["conforming"].get<bool>()) << c.dump();
    // Added points of clipped leaves may sit between grid points: the field's
    // trilinear value there.
    EXPECT_EQ(interop("--reference " + p("cref.npy") + " " + p("c.vtu") + " crackfree"), 0);
    ASSERT_EQ(runWavamr("sample convection --dims 32,32,17 -o " + p("cp.npy")).status, 0);
    j = run("convert " + p("cp.npy") + " -o " + p("cp.vtu") + " --cells conforming --eps 1e-3 --periodic xy");
    c = run("check " + p("cp.vtu"));
    EXPECT_TRUE(c["conforming"].get<bool>()) << c.dump();
    EXPECT_EQ(interop(p("cp.vtu") + " crackfree"), 0);
    // 2-D: triangles, no added point.
    ASSERT_EQ(runWavamr("sample convection --dims 65,1,33 -o " + p("c2.npy")).status, 0);
    j = run("convert " + p("c2.npy") + " -o " + p("c2.vtu") + " --cells conforming --eps 1e-3");
    EXPECT_EQ(j["cell_type"], "VTK_TRIANGLE");
    EXPECT_EQ(j["conforming"]["extra_points"], 0);
    c = run("check " + p("c2.vtu") + " --cells triangle");
    EXPECT_TRUE(c["conforming"].get<bool>()) << c.dump();
    EXPECT_EQ(runWavamr("check " + p("c2.vtu")).status, 2);  // not tetrahedra
}

TEST_F(CellsCli, UnknownCellKindIsRefused) {
    const std::string f = field(17);
    const RunResult r = runWavamr("convert " + f + " -o " + p("x.vtu") + " --cells hexa");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("conforming"), std::string::npos) << r.err;  // the known kinds are listed
    EXPECT_FALSE(fs::exists(p("x.vtu")));
    if (!wavamr::delaunayAvailable()) {
        const RunResult d = runWavamr("convert " + f + " -o " + p("d.vtu") + " --cells delaunay");
        EXPECT_EQ(d.status, 2);
        EXPECT_NE(d.err.find("CGAL"), std::string::npos) << d.err;
    }
}
