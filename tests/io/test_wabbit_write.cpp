// Synthetic WABBIT files: the shell tree is a graded tiling (checked pair by
// pair, independently of isGradedTree), files read back by readWabbit with the
// blocks, levels and node values written, and h5py sees WABBIT's layout.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "io_test_util.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/io/wabbit_write.h"

using namespace wavamr;
using wavamr::test::ScratchDir;

namespace {

double field(double x, double y, double z) { return std::sin(3.0 * x) * std::cos(2.0 * y) + z * z + 0.25 * x; }

/// Pairwise from the definition: no two blocks overlap, volumes sum to the
/// domain, blocks whose closed boxes meet differ by at most one level.
void expectGradedTiling(const std::vector<WabbitBlockId>& t, int dim) {
    int Lmax = 0;
    for (const auto& b : t) Lmax = std::max(Lmax, b.level);
    double volume = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        volume += std::pow(0.5, dim * t[i].level);
        const std::int64_t si = std::int64_t(1) << (Lmax - t[i].level);
        for (std::size_t k = i + 1; k < t.size(); ++k) {
            const std::int64_t sk = std::int64_t(1) << (Lmax - t[k].level);
            bool meet = true, overlap = true;
            for (int a = 0; a < dim; ++a) {
                const std::int64_t lo1 = t[i].index[std::size_t(a)] * si, hi1 = lo1 + si;
                const std::int64_t lo2 = t[k].index[std::size_t(a)] * sk, hi2 = lo2 + sk;
                meet &= lo1 <= hi2 && lo2 <= hi1;
                overlap &= lo1 < hi2 && lo2 < hi1;
            }
            ASSERT_FALSE(overlap) << "blocks " << i << " and " << k << " overlap";
            if (meet) {
                ASSERT_LE(std::abs(t[i].level - t[k].level), 1) << "blocks " << i << " and " << k << " touch";
            }
        }
    }
    EXPECT_NEAR(volume, 1.0, 1e-12);
}

}  // namespace

TEST(WabbitWrite, ShellTreeIsAGradedTilingFinestOnTheSphere) {
    for (int dim : {2, 3})
        for (int J : {3, 4, 5}) {
            if (dim == 3 && J == 5) continue;  // pairwise check is quadratic
            WabbitShellOptions o;
            o.dim = dim;
            o.level = J;
            const auto t = wabbitShellTree(o);
            expectGradedTiling(t, dim);
            std::string why;
            EXPECT_TRUE(isGradedTree(t, dim, {false, false, false}, &why)) << why;
            // Points on the sphere lie in level-J blocks.
            int Lmax = 0;
            for (const auto& b : t) Lmax = std::max(Lmax, b.level);
            EXPECT_EQ(Lmax, J);
            for (int s = 0; s < 200; ++s) {
                const double th = 0.7 + 2.3 * s / 200.0, ph = 0.37 * s;
                const double at2[3] = {dim == 3 ? 0.5 + 0.3 * std::sin(th) * std::cos(ph) : 0.5 + 0.3 * std::cos(ph),
                                       dim == 3 ? 0.5 + 0.3 * std::sin(th) * std::sin(ph) : 0.5 + 0.3 * std::sin(ph),
                                       dim == 3 ? 0.5 + 0.3 * std::cos(th) : 0.0};
                int found = -1;
                for (const auto& b : t) {
                    bool in = true;
                    for (int a = 0; a < dim; ++a) {
                        const double w = 1.0 / (1 << b.level);
                        in &= at2[a] >= b.index[std::size_t(a)] * w && at2[a] < (b.index[std::size_t(a)] + 1) * w;
                    }
                    if (in) found = b.level;
                }
                EXPECT_EQ(found, J) << "dim " << dim << " point " << s;
            }
        }
}

