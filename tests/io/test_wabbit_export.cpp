// Chombo straight from WABBIT blocks (io/wabbit_export.h) against the general
// path (wabbitField, wabbitTree, buildChombo) as the oracle; the streaming
// writer against the in-memory one; yt reading the result.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "export_test_util.h"
#include "wavamr/error.h"
#include "wavamr/io/chombo_export.h"
#include "wavamr/io/vdb.h"
#include "wavamr/io/vdb_export.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wabbit_export.h"

using namespace wavamr;
using namespace exporttest;
namespace fs = std::filesystem;

namespace {

struct WabbitExport : ::testing::Test {
    fs::path dir;
    void SetUp() override { dir = tempDir("wabbit_export"); }
    void TearDown() override { fs::remove_all(dir); }
    /// A synthetic solver file (tests/io/make_wabbit.py: dim, format version, ghosts, mode).
    std::string make(int dim, const std::string& version, int ghosts, const std::string& mode) {
        const std::string out = (dir / ("w" + std::to_string(dim) + version + std::to_string(ghosts) + mode + "_000000000100.h5")).string();
        const std::string cmd = "/usr/bin/python3 " + sourceDir() + "/tests/io/make_wabbit.py " + out + " " + std::to_string(dim) + " " + version +
                                " " + std::to_string(ghosts) + " " + mode;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        return out;
    }
    /// A graded shell of blocks refined to @p level (wavamr sample wabbit-shell).
    std::string shell(int level, int bs) {
        const std::string out = (dir / ("shell" + std::to_string(level) + ".h5")).string();
        const std::string cmd = wavamr::test::binary() + " sample wabbit-shell --level " + std::to_string(level) + " --bs " + std::to_string(bs) +
                                " --radius 0.2 --width 0.02 -o " + out + " > /dev/null";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        return out;
    }
    std::vector<std::string> supportedFiles() {
        std::vector<std::string> files;
        for (int dim : {2, 3})
            for (const std::string mode : {"full", "periodic", "mismatch"}) files.push_back(make(dim, "new", 0, mode));
        files.push_back(make(3, "old", 2, "full"));
        files.push_back(shell(4, 8));
        const fs::path shared = fs::path(wavamr::test::sharedData()) / "wabbit";
        if (fs::is_directory(shared))
            for (const auto& e : fs::directory_iterator(shared))
                if (e.path().extension() == ".h5") files.push_back(e.path().string());
        return files;
    }
};

/// An OpenVDB file's bytes without the random UUID its header carries
/// (36 characters after the magic number, versions and grid-offsets flag).
std::string vdbBytesWithoutUuid(const std::string& path) {
    std::string b = readBytes(path);
    if (b.size() > 57) b.replace(21, 36, 36, '-');
    return b;
}

/// Index of the value of cell (or node) @p c in level @p L's data, or -1 when no box holds it.
std::int64_t valueIndex(const ChomboLevel& L, const std::array<int, 3>& c, int D, bool node) {
    std::int64_t offset = 0;
    for (const IndexBox& b : L.boxes) {
        const std::int64_t n = chomboBoxValues(b, D, node);
        bool in = true;
        std::int64_t at = 0, mul = 1;
        for (int a = 0; a < D; ++a) {
            const int ext = b.hi[std::size_t(a)] - b.lo[std::size_t(a)] + 1 + (node ? 1 : 0);
            const int o = c[std::size_t(a)] - b.lo[std::size_t(a)];
            in &= o >= 0 && o < ext;
            at += o * mul;
            mul *= ext;
        }
        if (in) return offset + at;
        offset += n;
    }
    return -1;
}

}  // namespace

