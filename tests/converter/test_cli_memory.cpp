// The memory preflight of convert: a conversion predicted to exceed
// --max-memory is refused (exit 2) with the prediction, the limit and what
// would lower it, before anything large is allocated and with no file left;
// the prediction agrees with the measured peak of the stages it covers.
#include "sanitized.h"
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct MemoryFixture : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_memory_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }
    bool noOutput() const {
        for (const auto& e : fs::directory_iterator(dir)) {
            const std::string n = e.path().filename().string();
            if (n.rfind("out", 0) == 0) return false;
        }
        return true;
    }
};

}  // namespace

TEST_F(MemoryFixture, OverTheLimitIsRefusedWithThePredictionTheLimitAndARemedy) {
    ASSERT_EQ(runWavamr("sample convection --n 64 -o " + p("c.wlt.h5") + " --eps 1e-3").status, 0);
    const std::string wabbit = p("w.h5");
    ASSERT_EQ(std::system(("/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/io/make_wabbit.py " + wabbit + " 3 new 0 full").c_str()), 0);
    const std::vector<std::pair<std::string, std::string>> cases = {
        {p("c.wlt.h5"), "out.vtu"}, {p("c.wlt.h5"), "out.vtk"}, {p("c.wlt.h5"), "out.hdf5"}, {p("c.wlt.h5"), "out.vdb"},
        {p("c.wlt.h5"), "out.htg"}, {p("c.wlt.h5"), "out.vtkhdf"}, {wabbit, "out.vtu"}, {wabbit, "out.hdf5"},
    };
    for (const auto& [input, output] : cases) {
        SCOPED_TRACE(input + " -> " + output);
        const RunResult free = runWavamr("convert " + input + " -o " + p(output) + " --json");
        ASSERT_EQ(free.status, 0) << free.err;
        const long long predicted = json::parse(free.out)["predicted_peak_bytes"].get<long long>();
        fs::remove(p(output));
        // Just below the prediction: refused, the limit and a remedy named, nothing written.
        const long long below = predicted * 9 / 10;
        const RunResult r = runWavamr("convert " + input + " -o " + p(output) + " --max-memory " + std::to_string(below));
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("allowed by --max-memory"), std::string::npos) << r.err;
        char limit[64];
        std::snprintf(limit, sizeof limit, "%.1f MB", double(below) / 1e6);
        EXPECT_NE(r.err.find(limit), std::string::npos) << r.err;
        EXPECT_TRUE(r.err.find("raise --eps") != std::string::npos || r.err.find("allow more memory") != std::string::npos) << r.err;
        EXPECT_TRUE(noOutput());
        EXPECT_EQ(temporaryFilesIn(dir), 0);
        // Above it: runs.
        const RunResult ok = runWavamr("convert " + input + " -o " + p(output) + " --max-memory " + std::to_string(predicted * 13 / 10));
        EXPECT_EQ(ok.status, 0) << ok.err;
        fs::remove(p(output));
    }
}

// The preflight's prediction against the kernel's high-water mark of the stages
// it predicts (values + mesh + write for meshes; the export for the others), on
// a field large enough that the stages dominate the process's own baseline.
TEST_F(MemoryFixture, PredictionAgreesWithTheMeasuredPeak) {
    WAVAMR_SKIP_PEAK_MEASUREMENT_WHEN_SANITIZED();
    ASSERT_EQ(runWavamr("sample convection --n 96 -o " + p("c.wlt.h5") + " --eps 1e-3").status, 0);
    for (const std::string out : {"out.vtu", "out.vtkhdf", "out.hdf5", "out.vdb", "out.htg"}) {
        SCOPED_TRACE(out);
        const RunResult r = runWavamr("convert " + p("c.wlt.h5") + " -o " + p(out) + " --json");
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        const double predicted = j["predicted_peak_bytes"].get<double>();
        double measured = 0;
        for (const char* stage : {"peak_rss_bytes_values", "peak_rss_bytes_mesh", "peak_rss_bytes_write"})
            if (j.contains(stage)) measured = std::max(measured, j[stage].get<double>());
        ASSERT_GT(measured, 0);
        EXPECT_NEAR(predicted / measured, 1.0, 0.25) << "predicted " << predicted << " measured " << measured << " at "
                                                     << j.value("predicted_peak_stage", std::string("?"));
        fs::remove(p(out));
    }
}

