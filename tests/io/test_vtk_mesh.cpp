// writeVtkMesh: VTK's own C++ readers get back exactly the arrays written, for
// every compression, 32- and 64-bit ids, and both file kinds.
#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <csignal>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/error.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {

CellMesh sampleMesh(LeafCells cells) {
    const std::array<int, 3> n{40, 33, 21};
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) v[t++] = std::tanh((k - 8 - 3 * std::sin(i * 0.3)) * 0.8) + 0.01 * j;
    EncodeOptions o;
    o.eps = 1e-3;
    WaveletField f = encode(v.data(), n, o);
    f.name = "temperature";
    const AmrTree tree = completeByBisection(f);
    const AmrNodes nodes = amrNodes(tree);
    MeshOptions mo;
    mo.cells = cells;
    return buildCellMesh(tree, nodes, nodeValues(nodes, f), f, mo);
}

vtkSmartPointer<vtkUnstructuredGrid> readBack(const std::string& path) {
    if (path.size() > 4 && path.substr(path.size() - 4) == ".vtu") {
        vtkNew<vtkXMLUnstructuredGridReader> r;
        r->SetFileName(path.c_str());
        r->Update();
        return r->GetOutput();
    }
    vtkNew<vtkUnstructuredGridReader> r;
    r->SetFileName(path.c_str());
    r->Update();
    return r->GetOutput();
}

void expectSame(const CellMesh& m, vtkUnstructuredGrid* g, const std::string& what) {
    ASSERT_NE(g, nullptr) << what;
    ASSERT_EQ(g->GetNumberOfPoints(), m.nodeCount()) << what;
    ASSERT_EQ(g->GetNumberOfCells(), m.cellCount()) << what;
    vtkDataArray* pts = g->GetPoints()->GetData();
    for (std::int64_t i = 0; i < m.nodeCount(); ++i)
        for (int a = 0; a < 3; ++a) ASSERT_EQ(float(pts->GetComponent(i, a)), m.points[std::size_t(3 * i + a)]) << what;
    vtkDataArray* u = g->GetPointData()->GetArray(m.fieldName.c_str());
    ASSERT_NE(u, nullptr) << what;
    vtkDataArray* pl = g->GetPointData()->GetArray("level");
    vtkDataArray* cl = g->GetCellData()->GetArray("level");
    ASSERT_TRUE(pl && cl) << what;
    EXPECT_EQ(pl->GetDataType(), VTK_UNSIGNED_CHAR);
    for (std::int64_t i = 0; i < m.nodeCount(); ++i) {
        ASSERT_EQ(u->GetTuple1(i), m.values[std::size_t(i)]) << what;
        ASSERT_EQ(pl->GetTuple1(i), m.nodeLevel[std::size_t(i)]) << what;
    }
    vtkCellArray* cells = g->GetCells();
    vtkNew<vtkIdList> ids;
    for (std::int64_t c = 0; c < m.cellCount(); ++c) {
        ASSERT_EQ(g->GetCellType(c), int(m.cellType)) << what;
        ASSERT_EQ(cl->GetTuple1(c), m.cellLevel[std::size_t(c)]) << what;
        cells->GetCellAtId(c, ids);
        ASSERT_EQ(ids->GetNumberOfIds(), m.nodesPerCell);
        for (int k = 0; k < m.nodesPerCell; ++k) {
            const long long want = m.wideIds() ? m.conn64[std::size_t(c * m.nodesPerCell + k)]
                                               : m.conn32[std::size_t(c * m.nodesPerCell + k)];
            ASSERT_EQ(ids->GetId(k), want) << what << " cell " << c;
        }
    }
}

struct VtkMeshTest : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_vtkmesh_" + std::to_string(::getpid()));
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    int files() const {
        int n = 0;
        for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
        return n;
    }
};

}  // namespace