// Every value of the blocks' file is the general path's value at the same
// cell (or node) of the same level, to round-off; the levels, their dx and
// domains and the cells of the tree on each level are the same.
TEST_F(WabbitExport, ChomboFromTheBlocksEqualsTheFieldPathToRoundOff) {
    for (const std::string& path : supportedFiles()) {
        const WabbitData d = readWabbit({path});
        ASSERT_EQ(wabbitChomboUnsupported(d), "") << path;
        const WaveletField field = wabbitField(d);
        const AmrTree tree = wabbitTree(d, field.grid);
        for (const bool node : {false, true}) {
            SCOPED_TRACE(path + (node ? " node" : " cell"));
            ChomboExportOptions o;
            o.nodeCentred = node;
            ChomboExportFigures bf, ff;
            const ChomboFile blocks = buildWabbitChombo(d, o, &bf);
            const ChomboFile general = buildChombo(field, tree, o, &ff);
            ASSERT_EQ(blocks.levels.size(), general.levels.size());
            const int D = blocks.spaceDim;
            ASSERT_EQ(D, general.spaceDim);
            std::int64_t compared = 0;
            double worst = 0;
            for (std::size_t b = 0; b < blocks.levels.size(); ++b) {
                const ChomboLevel &B = blocks.levels[b], &G = general.levels[b];
                EXPECT_DOUBLE_EQ(B.dx, G.dx);
                EXPECT_EQ(B.probDomain, G.probDomain);
                EXPECT_EQ(bf.levels[b].treeCells, ff.levels[b].treeCells) << "level " << b;
                EXPECT_EQ(bf.levels[b].efficiency, 1.0);
                std::int64_t at = 0;
                for (const IndexBox& box : B.boxes) {
                    const int e = node ? 1 : 0;
                    for (int k = box.lo[2]; k <= (D > 2 ? box.hi[2] + e : 0); ++k)
                        for (int j = box.lo[1]; j <= box.hi[1] + e; ++j)
                            for (int i = box.lo[0]; i <= box.hi[0] + e; ++i) {
                                const std::int64_t g = valueIndex(G, {i, j, k}, D, node);
                                ASSERT_GE(g, 0) << "level " << b << " cell " << i << "," << j << "," << k << " is in no box of the general path";
                                worst = std::max(worst, std::abs(B.data[std::size_t(at)] - G.data[std::size_t(g)]));
                                ++at;
                                ++compared;
                            }
                }
                ASSERT_EQ(at, std::int64_t(B.data.size()));
            }
            EXPECT_EQ(compared, bf.values);
            EXPECT_LE(worst, 1e-13 * field.normValue) << "of " << compared << " values";
        }
    }
}

// Files whose field keeps points the blocks do not have (holes, level jumps
// over 2:1) are refused by name, and the command line falls back to the field
// path (--via auto) or refuses with exit 2 and no output (--via blocks).
TEST_F(WabbitExport, FilesTheBlocksCannotReproduceGoThroughTheField) {
    const std::string pruned = make(3, "new", 0, "pruned"), ungraded = make(3, "new", 0, "ungraded");
    EXPECT_NE(wabbitChomboUnsupported(readWabbit({pruned})).find("pruned"), std::string::npos);
    EXPECT_NE(wabbitChomboUnsupported(readWabbit({ungraded})).find("2:1 graded"), std::string::npos);
    EXPECT_THROW(exportWabbitChombo(readWabbit({ungraded}), (dir / "x.hdf5").string()), InputError);
    EXPECT_FALSE(fs::exists(dir / "x.hdf5"));
    const std::string bin = wavamr::test::binary();
    const std::string out = (dir / "u.hdf5").string();
    EXPECT_EQ(WEXITSTATUS(std::system((bin + " convert " + ungraded + " -o " + out + " --via blocks 2> " + (dir / "err").string()).c_str())), 2);
    EXPECT_NE(readBytes((dir / "err").string()).find("2:1 graded"), std::string::npos) << readBytes((dir / "err").string());
    EXPECT_FALSE(fs::exists(out));
    ASSERT_EQ(std::system((bin + " convert " + ungraded + " -o " + out + " --json > " + (dir / "j").string()).c_str()), 0);
    const nlohmann::json j = nlohmann::json::parse(readBytes((dir / "j").string()));
    EXPECT_TRUE(j.contains("via_blocks_refused"));
    EXPECT_FALSE(j.contains("via"));
    EXPECT_TRUE(fs::exists(out));
    // Re-adapting options need the field.
    EXPECT_EQ(WEXITSTATUS(std::system((bin + " convert " + pruned + " -o " + (dir / "p.hdf5").string() + " --via blocks --eps 0.1 2> /dev/null").c_str())), 2);
}

