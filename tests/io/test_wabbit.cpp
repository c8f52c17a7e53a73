#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "test_env.h"
#include "wavamr/error.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/tree.h"
#include "wavamr/io/wabbit.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Appends the shared solver files (../shared/data/wabbit), when that folder is there.
void addSharedSolverFiles(std::vector<std::string>& files) {
    const fs::path folder = fs::path(wavamr::test::sharedData()) / "wabbit";
    if (fs::is_directory(folder))
        for (const auto& e : fs::directory_iterator(folder))
            if (e.path().extension() == ".h5") files.push_back(e.path().string());
}

double f(double x, double y, double z) { return std::sin(2 * M_PI * x) * std::cos(2 * M_PI * y) + z * z + 0.25 * x; }

struct Wabbit : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() / ("wavamr_wabbit_" + std::to_string(::getpid()));
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string make(int dim, const std::string& version, int ghosts, const std::string& mode) {
        const std::string src = wavamr::test::sourceDir();
        const std::string out = (dir / ("w" + std::to_string(dim) + version + std::to_string(ghosts) + mode + "_000000000100.h5")).string();
        const std::string cmd = "/usr/bin/python3 " + src + "/tests/io/make_wabbit.py " + out + " " + std::to_string(dim) + " " + version +
                                " " + std::to_string(ghosts) + " " + mode;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        return out;
    }
};
}  // namespace

TEST_F(Wabbit, BlocksArePlacedAndValuesMatchTheSampledFunction) {
    for (int dim : {2, 3})
        for (const std::string version : {"new", "old"})
            for (int ghosts : {0, 2}) {
                const std::string path = make(dim, version, ghosts, "full");
                ASSERT_TRUE(isWabbitFile(path));
                const WabbitData d = readWabbit({path});
                SCOPED_TRACE(path);
                EXPECT_EQ(d.dim, dim);
                EXPECT_EQ(d.ghosts, ghosts);
                EXPECT_EQ(d.bs[0], 8);
                EXPECT_EQ(d.maxLevel, 2);
                EXPECT_EQ(d.minLevel, 1);
                EXPECT_EQ(d.fineCells[0], 32);
                EXPECT_FALSE(d.pruned);
                EXPECT_EQ(d.fieldNames.front(), "w" + std::to_string(dim) + version + std::to_string(ghosts) + "full");
                EXPECT_EQ(d.sharedNodeMismatch, 0.0);
                EXPECT_EQ(int(d.blocks.size()), (1 << dim) - 1 + (1 << dim));
                const double h = 1.0 / 32;
                const int nz = dim == 3 ? 9 : 1;
                for (std::size_t b = 0; b < d.blocks.size(); ++b) {
                    const WabbitBlock& B = d.blocks[b];
                    EXPECT_EQ(B.stride, 1 << (2 - B.level));
                    for (int a = 0; a < dim; ++a) EXPECT_EQ(B.lower[std::size_t(a)], B.index[std::size_t(a)] * 8 * B.stride);
                    for (int z = 0; z < nz; ++z)
                        for (int y = 0; y < 9; ++y)
                            for (int x = 0; x < 9; ++x) {
                                const double X = (B.lower[0] + x * B.stride) * h, Y = (B.lower[1] + y * B.stride) * h,
                                             Z = dim == 3 ? (B.lower[2] + z * B.stride) * h : 0.0;
                                EXPECT_NEAR(d.values[0][std::size_t(b * d.nodesPerBlock() + x + 9 * (y + 9 * z))], f(X, Y, Z), 1e-13);
                            }
                }
                // On the fine grid: exact where the finest blocks are, and at every
                // coarse block's own nodes; prolongated (close) in between.
                const Volume v = wabbitToVolume(d);
                EXPECT_EQ(v.dims[0], 33);
                double errFine = 0, errBetween = 0;
                for (int k = 0; k < v.dims[2]; ++k)
                    for (int j = 0; j < v.dims[1]; ++j)
                        for (int i = 0; i < v.dims[0]; ++i) {
                            const double e = std::abs(v.at(i, j, k) - f(i * h, j * h, dim == 3 ? k * h : 0.0));
                            const bool fineRegion = i >= 16 && j <= 16 && k <= 16;  // the split block
                            const bool coarseNode = i % 2 == 0 && j % 2 == 0 && k % 2 == 0;
                            if (fineRegion || coarseNode) errFine = std::max(errFine, e);
                            else errBetween = std::max(errBetween, e);
                        }
                EXPECT_LT(errFine, 1e-14);
                EXPECT_GT(errBetween, 0.0);
                EXPECT_LT(errBetween, 2e-3);  // order-4 interpolation at h = 1/16
            }
}