// WABBIT to Chombo, OpenVDB and HTG straight from the blocks: the prediction
// (the blocks' values, their hash, the boxes or trees, a write batch) against
// the kernel's peak of the read and write stages, on a file of ~3000 blocks
// (120 MB); a limit 10 % under it is refused before anything is written.
TEST_F(MemoryFixture, BlocksExportsPredictionAgreesWithTheMeasuredPeak) {
    WAVAMR_SKIP_PEAK_MEASUREMENT_WHEN_SANITIZED();
    const std::string src = p("shell.h5");
    ASSERT_EQ(runWavamr("sample wabbit-shell --level 5 --bs 16 --radius 0.2 --width 0.01 -o " + src).status, 0);
    for (const std::string out : {"out.hdf5", "out.vdb", "out.htg"}) {
        SCOPED_TRACE(out);
        const RunResult r = runWavamr("convert " + src + " -o " + p(out) + " --json");
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        EXPECT_EQ(j["via"], "blocks");
        const double predicted = j["predicted_peak_bytes"].get<double>();
        const double measured = std::max(j["peak_rss_bytes_read"].get<double>(), j["peak_rss_bytes_write"].get<double>());
        EXPECT_NEAR(predicted / measured, 1.0, 0.25) << "predicted " << predicted << " measured " << measured;
        fs::remove(p(out));
        const RunResult below = runWavamr("convert " + src + " -o " + p(out) + " --max-memory " + std::to_string((long long)(predicted * 0.9)));
        EXPECT_EQ(below.status, 2) << below.err;
        EXPECT_NE(below.err.find("allowed by --max-memory"), std::string::npos) << below.err;
        EXPECT_FALSE(fs::exists(p(out)));
        EXPECT_EQ(temporaryFilesIn(dir), 0);
    }
}

// Effective resolution is not what a conversion costs: a field of ~1300 kept
// details at 2049^3 and at 16384^3 (sampled top down, never dense) converts to
// every format within 512 MB; the outputs open in VTK with the expected counts.
TEST_F(MemoryFixture, SparseFieldsAtHugeResolutionConvertToEveryFormatIn512M) {
    for (const std::string n : {"2049", "16384"}) {
        SCOPED_TRACE(n);
        const std::string field = p("g" + n + ".wlt.h5");
        const RunResult s = runWavamr("sample gaussian --n " + n + " --eps 3e-3 -o " + field + " --json");
        ASSERT_EQ(s.status, 0) << s.err;
        const json sj = json::parse(s.out);
        EXPECT_GT(sj["details_kept"].get<long long>(), 500);
        EXPECT_LT(sj["details_kept"].get<long long>(), 5000);
        for (const std::string out : {"out.vtu", "out.vtk", "out.vtkhdf", "out.hdf5", "out.vdb", "out.htg"}) {
            SCOPED_TRACE(out);
            const RunResult r = runWavamr("convert " + field + " -o " + p(out) + " --max-memory 512M --json");
            ASSERT_EQ(r.status, 0) << r.err;
            const json j = json::parse(r.out);
            EXPECT_LT(j["peak_rss_bytes"].get<long long>(), 512LL << 20);
            EXPECT_LT(j["predicted_peak_bytes"].get<long long>(), 512LL << 20);
            EXPECT_TRUE(fs::exists(p(out)));
            if (out == "out.vtu") {
                // VTK's own reader: the cell count the tool reports, and values within the field's range.
                const std::string py = "/usr/bin/python3 -c \"from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader as R\n"
                                       "r=R(); r.SetFileName('" + p(out) + "'); r.Update(); g=r.GetOutput()\n"
                                       "assert g.GetNumberOfCells()==" + std::to_string(j["cells"].get<long long>()) + ", g.GetNumberOfCells()\n"
                                       "lo,hi=g.GetPointData().GetArray(0).GetRange(); assert -0.01<=lo and hi<=1.01, (lo,hi)\"";
                EXPECT_EQ(std::system(py.c_str()), 0) << py;
            }
            fs::remove(p(out));
        }
    }
}

// Solver output at level 7 (2048^3 effective) around a small sphere converts to
// the block/octree formats within 1 GB.
TEST_F(MemoryFixture, SyntheticWabbitLevel7ConvertsToChomboVdbAndHtgIn1G) {
    const std::string src = p("shell.h5");
    const RunResult g = runWavamr("sample wabbit-shell --level 7 --bs 16 --radius 0.02 --width 0.002 -o " + src + " --json");
    ASSERT_EQ(g.status, 0) << g.err;
    EXPECT_GT(json::parse(g.out)["blocks"].get<long long>(), 100);
    for (const std::string out : {"out.hdf5", "out.vdb", "out.htg"}) {
        SCOPED_TRACE(out);
        const RunResult r = runWavamr("convert " + src + " -o " + p(out) + " --max-memory 1G --json");
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        EXPECT_EQ(j["input_kind"], "wabbit");
        EXPECT_LT(j["peak_rss_bytes"].get<long long>(), 1LL << 30);
        fs::remove(p(out));
    }
}

