// --region: the restricted tree (amr/restrict.h), the region's WABBIT blocks
// (readWabbit with a WabbitRegion) and convert --region, each checked against
// the whole-domain computation (the oracle): the region's nodes and values are a
// subset of the full ones, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "io/sparse_field_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/levels.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/restrict.h"
#include "wavamr/error.h"
#include "wavamr/io/vtk_read_mesh.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wabbit_write.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/load.h"
#include "wavamr/pipeline/region.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {

/// A field with sharp features, encoded at eps 1e-3.
WaveletField sharpField(std::array<int, 3> dims, int order, std::array<bool, 3> periodic) {
    Volume v;
    v.dims = dims;
    v.origin = {-0.5, 0.25, 1.0};
    v.spacing = {0.01, 0.01, 0.01};
    v.values.resize(std::size_t(v.count()));
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const double x = double(i) / dims[0], y = double(j) / dims[1], z = dims[2] > 1 ? double(k) / dims[2] : 0.5;
                const double r = std::sqrt((x - 0.4) * (x - 0.4) + (y - 0.55) * (y - 0.55) + (z - 0.5) * (z - 0.5));
                v.values[std::size_t(i + dims[0] * (j + std::int64_t(dims[1]) * k))] = std::tanh((r - 0.25) * 40) + 0.3 * x;
            }
    EncodeOptions eo;
    eo.order = order;
    eo.eps = 1e-3;
    eo.periodic = periodic;
    return encode(v, eo);
}

/// Value of each node by key, for the oracle.
std::map<std::uint64_t, double> valuesByKey(const AmrNodes& nodes, const std::vector<double>& values) {
    std::map<std::uint64_t, double> m;
    for (std::int64_t n = 0; n < nodes.count(); ++n) m[nodes.keys()[std::size_t(n)]] = values[std::size_t(n)];
    return m;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every region node is a full node with the same value, bit for bit.
void expectSubset(const AmrNodes& full, const std::vector<double>& fullValues, const AmrNodes& part, const std::vector<double>& partValues) {
    ASSERT_EQ(full.dims(), part.dims());
    const auto byKey = valuesByKey(full, fullValues);
    int missing = 0, differ = 0;
    for (std::int64_t n = 0; n < part.count(); ++n) {
        const auto it = byKey.find(part.keys()[std::size_t(n)]);
        if (it == byKey.end()) ++missing;
        else if (!sameBits(it->second, partValues[std::size_t(n)])) ++differ;
    }
    EXPECT_EQ(missing, 0);
    EXPECT_EQ(differ, 0);
}

/// A world box over part of the field's domain.
Region worldBox(const WaveletField& f, std::array<double, 3> lo, std::array<double, 3> hi) {
    Region r;
    for (int a = 0; a < 3; ++a) {
        const int last = f.grid.axis(a).periodic ? f.grid.axis(a).paddedSize : f.grid.axis(a).size - 1;
        r.lo[std::size_t(a)] = f.origin[std::size_t(a)] + f.spacing[std::size_t(a)] * last * lo[std::size_t(a)];
        r.hi[std::size_t(a)] = f.origin[std::size_t(a)] + f.spacing[std::size_t(a)] * last * hi[std::size_t(a)];
    }
    r.hasZ = f.grid.axis(2).size > 1;
    return r;
}

}  // namespace

TEST(Region, ParsesAndRefuses) {
    const Region r = parseRegion("0,1,-2,2.5,3,4");
    EXPECT_TRUE(r.hasZ);
    EXPECT_EQ(r.lo[1], -2.0);
    EXPECT_EQ(r.hi[1], 2.5);
    EXPECT_FALSE(parseRegion("0,1,0,1").hasZ);
    EXPECT_EQ(parseRegion(regionText(parseRegion("0.1,0.4,0.2,0.6,0.3,0.5"))).lo[0], 0.1);
    for (const char* bad : {"0,1,2", "1,0,0,1,0,1", "0,1,0,1,0,x", "", "0,1,0,1,2,2", "0,1,0,nan,0,1"}) {
        try {
            parseRegion(bad);
            ADD_FAILURE() << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("--region"), std::string::npos) << e.what();
        }
    }
    const WaveletField f = sharpField({17, 17, 17}, 4, {false, false, false});
    EXPECT_THROW(fineRegion(parseRegion("10,11,0,1,0,2"), f), InputError);  // outside along x
    EXPECT_THROW(fineRegion(parseRegion("-0.5,0,0.25,0.3"), f), InputError);  // 3-D input, no Z range
    const FineRegion fr = fineRegion(parseRegion("-0.45,-0.4,0.3,0.35,1.0,1.1"), f);
    EXPECT_NEAR(fr.lo[0], 5.0, 1e-9);
    EXPECT_NEAR(fr.hi[2], 10.0, 1e-9);
}

