// `wavamr check`: figures of files written by VTK's own writers, and exit
// status 2 with a message naming the file for anything that is not a
// tetrahedral unstructured grid.
#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../converter/cli_test_util.h"
#include "tetra_test_util.h"
#include "wavamr/io/vtk_read_mesh.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace wavamr;

namespace {

/// Writes a CellMesh with VTK's own writers (.vtu XML or legacy .vtk by extension).
void writeWithVtk(const std::string& path, const CellMesh& m, int vtkType = -1) {
    vtkNew<vtkUnstructuredGrid> g;
    vtkNew<vtkPoints> pts;
    const std::int64_t n = std::int64_t(m.points.size() / 3);
    pts->SetNumberOfPoints(n);
    for (std::int64_t i = 0; i < n; ++i) pts->SetPoint(i, m.points[std::size_t(3 * i)], m.points[std::size_t(3 * i + 1)], m.points[std::size_t(3 * i + 2)]);
    g->SetPoints(pts);
    const int npc = m.nodesPerCell;
    const std::int64_t cells = std::int64_t(m.conn32.size()) / npc;
    g->Allocate(cells);
    for (std::int64_t c = 0; c < cells; ++c) {
        vtkIdType ids[8];
        for (int k = 0; k < npc; ++k) ids[k] = m.conn32[std::size_t(c * npc + k)];
        g->InsertNextCell(vtkType >= 0 ? vtkType : int(m.cellType), npc, ids);
    }
    vtkNew<vtkDoubleArray> u;
    u->SetName("u");
    for (std::int64_t i = 0; i < n; ++i) u->InsertNextValue(m.values.empty() ? 0.0 : m.values[std::size_t(i)]);
    g->GetPointData()->AddArray(u);
    if (path.size() > 4 && path.substr(path.size() - 4) == ".vtk") {
        vtkNew<vtkUnstructuredGridWriter> w;
        w->SetFileName(path.c_str());
        w->SetInputData(g);
        w->SetFileTypeToBinary();
        ASSERT_EQ(w->Write(), 1);
    } else {
        vtkNew<vtkXMLUnstructuredGridWriter> w;
        w->SetFileName(path.c_str());
        w->SetInputData(g);
        ASSERT_EQ(w->Write(), 1);
    }
}

CellMesh fiveSplitCube() {
    CellMesh m;
    m.cellType = CellType::Tetra;
    m.nodesPerCell = 4;
    for (int v = 0; v < 8; ++v) m.points.insert(m.points.end(), {float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)});
    m.values.assign(8, 1.0);
    // positively oriented five-split, central {0,3,5,6}
    m.conn32 = {0, 3, 5, 6, 1, 0, 5, 3, 2, 0, 3, 6, 4, 0, 6, 5, 7, 3, 6, 5};
    for (int c = 0; c < 5; ++c) {
        const float* p[4];
        for (int k = 0; k < 4; ++k) p[k] = &m.points[std::size_t(3 * m.conn32[std::size_t(4 * c + k)])];
        double d[3][3];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) d[k][a] = p[k + 1][a] - p[0][a];
        const double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) - d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                           d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
        if (det < 0) std::swap(m.conn32[std::size_t(4 * c + 2)], m.conn32[std::size_t(4 * c + 3)]);
    }
    m.cellLevel.assign(5, 0);
    return m;
}

struct CheckCli : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_check_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }
};

}  // namespace