TEST(WabbitWrite, GradedTreeValidatorCatchesViolations) {
    // Level 1 quadrants, one split twice next to an unsplit one: levels 3 and 1 touch.
    std::vector<WabbitBlockId> t;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
            if (x || y) t.push_back({1, {x, y, 0}});
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
            if (x || y) t.push_back({2, {x, y, 0}});
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) t.push_back({3, {x, y, 0}});
    EXPECT_TRUE(isGradedTree(t, 2));  // 3 next to 2 next to 1
    t.erase(t.begin() + 3, t.begin() + 6);  // drop the level-2 ring: a hole
    std::string why;
    EXPECT_FALSE(isGradedTree(t, 2, {false, false, false}, &why));
    EXPECT_NE(why.find("hole"), std::string::npos) << why;
    std::vector<WabbitBlockId> bad = {{1, {1, 0, 0}}, {1, {0, 1, 0}}, {1, {1, 1, 0}}};
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) bad.push_back({3, {x, y, 0}});
    EXPECT_FALSE(isGradedTree(bad, 2, {false, false, false}, &why));
    EXPECT_NE(why.find("touch"), std::string::npos) << why;
}

TEST(WabbitWrite, ReadBackBlocksLevelsAndNodeValues) {
    ScratchDir dir("wabbit_write");
    for (int dim : {2, 3})
        for (int ghosts : {0, 2}) {
            WabbitShellOptions so;
            so.dim = dim;
            so.level = 3;
            const auto tree = wabbitShellTree(so);
            WabbitWriteOptions wo;
            wo.dim = dim;
            wo.bs = 8;
            wo.ghosts = ghosts;
            wo.time = 0.25;
            wo.iteration = 3;
            wo.batchBlocks = 7;  // several hyperslabs, the last one partial
            const std::string path = dir.file("shell_" + std::to_string(dim) + "_" + std::to_string(ghosts) + ".h5");
            const WabbitWriteSummary sum = writeWabbit(path, tree, wo, field);
            EXPECT_EQ(sum.blocks, std::int64_t(tree.size()));
            EXPECT_EQ(sum.bytes, fileBytes(path));
            EXPECT_TRUE(isWabbitFile(path));
            const WabbitData d = readWabbit({path});
            EXPECT_EQ(d.dim, dim);
            EXPECT_EQ(d.ghosts, ghosts);
            EXPECT_EQ(d.bs[0], 8);
            EXPECT_EQ(d.maxLevel, 3);
            EXPECT_EQ(d.version, 20240410);
            EXPECT_EQ(d.time, 0.25);
            EXPECT_EQ(d.iteration, 3);
            EXPECT_FALSE(d.pruned);
            EXPECT_EQ(d.sharedNodeMismatch, 0.0) << d.sharedNodeMismatchAt;
            ASSERT_EQ(d.blocks.size(), tree.size());
            const double h = 1.0 / (8 << 3);
            const int n = 9, nz = dim == 3 ? 9 : 1;
            for (std::size_t k = 0; k < tree.size(); ++k) {
                const WabbitBlock& b = d.blocks[k];
                EXPECT_EQ(b.level, tree[k].level);
                for (int a = 0; a < dim; ++a) EXPECT_EQ(b.index[std::size_t(a)], tree[k].index[std::size_t(a)]);
                for (int z = 0; z < nz; ++z)
                    for (int y = 0; y < n; ++y)
                        for (int x = 0; x < n; ++x) {
                            const double want = field((b.lower[0] + x * b.stride) * h, (b.lower[1] + y * b.stride) * h,
                                                      dim == 3 ? (b.lower[2] + z * b.stride) * h : 0.0);
                            ASSERT_EQ(d.values[0][std::size_t(std::int64_t(k) * d.nodesPerBlock() + x + n * (y + n * z))], want)
                                << "block " << k << " node " << x << "," << y << "," << z;
                        }
            }
            // The reader's blocks, regraded independently.
            std::vector<WabbitBlockId> back;
            for (const auto& b : d.blocks) back.push_back({b.level, b.index});
            expectGradedTiling(back, dim);
        }
}