// The region's leaves are those whose box meets it (by brute force), and the
// coarsest tiling keeps them, tiles the grid, and merges everything else as far
// as it can (each cover leaf's parent holds a kept leaf).
TEST(Region, LeavesAndCoarsestTiling) {
    struct Case {
        std::array<int, 3> dims;
        int order;
        std::array<bool, 3> periodic;
    };
    for (const Case& c : {Case{{37, 29, 31}, 4, {false, false, false}}, Case{{32, 33, 16}, 2, {true, false, true}},
                          Case{{41, 37, 1}, 6, {false, true, false}}, Case{{33, 33, 33}, 6, {true, true, true}}}) {
        const WaveletField f = sharpField(c.dims, c.order, c.periodic);
        const AmrTree tree = completeByBisection(f);
        const FineRegion fr = fineRegion(worldBox(f, {0.2, 0.1, 0.3}, {0.55, 0.6, 0.7}), f);
        const AmrTree part = leavesInRegion(tree, fr);
        std::vector<std::uint64_t> expect;
        for (std::int64_t t = 0; t < tree.leafCount(); ++t) {
            CellBox b;
            if (!croppedLeafBox(tree, t, b)) continue;
            bool meets = true;
            for (int a = 0; a < 3; ++a)
                if (f.grid.axis(a).size > 1) meets = meets && b.lo[std::size_t(a)] < fr.hi[std::size_t(a)] && b.hi[std::size_t(a)] > fr.lo[std::size_t(a)];
            if (meets) expect.push_back(tree.corner[std::size_t(t)]);
        }
        ASSERT_GT(expect.size(), 0u);
        ASSERT_LT(std::int64_t(expect.size()), tree.leafCount());
        EXPECT_EQ(part.corner, expect);
        for (int j = 0; j <= f.grid.maxLevel(); ++j) EXPECT_GE(part.levelLeafCount(j), 0);

        const AmrTree cover = coarsestTiling(part);
        EXPECT_NO_THROW(treeLevels(cover, 0, "test"));  // tiles the padded grid
        std::int64_t kept = 0;
        for (int j = 0; j <= f.grid.maxLevel(); ++j) {
            const auto b = cover.corner.begin() + cover.levelOffset[std::size_t(j)], e = cover.corner.begin() + cover.levelOffset[std::size_t(j + 1)];
            ASSERT_TRUE(std::is_sorted(b, e));
            for (std::int64_t t = part.levelOffset[std::size_t(j)]; t < part.levelOffset[std::size_t(j + 1)]; ++t)
                kept += std::binary_search(b, e, part.corner[std::size_t(t)]);
        }
        EXPECT_EQ(kept, part.leafCount());
        EXPECT_LE(cover.leafCount(), tree.leafCount());
        const std::int64_t work = coarsestTilingWorkBytes(part);
        EXPECT_GT(work, 8 * cover.leafCount());
        EXPECT_LT(work, 8 * 6 * cover.leafCount() + 8 * 64);
    }
}

// The region's node values (sparse inverse) are the full conversion's at the
// same nodes, bit for bit: orders 2/4/6, bounded, periodic, padded, 2-D.
TEST(Region, FieldNodeValuesAreASubset) {
    struct Case {
        std::array<int, 3> dims;
        int order;
        std::array<bool, 3> periodic;
    };
    for (const Case& c : {Case{{37, 29, 31}, 4, {false, false, false}}, Case{{32, 33, 16}, 2, {true, false, true}},
                          Case{{41, 37, 1}, 6, {false, true, false}}}) {
        const WaveletField f = sharpField(c.dims, c.order, c.periodic);
        const AmrTree tree = completeByBisection(f);
        const AmrNodes nodes = amrNodes(tree);
        const std::vector<double> values = nodeValues(nodes, f);
        for (const auto& box : {std::pair<std::array<double, 3>, std::array<double, 3>>{{0.2, 0.1, 0.3}, {0.55, 0.6, 0.7}},
                                {{0.0, 0.0, 0.0}, {0.3, 0.2, 1.0}}, {{0.7, 0.8, 0.5}, {1.0, 1.0, 1.0}}}) {
            const AmrTree part = leavesInRegion(tree, fineRegion(worldBox(f, box.first, box.second), f));
            const AmrNodes pn = amrNodes(part);
            ASSERT_GT(pn.count(), 0);
            ASSERT_LT(pn.count(), nodes.count());
            expectSubset(nodes, values, pn, nodeValues(pn, f));
        }
    }
}