TEST_F(VtkMeshTest, EveryCompressionAndFileKindRoundTrips) {
    for (LeafCells cells : {LeafCells::SixTetra, LeafCells::Box}) {
        const CellMesh m = sampleMesh(cells);
        ASSERT_FALSE(m.wideIds());
        for (VtkCompression c : {VtkCompression::Zlib, VtkCompression::Lz4, VtkCompression::None})
            for (int level : {1, 0, 9}) {
                VtkWriteOptions o;
                o.compression = c;
                o.compressionLevel = level;
                const std::string path = (dir / "m.vtu").string();
                writeVtkMesh(path, m, o);
                expectSame(m, readBack(path), std::string("vtu ") + vtkCompressionName(c) + " level " + std::to_string(level));
            }
        const std::string path = (dir / "m.vtk").string();
        writeVtkMesh(path, m);
        expectSame(m, readBack(path), "legacy vtk");
    }
}

// The 64-bit id path (meshes past 2^31 nodes or connectivity entries), forced
// on a small mesh: same arrays back, Int64 connectivity in the file.
TEST_F(VtkMeshTest, WideIdsRoundTrip) {
    CellMesh m = sampleMesh(LeafCells::SixTetra);
    m.conn64.assign(m.conn32.begin(), m.conn32.end());
    m.conn32.clear();
    ASSERT_TRUE(m.wideIds());
    const std::string vtu = (dir / "w.vtu").string(), vtk = (dir / "w.vtk").string();
    writeVtkMesh(vtu, m);
    writeVtkMesh(vtk, m);
    expectSame(m, readBack(vtu), "wide vtu");
    expectSame(m, readBack(vtk), "wide vtk");
    std::ifstream f(vtu);
    std::string head(4096, '\0');
    f.read(&head[0], 4096);
    EXPECT_NE(head.find("type=\"Int64\" Name=\"connectivity\""), std::string::npos);
}

TEST_F(VtkMeshTest, RefusesBadPathsAndBrokenMeshesWithoutLeavingFiles) {
    const CellMesh m = sampleMesh(LeafCells::Box);
    EXPECT_THROW(writeVtkMesh((dir / "m.vtp").string(), m), InputError);
    EXPECT_THROW(writeVtkMesh((dir / "no/such/m.vtu").string(), m), InputError);
    CellMesh broken = m;
    broken.conn32.pop_back();
    EXPECT_THROW(writeVtkMesh((dir / "m.vtu").string(), broken), RuntimeError);
    EXPECT_EQ(files(), 0);
    EXPECT_TRUE(isVtkMeshPath("a/B.VTU"));
    EXPECT_FALSE(isVtkMeshPath("a.vtp"));
    EXPECT_THROW(parseVtkCompression("gzip"), InputError);
}

// The legacy writer's last buffered bytes (VTK flushed them when it deleted its
// stream, unchecked): a file-size limit 100 bytes short of the file makes only
// that last flush fail; the write must fail, naming the file and the cause,
// and leave nothing (RLIMIT_FSIZE with SIGXFSZ ignored: EFBIG, as a full disk).
TEST(VtkMeshWriter, LegacyLastFlushFailureIsAnError) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_vtkflush_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const CellMesh m = sampleMesh(LeafCells::Box);
    const std::string path = (dir / "m.vtk").string();
    writeVtkMesh(path, m);
    const auto size = fs::file_size(path);
    ASSERT_GT(size, 20000u);
    fs::remove(path);
    for (const std::uintmax_t limit : {size - 100, size - 1, size / 2}) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            const rlimit lim{rlim_t(limit), rlim_t(limit)};
            ::setrlimit(RLIMIT_FSIZE, &lim);
            ::signal(SIGXFSZ, SIG_IGN);
            int rc = 3;
            try {
                writeVtkMesh(path, m);
            } catch (const RuntimeError& e) {
                const std::string msg = e.what();
                rc = msg.find(path) != std::string::npos && msg.find("File too large") != std::string::npos ? 0 : 4;
                if (rc) std::fprintf(stderr, "message: %s\n", msg.c_str());
            } catch (...) {
                rc = 5;
            }
            ::_exit(rc);
        }
        int status = 0;
        ::waitpid(pid, &status, 0);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "limit " << limit << " of " << size << ": status " << status;
        EXPECT_FALSE(fs::exists(path));
        EXPECT_TRUE(fs::is_empty(dir)) << "a temporary was left";
    }
    // Without the limit the same write succeeds, to the same size.
    writeVtkMesh(path, m);
    EXPECT_EQ(fs::file_size(path), size);
    fs::remove_all(dir);
}