TEST(WabbitWrite, H5pySeesWabbitsLayout) {
    ScratchDir dir("wabbit_write");
    WabbitShellOptions so;
    so.level = 3;
    const auto tree = wabbitShellTree(so);
    WabbitWriteOptions wo;
    wo.bs = 6;
    wo.ghosts = 1;
    const std::string path = dir.file("s.h5");
    writeWabbit(path, tree, wo, field);
    const std::string N = std::to_string(tree.size());
    wavamr::test::runPython(dir, "import h5py, numpy as np\n"
                                 "f = h5py.File('" + path + "', 'r')\n"
                                 "N = " + N + "\n"
                                 "b = f['blocks']\n"
                                 "assert b.shape == (N, 9, 9, 9) and b.dtype == np.float64, (b.shape, b.dtype)\n"
                                 "assert f['coords_origin'].shape == (N, 3) and f['coords_spacing'].shape == (N, 3)\n"
                                 "assert f['block_treecode_num'].shape == (N,) and f['block_treecode_num'].dtype == np.int64\n"
                                 "for k in ('level', 'refinement_status', 'procs', 'lgt_ids'):\n"
                                 "    assert f[k].shape == (N,) and f[k].dtype == np.int32, k\n"
                                 "a = b.attrs\n"
                                 "assert list(a['block-size']) == [8, 8, 8], a['block-size']\n"
                                 "assert list(a['domain-size']) == [1.0, 1.0, 1.0]\n"
                                 "assert list(a['max_level']) == [3] and list(a['dim']) == [3] and list(a['version']) == [20240410]\n"
                                 "assert list(a['periodic_BC']) == [0, 0, 0] and list(a['total_number_blocks']) == [N]\n"
                                 "assert 'time' in a and 'iteration' in a\n"
                                 "lv = f['level'][:]\n"
                                 "assert lv.max() == 3 and abs(f['coords_spacing'][0, 0] - 1.0 / (2 ** lv[0] * 6)) < 1e-15\n"
                                 "assert abs((np.power(0.5, 3 * lv)).sum() - 1) < 1e-12\n");
}

TEST(WabbitWrite, MemoryFollowsBlocksAndBadInputIsRejected) {
    WabbitWriteOptions wo;
    // J = 8, Bs = 16: ~10^5 blocks of 17^3 nodes (5 GB of values), a few MB of work.
    EXPECT_LT(writeWabbitWorkBytes(200000, wo), std::int64_t(64) << 20);
    EXPECT_LT(wabbitShellTreeWorkBytes(200000), std::int64_t(64) << 20);
    ScratchDir dir("wabbit_write");
    const std::string path = dir.file("bad.h5");
    EXPECT_THROW(writeWabbit(path, {{1, {2, 0, 0}}}, wo, field), InputError);  // outside the domain
    EXPECT_THROW(writeWabbit(path, {}, wo, field), InputError);
    wo.maxLevel = 0;
    EXPECT_THROW(writeWabbit(path, {{1, {0, 0, 0}}}, wo, field), InputError);
    EXPECT_FALSE(std::filesystem::exists(path));
    WabbitShellOptions so;
    so.dim = 4;
    EXPECT_THROW(wabbitShellTree(so), InputError);
}

TEST(WabbitWrite, SampleCommandWritesTheShell) {
    const std::string bin = wavamr::test::wavamrBinary();
    if (bin.empty() || !std::filesystem::exists(bin)) GTEST_FAIL() << "the wavamr executable is missing: '" << bin << "' (build the wavamr target)";
    ScratchDir dir("wabbit_write");
    const std::string path = dir.file("shell.h5");
    std::string out;
    ASSERT_EQ(wavamr::test::runCommand("'" + bin + "' sample wabbit-shell -o '" + path + "' --level 3 --bs 8 --ghosts 1 --json", &out), 0) << out;
    const auto j = nlohmann::json::parse(out);
    WabbitShellOptions so;
    so.level = 3;
    EXPECT_EQ(j["blocks"].get<std::int64_t>(), std::int64_t(wabbitShellTree(so).size()));
    EXPECT_EQ(j["bytes"].get<long long>(), fileBytes(path));
    const WabbitData d = readWabbit({path});
    EXPECT_EQ(d.ghosts, 1);
    EXPECT_EQ(std::int64_t(d.blocks.size()), j["blocks"].get<std::int64_t>());
    // The shell field: 1 on the sphere, small far from it.
    double hi = 0;
    for (double v : d.values[0]) hi = std::max(hi, v);
    EXPECT_GT(hi, 0.5);
    EXPECT_LE(hi, 1.0);
}