TEST_F(CheckCli, ReportsTheFiguresOfAConformingCube) {
    writeWithVtk(p("cube.vtu"), fiveSplitCube());
    const RunResult r = runWavamr("check " + p("cube.vtu") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* key : {"cells", "points", "unmatched_interior_faces", "inverted", "volume", "domain_volume", "min_dihedral_deg",
                            "max_aspect", "conforming", "boundary_faces"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["cells"], 5);
    EXPECT_EQ(j["points"], 8);
    EXPECT_EQ(j["unmatched_interior_faces"], 0);
    EXPECT_EQ(j["boundary_faces"], 12);
    EXPECT_EQ(j["inverted"], 0);
    EXPECT_NEAR(j["volume"].get<double>(), 1.0, 1e-12);
    EXPECT_NEAR(j["domain_volume"].get<double>(), 1.0, 1e-12);
    EXPECT_NEAR(j["min_dihedral_deg"].get<double>(), 54.7356103, 1e-6);
    EXPECT_TRUE(j["conforming"].get<bool>());
    // The legacy format reads the same.
    writeWithVtk(p("cube.vtk"), fiveSplitCube());
    const RunResult l = runWavamr("check " + p("cube.vtk") + " --json");
    ASSERT_EQ(l.status, 0) << l.err;
    EXPECT_EQ(json::parse(l.out)["faces"], j["faces"]);
    // Plain text output names the same keys.
    const RunResult t = runWavamr("check " + p("cube.vtu"));
    ASSERT_EQ(t.status, 0);
    EXPECT_NE(t.out.find("unmatched_interior_faces: 0"), std::string::npos) << t.out;
}

TEST_F(CheckCli, FindsTheCracksOfTheSixTetraSplitAndNoneInTheConformingOne) {
    const GridHierarchy g({17, 17, 17}, {false, false, false}, 2);
    const WaveletField f = amrtest::randomField(g, 0.006, 3);
    const tetratest::Pipeline pl = tetratest::pipeline(f);
    writeWithVtk(p("six.vtu"), tetratest::sixTetra(pl, f));
    writeWithVtk(p("conf.vtu"), tetratest::conforming(pl, f));
    const RunResult six = runWavamr("check " + p("six.vtu") + " --json");
    ASSERT_EQ(six.status, 0) << six.err;
    const json js = json::parse(six.out);
    EXPECT_GT(js["unmatched_interior_faces"].get<long long>(), 0);
    EXPECT_FALSE(js["conforming"].get<bool>());
    EXPECT_EQ(js["inverted"], 0);
    const RunResult conf1 = runWavamr("check " + p("conf.vtu") + " --json --threads 1");
    const RunResult conf2 = runWavamr("check " + p("conf.vtu") + " --json --threads 2");
    ASSERT_EQ(conf1.status, 0) << conf1.err;
    json j1 = json::parse(conf1.out), j2 = json::parse(conf2.out);
    EXPECT_EQ(j1["unmatched_interior_faces"], 0);
    EXPECT_TRUE(j1["conforming"].get<bool>());
    EXPECT_NEAR(j1["volume"].get<double>(), 16.0 * 16 * 16, 1e-6);
    for (const char* k : {"seconds", "seconds_read", "seconds_check", "peak_rss_bytes"}) {
        j1.erase(k);
        j2.erase(k);
    }
    EXPECT_EQ(j1, j2);
}

TEST_F(CheckCli, RejectsWhatIsNotATetrahedralUnstructuredGrid) {
    // Image data (XML).
    {
        vtkNew<vtkImageData> img;
        img->SetDimensions(3, 3, 3);
        img->AllocateScalars(VTK_FLOAT, 1);
        vtkNew<vtkXMLImageDataWriter> w;
        w->SetFileName(p("img.vti").c_str());
        w->SetInputData(img);
        ASSERT_EQ(w->Write(), 1);
    }
    RunResult r = runWavamr("check " + p("img.vti"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(p("img.vti")), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ImageData"), std::string::npos) << r.err;
    // Even named .vtu.
    fs::copy_file(p("img.vti"), p("img.vtu"));
    r = runWavamr("check " + p("img.vtu"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("not an unstructured grid"), std::string::npos) << r.err;
    // Legacy poly data.
    {
        vtkNew<vtkPolyData> pd;
        vtkNew<vtkPoints> pts;
        pts->InsertNextPoint(0, 0, 0);
        pd->SetPoints(pts);
        vtkNew<vtkPolyDataWriter> w;
        w->SetFileName(p("poly.vtk").c_str());
        w->SetInputData(pd);
        ASSERT_EQ(w->Write(), 1);
    }
    r = runWavamr("check " + p("poly.vtk"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("poly"), std::string::npos) << r.err;
    // Hexahedra, and voxels: not tetrahedra.
    CellMesh hex;
    hex.cellType = CellType::Voxel;
    hex.nodesPerCell = 8;
    for (int v = 0; v < 8; ++v) hex.points.insert(hex.points.end(), {float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)});
    hex.conn32 = {0, 1, 2, 3, 4, 5, 6, 7};
    writeWithVtk(p("vox.vtu"), hex);
    r = runWavamr("check " + p("vox.vtu"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("VTK_TETRA cells are required"), std::string::npos) << r.err;
    writeWithVtk(p("hex.vtu"), hex, 12 /* VTK_HEXAHEDRON */);
    r = runWavamr("check " + p("hex.vtu"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("Hexahedron"), std::string::npos) << r.err;
    // Not a VTK file at all, a truncated one, a missing one.
    { std::ofstream(p("junk.vtu")) << "this is not a mesh\n"; }
    r = runWavamr("check " + p("junk.vtu"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("not a VTK file"), std::string::npos) << r.err;
    writeWithVtk(p("cube.vtu"), fiveSplitCube());
    {
        std::string bytes;
        std::ifstream in(p("cube.vtu"), std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
        std::ofstream(p("cut.vtu"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    r = runWavamr("check " + p("cut.vtu"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.err.find(p("cut.vtu")), std::string::npos) << r.err;
    r = runWavamr("check " + p("missing.vtu"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("missing.vtu"), std::string::npos) << r.err;
}

TEST_F(CheckCli, TriangleMeshesWhenAsked) {
    const GridHierarchy g({33, 20, 1}, {false, false, false}, 2);
    const WaveletField f = amrtest::randomField(g, 0.03, 2);
    const tetratest::Pipeline pl = tetratest::pipeline(f);
    writeWithVtk(p("tri.vtu"), tetratest::conforming(pl, f));
    EXPECT_EQ(runWavamr("check " + p("tri.vtu")).status, 2);  // tetrahedra by default
    const RunResult r = runWavamr("check " + p("tri.vtu") + " --cells triangle --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_TRUE(j["conforming"].get<bool>());
    EXPECT_TRUE(j.contains("min_angle_deg"));
}

TEST(VtkReadMesh, RoundTripsPointsCellsAndValues) {
    const fs::path d = fs::temp_directory_path() / ("wavamr_readmesh_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const CellMesh m = fiveSplitCube();
    writeWithVtk((d / "c.vtu").string(), m);
    const CellMesh r = readVtkMesh((d / "c.vtu").string());
    EXPECT_EQ(r.cellType, CellType::Tetra);
    EXPECT_EQ(r.points, m.points);
    EXPECT_EQ(r.conn32, m.conn32);
    EXPECT_EQ(r.values, m.values);
    EXPECT_EQ(r.fieldName, "u");
    fs::remove_all(d);
}