// The file the stream writes is writeChombo's of the same values, byte for
// byte, for any thread count; yt reads it with the levels, boxes and values
// it holds (cell centres at world positions).
TEST_F(WabbitExport, StreamedFileIsTheInMemoryOneAndYtReadsIt) {
    const std::string src = shell(4, 8);
    const WabbitData d = readWabbit({src});
    ChomboExportFigures fig;
    const ChomboFile whole = buildWabbitChombo(d, {}, &fig);
    const std::string ref = (dir / "ref.hdf5").string();
    writeChombo(ref, whole, true);
    for (const int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const std::string out = (dir / ("t" + std::to_string(threads) + ".hdf5")).string();
        exportWabbitChombo(d, out);
        EXPECT_TRUE(readBytes(out) == readBytes(ref)) << threads << " threads";
    }
    // Small batches: boxes cut across batches and chunks.
    const std::string small = (dir / "small.hdf5").string();
    writeChombo(small, [&] {
        ChomboFile f = whole;
        for (auto& L : f.levels) L.data.clear();
        return f;
    }(), [&](std::size_t level, std::size_t first, std::size_t end, double* out) {
        std::int64_t at = 0;
        for (std::size_t n = 0; n < first; ++n) at += chomboBoxValues(whole.levels[level].boxes[n], whole.spaceDim, false);
        std::int64_t count = 0;
        for (std::size_t n = first; n < end; ++n) count += chomboBoxValues(whole.levels[level].boxes[n], whole.spaceDim, false);
        std::copy_n(whole.levels[level].data.begin() + at, count, out);
    }, true, 70000);
    EXPECT_TRUE(readBytes(small) == readBytes(ref));

    // yt: levels, grids per level, and samples at the centres of cells of the finest level holding them.
    nlohmann::json samples = nlohmann::json::array(), grids = nlohmann::json::array();
    for (const auto& l : fig.levels) grids.push_back(l.boxes.size());
    double scale = 0;
    for (const auto& L : whole.levels)
        for (double v : L.data) scale = std::max(scale, std::abs(v));
    const ChomboLevel& top = whole.levels.back();
    for (std::size_t n = 0; n < top.boxes.size(); n += std::max<std::size_t>(1, top.boxes.size() / 7)) {
        const IndexBox& b = top.boxes[n];
        const std::array<int, 3> c = {(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
        const std::int64_t at = valueIndex(top, c, 3, false);
        samples.push_back({(c[0] + 0.5) * top.dx, (c[1] + 0.5) * top.dx, (c[2] + 0.5) * top.dx, top.data[std::size_t(at)]});
    }
    const nlohmann::json expect = {{"levels", fig.levels.size()}, {"grids", grids}, {"dim", 3}, {"component", d.fieldNames.front()},
                                   {"samples", samples}, {"tolerance", 1e-12 * scale}, {"centering", "cell"}};
    EXPECT_EQ(runCheck("chombo_check.py", ref, expect, dir), 0);
}

// OpenVDB level grids from the blocks: the general path's voxels (the corners
// of each level's leaves) with its values to float rounding, level jumps over
// 2:1 included; the streamed file is writeVdb's of the grids listed whole
// (but for the random UUID OpenVDB writes), for any thread count, and pyopenvdb reads its grids, counts and values.
TEST_F(WabbitExport, VdbLevelGridsFromTheBlocksEqualTheFieldPath) {
    std::vector<std::string> files = supportedFiles();
    files.push_back(make(3, "new", 0, "ungraded"));
    for (const std::string& path : files) {
        SCOPED_TRACE(path);
        const WabbitData d = readWabbit({path});
        ASSERT_EQ(wabbitVdbUnsupported(d), "");
        const WaveletField field = wabbitField(d);
        const std::vector<VdbGrid> blocks = wabbitVdbLevelGrids(d);
        const std::vector<VdbGrid> general = vdbLevelGrids(field, wabbitTree(d, field.grid));
        ASSERT_EQ(blocks.size(), general.size());
        for (std::size_t i = 0; i < blocks.size(); ++i) {
            const VdbGrid &B = blocks[i], &G = general[i];
            EXPECT_EQ(B.name, G.name);
            EXPECT_DOUBLE_EQ(B.voxelSize, G.voxelSize);
            EXPECT_EQ(B.intMeta, G.intMeta);
            EXPECT_EQ(B.stringMeta, G.stringMeta);
            // The general path lists voxels by linear key (x fastest): the same order as (z, y, x).
            ASSERT_EQ(B.coords, G.coords) << B.name;
            std::int64_t off = 0;
            // float rounding of values equal to round-off (prediction + detail on the general path)
            for (std::size_t k = 0; k < B.values.size(); ++k)
                off += std::abs(double(B.values[k]) - double(G.values[k])) > 1.2e-7 * std::abs(double(G.values[k])) + 1e-13 * field.normValue;
            EXPECT_EQ(off, 0) << B.name << ": values beyond float rounding of " << B.values.size();
        }
    }
    const std::string src = shell(4, 8);
    const WabbitData d = readWabbit({src});
    const std::string ref = (dir / "ref.vdb").string();
    const std::vector<VdbGrid> whole = wabbitVdbLevelGrids(d);
    writeVdb(ref, whole);
    for (const int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const std::string out = (dir / ("t" + std::to_string(threads) + ".vdb")).string();
        const VdbExportFigures fig = exportWabbitVdb(d, out);
        EXPECT_TRUE(vdbBytesWithoutUuid(out) == vdbBytesWithoutUuid(ref)) << threads << " threads";
        ASSERT_EQ(fig.grids.size(), whole.size());
        for (std::size_t i = 0; i < whole.size(); ++i) EXPECT_EQ(fig.grids[i].activeVoxels, std::int64_t(whole[i].coords.size()));
    }
    nlohmann::json expect = {{"tolerance", 1e-6}, {"grids", nlohmann::json::object()}};
    for (const VdbGrid& g : whole) {
        nlohmann::json samples = nlohmann::json::array(), meta = nlohmann::json::object();
        for (std::size_t k = 0; k < g.coords.size(); k += std::max<std::size_t>(1, g.coords.size() / 25))
            samples.push_back({g.coords[k][0], g.coords[k][1], g.coords[k][2], g.values[k]});
        for (const auto& m : g.intMeta) meta[m.first] = m.second;
        expect["grids"][g.name] = {{"voxel_size", g.voxelSize}, {"origin", g.origin}, {"active", g.coords.size()}, {"samples", samples}, {"meta", meta}};
    }
    EXPECT_EQ(runCheck("vdb_check.py", ref, expect, dir), 0);
}

// The HyperTreeGrid written from the blocks by wavamr's own writer is, as VTK's
// reader sees it, exportHtg's of the field: the same root grid and coordinates,
// the same refinement at every vertex, the same values to round-off; block
// sizes that are not powers of two go through the field.
TEST_F(WabbitExport, HtgFromTheBlocksIsTheFieldPathsAsVtkReadsIt) {
    std::vector<std::string> files = {make(2, "new", 0, "full"), make(3, "new", 0, "full"), make(3, "new", 0, "periodic"), shell(4, 8)};
    for (const std::string& path : files) {
        SCOPED_TRACE(path);
        const WabbitData d = readWabbit({path});
        const std::string why = wabbitHtgUnsupported(d);
        if (!why.empty()) {
            // make_wabbit.py's block size: the refusal must say why.
            EXPECT_NE(why.find("power of two"), std::string::npos) << why;
            continue;
        }
        const WaveletField field = wabbitField(d);
        const std::string a = (dir / "blocks.htg").string(), b = (dir / "field.htg").string(), one = (dir / "one.htg").string();
        const HtgExportFigures fa = exportWabbitHtg(d, a);
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            exportWabbitHtg(d, one);
        }
        EXPECT_TRUE(readBytes(one) == readBytes(a)) << "1 thread and the default differ";
        const HtgExportFigures fb = exportHtg(field, wabbitTree(d, field.grid), b);
        EXPECT_EQ(fa.vertices, fb.vertices);
        EXPECT_EQ(fa.leaves, fb.leaves);
        EXPECT_EQ(fa.trees, fb.trees);
        EXPECT_EQ(fa.depth, fb.depth);
        char tol[32];
        std::snprintf(tol, sizeof tol, "%.3e", 1e-13 * field.normValue);
        const std::string cmd = "/usr/bin/python3 " + sourceDir() + "/tests/interop/htg_compare.py " + a + " " + b + " " + tol;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        fs::remove(a);
        fs::remove(b);
        fs::remove(one);
    }
    // Shared solver files: block sizes 18 and 20 are refused by name, 32 is written.
    const fs::path shared = fs::path(wavamr::test::sharedData()) / "wabbit";
    if (fs::is_directory(shared))
        for (const auto& e : fs::directory_iterator(shared)) {
            const WabbitData d = readWabbit({e.path().string()});
            const bool pow2 = (d.bs[0] & (d.bs[0] - 1)) == 0;
            EXPECT_EQ(wabbitHtgUnsupported(d).empty(), pow2) << e.path() << ": " << wabbitHtgUnsupported(d);
        }
}