// A large sparse field: 2049^3 with a few hundred details. The region's tree,
// node set and values cost what the region holds (a fraction of the full tree's).
TEST(Region, LargeSparseField) {
    const WaveletField f = sparsetest::spotField({2049, 2049, 2049}, 4, {1000, 1100, 900}, 3);
    ASSERT_LT(f.keptCount(), 5000);
    const AmrTree tree = completeByBisection(f);
    // A box of 1/8 of the domain around the spot, and one away from it.
    const Region near = worldBox(f, {0.4, 0.4, 0.4}, {0.6, 0.6, 0.6});
    const AmrTree part = leavesInRegion(tree, fineRegion(near, f));
    const AmrNodes pn = amrNodes(part), nodes = amrNodes(tree);
    expectSubset(nodes, nodeValues(nodes, f), pn, nodeValues(pn, f));
    EXPECT_LT(pn.count(), nodes.count());
    EXPECT_LT(nodeValuesWorkBytes(pn, f.grid), std::int64_t(64) << 20);
    const AmrTree far = leavesInRegion(tree, fineRegion(worldBox(f, {0.0, 0.0, 0.0}, {0.1, 0.1, 0.1}), f));
    EXPECT_LT(far.leafCount(), 200);  // the coarse leaves there only
    EXPECT_LT(coarsestTilingWorkBytes(far), std::int64_t(1) << 20);
    EXPECT_NO_THROW(treeLevels(coarsestTiling(far), 0, "test"));
}

namespace {
/// A graded WABBIT tree around a sphere with a sharp field on it.
std::string writeShell(const std::string& name, int dim, int bs, int level, std::array<bool, 3> periodic) {
    const std::string path = (fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".h5")).string();
    WabbitShellOptions so;
    so.dim = dim;
    so.level = level;
    so.minLevel = 1;
    so.periodic = periodic;
    so.centre = {0.45, 0.5, 0.55};
    WabbitWriteOptions wo;
    wo.dim = dim;
    wo.bs = bs;
    wo.periodic = periodic;
    writeWabbit(path, wabbitShellTree(so), wo, [](double x, double y, double z) {
        const double r = std::sqrt((x - 0.45) * (x - 0.45) + (y - 0.5) * (y - 0.5) + (z - 0.55) * (z - 0.55));
        return std::tanh((r - 0.3) * 30) + 0.5 * x * y;
    });
    return path;
}
}  // namespace

// WABBIT: the region's blocks and their halo give, at the region's nodes, the
// values the whole file gives: from the blocks (wabbitNodeValues) and from the
// field (nodeValues of wabbitField, what the Chombo/OpenVDB/HTG exports sample).
TEST(Region, WabbitBlocksOfTheRegion) {
    struct Case {
        int dim, bs, level;
        std::array<bool, 3> periodic;
    };
    for (const Case& c : {Case{3, 4, 3, {false, false, false}}, Case{3, 8, 3, {true, false, true}}, Case{2, 4, 5, {false, true, false}},
                          Case{2, 6, 4, {true, true, false}}}) {
        const std::string path = writeShell("region_wabbit", c.dim, c.bs, c.level, c.periodic);
        const WabbitData all = readWabbit({path});
        const WaveletField f = wabbitField(all);
        const AmrTree tree = wabbitTree(all, f.grid);
        for (const auto& box : {std::pair<std::array<double, 3>, std::array<double, 3>>{{0.1, 0.2, 0.3}, {0.4, 0.6, 0.5}},
                                {{0.0, 0.0, 0.0}, {0.2, 0.3, 0.25}}, {{0.6, 0.55, 0.6}, {1.0, 1.0, 1.0}}}) {
            WabbitRegion wr;
            wr.lo = {box.first[0], box.first[1], box.first[2]};
            wr.hi = {box.second[0], box.second[1], box.second[2]};
            const WabbitData some = readWabbit({path}, &wr);
            EXPECT_LE(some.blocks.size(), all.blocks.size());
            EXPECT_EQ(some.fileBlocks, std::int64_t(all.blocks.size()));
            EXPECT_EQ(wabbitShape(path, &wr).blocks, std::int64_t(some.blocks.size()));
            const WaveletField sf = wabbitField(some);
            ASSERT_TRUE(sameGrid(sf.grid, f.grid));
            Region r;
            r.lo = wr.lo;
            r.hi = wr.hi;
            r.hasZ = c.dim == 3;
            const FineRegion fr = fineRegion(r, f);
            const AmrTree part = leavesInRegion(wabbitTree(some, sf.grid), fr);
            const AmrTree oracle = leavesInRegion(tree, fr);
            ASSERT_EQ(part.corner, oracle.corner);
            const AmrNodes pn = amrNodes(part), nodes = amrNodes(tree);
            expectSubset(nodes, wabbitNodeValues(all, nodes), pn, wabbitNodeValues(some, pn));
            expectSubset(nodes, nodeValues(nodes, f), pn, nodeValues(pn, sf));
        }
        fs::remove(path);
    }
}