TEST_F(Wabbit, PrunedTreesLeaveEmptySpace) {
    const WabbitData d = readWabbit({make(2, "new", 0, "pruned")});
    EXPECT_TRUE(d.pruned);
    std::vector<std::uint8_t> covered;
    const Volume v = wabbitToVolume(d, 0, &covered);
    // The level-1 block at (0, 1) is missing: the interior of [0, 0.5) x (0.5, 1] is empty.
    EXPECT_EQ(covered[std::size_t(4 + 33 * 24)], 0);
    EXPECT_EQ(v.at(4, 24, 0), 0.0);
    EXPECT_EQ(covered[std::size_t(24 + 33 * 4)], 1);
}

TEST_F(Wabbit, SeveralFilesOfOneGridAreComponents) {
    const std::string a = make(3, "new", 0, "full");
    const std::string b = make(3, "new", 2, "full");  // same grid, stored with ghosts
    const WabbitData d = readWabbit({a, b});
    ASSERT_EQ(d.values.size(), 2u);
    EXPECT_EQ(d.values[0], d.values[1]);
    EXPECT_THROW(readWabbit({a, make(3, "new", 0, "pruned")}), InputError);
}

TEST_F(Wabbit, BadFilesNameTheDatasetAndTheBlock) {
    struct Case {
        std::string mode, needle;
    };
    for (const Case& c : {Case{"overlap", "overlapping blocks: block"}, Case{"outside", "outside the domain"},
                          Case{"badshape", "dataset 'blocks'"}, Case{"badorigin", "dataset 'coords_origin': block 1"}}) {
        const std::string path = make(3, "new", 0, c.mode);
        try {
            readWabbit({path});
            ADD_FAILURE() << c.mode << ": no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(c.needle), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
}

TEST_F(Wabbit, BlocksThatDisagreeOnSharedNodesAreReportedWithTheLargestDifference) {
    const WabbitData d = readWabbit({make(3, "new", 0, "mismatch")});
    EXPECT_NEAR(d.sharedNodeMismatch, 0.5, 1e-12);
    EXPECT_NE(d.sharedNodeMismatchAt.find("block 1"), std::string::npos) << d.sharedNodeMismatchAt;
}

TEST_F(Wabbit, RealSolverFilesReadWithConsistentSharedNodes) {
    const fs::path folder = fs::path(wavamr::test::sharedData()) / "wabbit";
    if (!fs::is_directory(folder)) GTEST_SKIP() << "no ../shared/data/wabbit folder; the synthetic files above cover the same code";
    int n = 0;
    for (const auto& e : fs::directory_iterator(folder)) {
        if (e.path().extension() != ".h5") continue;
        const WabbitData d = readWabbit({e.path().string()});
        EXPECT_EQ(d.sharedNodeMismatch, 0.0) << e.path() << " " << d.sharedNodeMismatchAt;
        EXPECT_FALSE(d.pruned) << e.path();
        const Volume v = wabbitToVolume(d);
        // Every finest-level block's nodes appear unchanged on the fine grid.
        for (std::size_t b = 0; b < d.blocks.size(); ++b) {
            if (d.blocks[b].level != d.maxLevel) continue;
            const WabbitBlock& B = d.blocks[b];
            const int nx = d.bs[0] + 1, ny = d.bs[1] + 1;
            const int mid[3] = {nx / 2, ny / 2, d.dim == 3 ? (d.bs[2] + 1) / 2 : 0};
            EXPECT_EQ(v.at(B.lower[0] + mid[0], B.lower[1] + mid[1], B.lower[2] + mid[2]),
                      d.values[0][std::size_t(b * d.nodesPerBlock() + mid[0] + nx * (mid[1] + ny * mid[2]))]);
        }
        ++n;
    }
    EXPECT_EQ(n, 5);
}

// Converted like a wavamr field: the blocks' cells are the leaves and the node
// values are the blocks' data, exactly (library and real VTK reader).
TEST_F(Wabbit, ConvertedMeshesCarryTheBlockValuesExactly) {
    std::vector<std::string> files = {make(3, "new", 0, "full"), make(2, "old", 2, "full"), make(3, "new", 0, "pruned")};
    addSharedSolverFiles(files);
    for (const std::string& path : files) {
        SCOPED_TRACE(path);
        const WabbitData d = readWabbit({path});
        const WaveletField f = wabbitField(d);
        const AmrTree t = wabbitTree(d, f.grid);
        std::int64_t cells = 0;
        for (const auto& b : d.blocks) cells += std::int64_t(d.bs[0]) * (d.dim > 1 ? d.bs[1] : 1) * (d.dim > 2 ? d.bs[2] : 1), (void)b;
        EXPECT_EQ(t.leafCount(), cells);
        const AmrNodes nodes = amrNodes(t);
        const std::vector<double> fromField = nodeValues(nodes, f);
        const std::vector<double> fromBlocks = wabbitNodeValues(d, nodes);
        double worst = 0;
        for (std::size_t i = 0; i < fromField.size(); ++i) worst = std::max(worst, std::abs(fromField[i] - fromBlocks[i]));
        EXPECT_LT(worst, 1e-12);
        const std::string vtu = (dir / "conv.vtu").string();
        const std::string cmd = wavamr::test::binary() + " convert " + path + " -o " + vtu + " --cells voxel > /dev/null";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        const std::string check = "/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/interop/wabbit_check.py " + path + " " + vtu;
        EXPECT_EQ(std::system(check.c_str()), 0) << check;
    }
}

// A time series: one output per step and a ParaView collection with the
// solver's times; each listed file opens in VTK.
TEST_F(Wabbit, TimeSeriesWritesOneFilePerStepAndAPvdCollection) {
    std::vector<std::string> steps;
    for (int s : {100, 250}) {
        const std::string out = (dir / ("phi_" + std::string(s == 100 ? "000000000100" : "000000000250") + ".h5")).string();
        const std::string cmd = "/usr/bin/python3 " + wavamr::test::sourceDir() + "/tests/io/make_wabbit.py " + out + " 3 new 0 full " +
                                std::to_string(s / 100.0);
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        steps.push_back(out);
    }
    const std::string out = (dir / "series.vtu").string();
    const std::string cmd = wavamr::test::binary() + " convert " + steps[0] + " " + steps[1] + " -o " + out + " --json > " + (dir / "s.json").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string py = "/usr/bin/python3 -c \"import xml.etree.ElementTree as E, os, sys\n"
                           "from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader\n"
                           "d='" + dir.string() + "'\nr=E.parse(os.path.join(d,'series.pvd')).getroot()\n"
                           "ds=r.find('Collection').findall('DataSet')\n"
                           "assert [float(x.get('timestep')) for x in ds]==[1.0,2.5], [x.get('timestep') for x in ds]\n"
                           "for x in ds:\n  g=vtkXMLUnstructuredGridReader(); g.SetFileName(os.path.join(d,x.get('file'))); g.Update()\n"
                           "  assert g.GetOutput().GetNumberOfCells()>0\nprint('pvd ok')\"";
    EXPECT_EQ(std::system(py.c_str()), 0) << py;
    EXPECT_TRUE(fs::exists(dir / "series_000000000100.vtu"));
    EXPECT_TRUE(fs::exists(dir / "series_000000000250.vtu"));
}

// The block-by-block field equals the dense oracle (the whole fine grid laid
// out, transformed and masked): the same coarse values, kept points and
// details, bit for bit; scale and range come from the block nodes.
TEST_F(Wabbit, SparseFieldEqualsTheDenseOracleBitForBit) {
    std::vector<std::string> files;
    for (int dim : {2, 3})
        for (const std::string mode : {"full", "pruned", "mismatch", "periodic", "ungraded"}) files.push_back(make(dim, "new", 0, mode));
    files.push_back(make(3, "old", 2, "full"));
    addSharedSolverFiles(files);
    for (const std::string& path : files) {
        SCOPED_TRACE(path);
        const WabbitData d = readWabbit({path});
        const WaveletField sparse = wabbitField(d);
        const WaveletField dense = wabbitFieldDense(d);
        ASSERT_TRUE(sameGrid(sparse.grid, dense.grid));
        ASSERT_EQ(sparse.coarse.size(), dense.coarse.size());
        for (std::size_t k = 0; k < dense.coarse.size(); ++k) ASSERT_EQ(sparse.coarse[k], dense.coarse[k]) << "coarse " << k;
        EXPECT_EQ(sparse.groupOffset, dense.groupOffset);
        ASSERT_EQ(sparse.index, dense.index);
        std::int64_t differ = 0;
        for (std::size_t k = 0; k < dense.value.size(); ++k) differ += sparse.value[k] != dense.value[k];
        EXPECT_EQ(differ, 0) << "of " << dense.value.size() << " details";
        EXPECT_NO_THROW(sparse.validate(path));
        // Range and scale: over the nodes, so within the dense one (which adds
        // the prolongation between a coarse block's nodes).
        EXPECT_GE(sparse.inputMin, dense.inputMin);
        EXPECT_LE(sparse.inputMax, dense.inputMax);
        EXPECT_LE(sparse.normValue, dense.normValue);
        EXPECT_GT(sparse.normValue, 0.9 * dense.normValue);
        EXPECT_EQ(sparse.name, dense.name);
        EXPECT_EQ(sparse.spacing, dense.spacing);
        // Holes and a 4:1 level jump put stencil points on no block's node: the
        // prolongation path (or 0) is taken and those points join the kept set.
        if (path.find("ungraded") != std::string::npos || path.find("pruned") != std::string::npos) {
            const AmrNodes nodes = amrNodes(wabbitTree(d, sparse.grid));
            EXPECT_GT(sparse.keptCount(), nodes.distinctCount());
        }
    }
}

// encode and convert --eps give one field for one WABBIT file: the .vtu made
// from the encoded file and the one converted straight from the blocks are the
// same bytes; encode --check measures the error at the block nodes.
TEST_F(Wabbit, EncodeAndConvertAgreeOnTheField) {
    const std::string path = make(3, "new", 0, "full");
    const std::string wlt = (dir / "e.wlt.h5").string(), a = (dir / "a.vtu").string(), b = (dir / "b.vtu").string();
    const std::string bin = wavamr::test::binary();
    // --quant 0: the file keeps the values as they are (encode quantises them
    // by default, which would make the two meshes differ by up to eps*||u||).
    ASSERT_EQ(std::system((bin + " encode " + path + " --eps 1e-3 --quant 0 --check --json -o " + wlt + " > " + (dir / "e.json").string()).c_str()), 0);
    ASSERT_EQ(std::system((bin + " convert " + wlt + " -o " + a + " > /dev/null").c_str()), 0);
    ASSERT_EQ(std::system((bin + " convert " + path + " --eps 1e-3 -o " + b + " > /dev/null").c_str()), 0);
    EXPECT_FALSE(slurp(a).empty());
    EXPECT_EQ(slurp(a), slurp(b));
    const std::string j = slurp((dir / "e.json").string());
    const auto at = j.find("\"error_over_eps_norm\":");
    ASSERT_NE(at, std::string::npos) << j;
    const double c = std::atof(j.c_str() + at + 22);
    EXPECT_GT(c, 0.0);
    EXPECT_LE(c, 5.0);
}

// render takes solver output: the AMR method on the blocks' cells with their
// node values, and the direct wavelet summation of the same field, agree.
TEST_F(Wabbit, RendersSolverOutputByBothFieldMethods) {
    const std::string path = make(3, "new", 0, "full");
    const std::string bin = wavamr::test::binary();
    const std::string amr = (dir / "amr.png").string(), wav = (dir / "wav.png").string();
    ASSERT_EQ(std::system((bin + " render " + path + " -o " + amr + " --size 96x96 > /dev/null").c_str()), 0);
    ASSERT_EQ(std::system((bin + " render " + path + " --method wavelet -o " + wav + " --size 96x96 > /dev/null").c_str()), 0);
    const std::string json = (dir / "c.json").string();
    ASSERT_EQ(std::system((bin + " compare " + amr + " " + wav + " --json > " + json).c_str()), 0);
    const std::string j = slurp(json);
    const auto at = j.find("\"psnr_db\":");
    ASSERT_NE(at, std::string::npos) << j;
    EXPECT_GT(std::atof(j.c_str() + at + 10), 30.0) << j;
    // A missing input is refused (exit 2), not taken for some other kind.
    const int status = std::system((bin + " render " + (dir / "none.h5").string() + " -o " + (dir / "x.png").string() + " 2> /dev/null").c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
}