// --max-level: no leaf finer than the level, node values those of the partial
// inverse (decode --level L) at the nodes; WABBIT blocks finer than it re-adapt.
TEST_F(MemoryFixture, MaxLevelKeepsTheCoarseLevelsExactly) {
    ASSERT_EQ(runWavamr("sample hydrogen --n 65 -o " + p("c.wlt.h5") + " --eps 1e-4").status, 0);
    const RunResult full = runWavamr("convert " + p("c.wlt.h5") + " -o " + p("full.vtu") + " --json");
    ASSERT_EQ(full.status, 0) << full.err;
    const int L = 3;
    const RunResult r = runWavamr("convert " + p("c.wlt.h5") + " -o " + p("l.vtu") + " --max-level " + std::to_string(L) + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json jf = json::parse(full.out), j = json::parse(r.out);
    EXPECT_EQ(j["max_level"], L);
    const auto perLevel = j["leaf_cells_per_level"].get<std::vector<long long>>();
    for (std::size_t l = std::size_t(L) + 1; l < perLevel.size(); ++l) EXPECT_EQ(perLevel[l], 0) << "level " << l;
    EXPECT_LT(j["amr_nodes"].get<long long>(), jf["amr_nodes"].get<long long>());
    ASSERT_EQ(runWavamr("decode " + p("c.wlt.h5") + " --level " + std::to_string(L) + " -o " + p("l.npy") + " --dtype float64").status, 0);
    // Every node lies on the level-L grid and carries decode --level L's value there.
    const std::string py = "/usr/bin/python3 -c \"import numpy as np\n"
                           "from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader as R\n"
                           "from vtkmodules.util.numpy_support import vtk_to_numpy as v2n\n"
                           "r=R(); r.SetFileName('" + p("l.vtu") + "'); r.Update(); g=r.GetOutput()\n"
                           "P=v2n(g.GetPoints().GetData()); V=v2n(g.GetPointData().GetArray(0)); D=np.load('" + p("l.npy") + "')\n"
                           "lo=P.min(0); s=(P.max(0)-lo)/(np.array(D.shape[::-1])-1); I=np.rint((P-lo)/s).astype(int)\n"
                           "assert np.abs(lo+I*s-P).max()<1e-9*np.abs(P).max()\n"
                           "err=np.abs(D[I[:,2],I[:,1],I[:,0]]-V).max(); assert err<1e-12, err; print('max-level ok', len(V), err)\"";
    EXPECT_EQ(std::system(py.c_str()), 0) << py;
    // WABBIT input: blocks finer than the level re-adapt (the tree is completed).
    const std::string w = p("w.h5");
    ASSERT_EQ(std::system(("/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/io/make_wabbit.py " + w + " 3 new 0 full").c_str()), 0);
    const RunResult rw = runWavamr("convert " + w + " -o " + p("w.vtu") + " --max-level 2 --json");
    ASSERT_EQ(rw.status, 0) << rw.err;
    const auto wl = json::parse(rw.out)["leaf_cells_per_level"].get<std::vector<long long>>();
    for (std::size_t l = 3; l < wl.size(); ++l) EXPECT_EQ(wl[l], 0) << "level " << l;
    EXPECT_EQ(runWavamr("convert " + p("c.wlt.h5") + " -o " + p("x.vtu") + " --max-level -1").status, 2);
}

// render --max-level: the AMR method renders the truncated field: the tree
// convert --max-level builds (as many leaves), fewer leaves than the full one,
// and another image.
TEST_F(MemoryFixture, RenderMaxLevelRendersTheTruncatedField) {
    ASSERT_EQ(runWavamr("sample hydrogen --n 65 -o " + p("c.wlt.h5") + " --eps 1e-4").status, 0);
    const RunResult full = runWavamr("render " + p("c.wlt.h5") + " --method amr --size 64x64 -o " + p("full.png") + " --json");
    ASSERT_EQ(full.status, 0) << full.err;
    const RunResult cut = runWavamr("render " + p("c.wlt.h5") + " --method amr --max-level 2 --size 64x64 -o " + p("cut.png") + " --json");
    ASSERT_EQ(cut.status, 0) << cut.err;
    EXPECT_LT(json::parse(cut.out)["leaves"].get<long long>(), json::parse(full.out)["leaves"].get<long long>());
    // The same truncation through convert: its tree has as many leaves as the renderer's.
    const RunResult conv = runWavamr("convert " + p("c.wlt.h5") + " --max-level 2 -o " + p("cut.vtu") + " --json");
    ASSERT_EQ(conv.status, 0) << conv.err;
    EXPECT_EQ(json::parse(conv.out)["tree_leaf_cells"], json::parse(cut.out)["leaves"]);
    const RunResult cmp = runWavamr("compare " + p("full.png") + " " + p("cut.png") + " --json");
    ASSERT_EQ(cmp.status, 0) << cmp.err;
    EXPECT_FALSE(json::parse(cmp.out)["identical"].get<bool>()) << "a coarser field gives another image";
}