namespace {
nlohmann::json runJson(const std::string& args) {
    const RunResult r = runWavamr(args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

/// Every point of @p part is a point of @p full with the same value, bit for bit.
void expectMeshSubset(const std::string& full, const std::string& part, bool compareCells) {
    const CellMesh a = readVtkMesh(full), b = readVtkMesh(part);
    std::map<std::array<float, 3>, double> byPoint;
    for (std::int64_t n = 0; n < a.nodeCount(); ++n)
        byPoint[{a.points[std::size_t(3 * n)], a.points[std::size_t(3 * n + 1)], a.points[std::size_t(3 * n + 2)]}] = a.values[std::size_t(n)];
    int missing = 0, differ = 0;
    for (std::int64_t n = 0; n < b.nodeCount(); ++n) {
        const auto it = byPoint.find({b.points[std::size_t(3 * n)], b.points[std::size_t(3 * n + 1)], b.points[std::size_t(3 * n + 2)]});
        if (it == byPoint.end()) ++missing;
        else if (!sameBits(it->second, b.values[std::size_t(n)])) ++differ;
    }
    EXPECT_GT(b.nodeCount(), 0);
    EXPECT_LT(b.nodeCount(), a.nodeCount());
    EXPECT_EQ(missing, 0) << part;
    EXPECT_EQ(differ, 0) << part;
    if (!compareCells) return;
    // Every cell of the part is a cell of the full mesh (the same corners): the
    // conforming part is the full crack-free mesh's cells of those leaves.
    using Corner = std::array<float, 3>;
    auto cellsOf = [](const CellMesh& m) {
        std::vector<std::vector<Corner>> cells;
        const int npc = m.nodesPerCell;
        for (std::int64_t c = 0; c < m.cellCount(); ++c) {
            std::vector<Corner> cell;
            cell.reserve(std::size_t(npc));
            for (int v = 0; v < npc; ++v) {
                const std::int64_t id = m.conn32.empty() ? m.conn64[std::size_t(c * npc + v)] : m.conn32[std::size_t(c * npc + v)];
                cell.push_back({m.points[std::size_t(3 * id)], m.points[std::size_t(3 * id + 1)], m.points[std::size_t(3 * id + 2)]});
            }
            std::sort(cell.begin(), cell.end());
            cells.push_back(cell);
        }
        std::sort(cells.begin(), cells.end());
        return cells;
    };
    const auto fullCells = cellsOf(a);
    int foreign = 0;
    for (const auto& c : cellsOf(b)) foreign += !std::binary_search(fullCells.begin(), fullCells.end(), c);
    EXPECT_EQ(foreign, 0) << part;
}
}  // namespace

// convert --region on a *.wlt.h5 and a WABBIT file: the .vtu's points and
// values are a subset of the full conversion's, bit for bit; every format runs.
TEST(Region, ConvertCommand) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_region_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string wlt = (dir / "f.wlt.h5").string();
    writeWaveletFile(wlt, sharpField({37, 29, 31}, 4, {false, false, false}));
    const std::string wab = writeShell("region_cli", 3, 8, 3, {false, false, false});
    for (const std::string& in : {wlt, wab}) {
        const bool isWab = in == wab;
        const std::string region = isWab ? "0.1,0.45,0.2,0.6,0.3,0.5" : "-0.3,-0.1,0.4,0.5,1.05,1.2";
        for (const char* cells : {"tetra", "voxel", "conforming"}) {
            const std::string full = (dir / (std::string("full_") + cells + ".vtu")).string(), part = (dir / (std::string("part_") + cells + ".vtu")).string();
            runJson("convert " + in + " -o " + full + " --cells " + cells);
            const nlohmann::json j = runJson("convert " + in + " -o " + part + " --cells " + cells + " --region " + region);
            EXPECT_EQ(j.value("region", ""), region);
            EXPECT_LT(j["leaf_cells"].get<std::int64_t>(), j["region_of_leaf_cells"].get<std::int64_t>());
            if (isWab) {
                EXPECT_LT(j["solver"]["blocks_read"].get<std::int64_t>(), j["solver"]["file_blocks"].get<std::int64_t>());
            }
            expectMeshSubset(full, part, std::string(cells) == "conforming");
        }
        for (const char* ext : {".hdf5", ".vdb", ".htg"}) {
            const nlohmann::json j = runJson("convert " + in + " -o " + (dir / (std::string("part") + ext)).string() + " --region " + region);
            EXPECT_GT(j["region_cover_cells"].get<std::int64_t>(), 0) << ext;
            EXPECT_EQ(j["tree_leaf_cells"].get<std::int64_t>(), j["region_leaf_cells"].get<std::int64_t>() + j["region_cover_cells"].get<std::int64_t>());
        }
        // Bad regions: exit 2, the option named.
        for (const char* bad : {"0,1,0,1,0", "1,0,0,1,0,1", "50,60,50,60,50,60"}) {
            const RunResult r = runWavamr("convert " + in + " -o " + (dir / "bad.vtu").string() + " --region " + bad);
            EXPECT_EQ(r.status, 2) << bad;
            EXPECT_NE(r.err.find("--region"), std::string::npos) << r.err;
        }
    }
    fs::remove(wab);
    fs::remove_all(dir);
}

// render --region: rays and camera follow the region's box (the domain clipped
// to it); a region holding the whole domain renders the same image, byte for
// byte, as no region (amr: the region's tree is then the whole tree).
TEST(Region, RenderCommand) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_region_render_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string wlt = (dir / "f.wlt.h5").string();
    const WaveletField f = sharpField({33, 29, 31}, 4, {false, false, false});
    writeWaveletFile(wlt, f);
    const std::string wab = writeShell("region_render", 3, 8, 3, {false, false, false});
    for (const std::string& in : {wlt, wab}) {
        for (const char* method : {"amr", "wavelet"}) {
            const std::string a = (dir / "a.png").string(), b = (dir / "b.png").string(), c = (dir / "c.png").string();
            runJson("render " + in + " -o " + a + " --size 48x40 --method " + method);
            runJson("render " + in + " -o " + b + " --size 48x40 --method " + method + " --region -10,10,-10,10,-10,10");
            EXPECT_EQ(readFileBytes(a), readFileBytes(b)) << in << " " << method;
            const bool isWab = in == wab;
            const std::array<double, 6> box = isWab ? std::array<double, 6>{0.1, 0.45, 0.2, 0.6, 0.3, 0.5}
                                                    : std::array<double, 6>{-0.4, -0.2, 0.3, 0.45, 1.05, 1.2};
            std::string text;
            for (double v : box) text += (text.empty() ? "" : ",") + std::to_string(v);
            const nlohmann::json j = runJson("render " + in + " -o " + c + " --size 48x40 --method " + method + " --region " + text);
            for (int k = 0; k < 6; ++k) EXPECT_NEAR(j["bounds"][std::size_t(k)].get<double>(), box[std::size_t(k)], 1e-12) << k;
            for (int a2 = 0; a2 < 3; ++a2)
                EXPECT_NEAR(j["camera"]["focal_point"][std::size_t(a2)].get<double>(), 0.5 * (box[std::size_t(2 * a2)] + box[std::size_t(2 * a2 + 1)]), 1e-9);
            EXPECT_NE(readFileBytes(a), readFileBytes(c));
            if (std::string(method) == "amr") {
                EXPECT_GT(j["region_leaves"].get<std::int64_t>(), 0);
            }
        }
    }
    fs::remove(wab);
    fs::remove_all(dir);
}
