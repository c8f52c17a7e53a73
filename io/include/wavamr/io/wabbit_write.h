#pragma once
/// @file wabbit_write.h
/// A writer of synthetic WABBIT files (the layout readWabbit reads, docs/formats.md)
/// for tests and benchmarks: an octree (quadtree in 2-D) of blocks refined around
/// a sphere, 2:1 graded, with an analytic field sampled at the block nodes.
///
/// Blocks are written in batches (hyperslabs of the chunked `blocks` dataset), so
/// memory follows the number of blocks (a few dozen bytes each), not the data:
/// a level-8 tree of ~10^5 blocks of 17^3 nodes (a 5 GB file) is written in a few MB.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace wavamr {

/// One block of a WABBIT tree.
struct WabbitBlockId {
    int level = 0;                      ///< tree level L (0: one block for the domain)
    std::array<int, 3> index{0, 0, 0};  ///< block index on its level, (x, y, z), each in 0 .. 2^L - 1
};

/// Options of wabbitShellTree().
struct WabbitShellOptions {
    int dim = 3;                                ///< 2 (quadtree, z unused) or 3. Default 3.
    int level = 4;                              ///< J: level of the blocks the sphere crosses (0..20). Default 4.
    int minLevel = 1;                           ///< coarsest level of any block (0..level). Default 1.
    std::array<double, 3> centre{0.5, 0.5, 0.5};///< sphere centre, in domain units. Default the cube's centre.
    double radius = 0.3;                        ///< sphere radius, in domain units. Default 0.3.
    std::array<double, 3> domain{1, 1, 1};      ///< domain size per axis. Default the unit cube.
    std::array<bool, 3> periodic{false, false, false};  ///< grading wraps on these axes. Default none.
};

/// Leaves of the tree refined to opt.level wherever the sphere |p - centre| = radius
/// crosses a block (closed box), then graded: blocks that touch (across a face,
/// an edge or a corner; across periodic boundaries too) differ by at most one
/// level. Sorted by tree code (Morton order).
/// @throws InputError for options out of range.
std::vector<WabbitBlockId> wabbitShellTree(const WabbitShellOptions& options);

/// True if the blocks tile the domain without overlap (their volumes sum to it
/// and no block lies inside another) and any two that touch differ by at most one
/// level (faces, edges, corners; periodic axes wrap). A validator written from the
/// definition, by pairs of neighbouring fine cells (at most 2^(D*finest level) of them).
/// @param[out] why if given, the first violation found.
bool isGradedTree(const std::vector<WabbitBlockId>& blocks, int dim, std::array<bool, 3> periodic = {false, false, false},
                  std::string* why = nullptr);

/// Layout and attributes of a WABBIT file to write.
struct WabbitWriteOptions {
    int dim = 3;                              ///< 2 or 3. Default 3.
    int bs = 16;                              ///< cells per block per axis (Bs; Bs + 1 nodes). >= 2. Default 16.
    int ghosts = 0;                           ///< ghost layers stored around each block (WABBIT's g). Default 0.
    std::array<double, 3> domain{1, 1, 1};    ///< `domain-size`. Default the unit cube.
    std::array<bool, 3> periodic{false, false, false};  ///< `periodic_BC`; ghost nodes wrap on these axes. Default none.
    int maxLevel = -1;                        ///< `max_level` (the tree codes' depth); negative: the finest block level. Default -1.
    double time = 0.0;                        ///< `time`. Default 0.
    int iteration = 0;                        ///< `iteration`. Default 0.
    int version = 20240410;                   ///< `version` (the numeric tree-code layout). Default 20240410.
    int batchBlocks = 256;                    ///< blocks sampled and written at once (>= 1). Default 256.
};

/// Field value at a world point (x, y, z); z is 0 in 2-D.
using WabbitFunction = std::function<double(double x, double y, double z)>;

/// What writeWabbit() wrote.
struct WabbitWriteSummary {
    std::int64_t blocks = 0;
    std::vector<std::int64_t> blocksPerLevel;  ///< [L]: blocks of level L
    std::int64_t bytes = 0;                    ///< size of the file
    std::int64_t workBytes = 0;                ///< writeWabbitWorkBytes() of this call
};

/// Writes @p blocks with values f sampled at every stored node, in WABBIT's
/// current layout: datasets `blocks` (N, [nz,] ny, nx) float64 with nx = Bs + 2g + 1,
/// chunked one block a chunk; `coords_origin`, `coords_spacing` (N, dim), columns
/// reversed (z, y, x); `block_treecode_num` int64; `level`, `refinement_status`,
/// `procs`, `lgt_ids` int32; attributes of `blocks`: `block-size` (Bs + 2g per axis,
/// 1 for the unused one), `domain-size`, `time`, `iteration`, `total_number_blocks`,
/// `periodic_BC`, `symmetry_BC`, `version`, `max_level`, `dim`.
/// Node (i, j, k) of a level-L block at index b, i in -g .. Bs + g, lies at
/// x = (b Bs + i) 2^(Lmax - L) h, h = domain / (2^Lmax Bs), the same double for
/// every block that holds the node (so shared nodes agree exactly); on periodic
/// axes the fine index wraps first. Written to a temporary name and renamed.
/// @throws InputError for bad options, blocks outside the domain or levels above max_level.
/// @throws RuntimeError on a write failure (no file left behind).
WabbitWriteSummary writeWabbit(const std::string& path, const std::vector<WabbitBlockId>& blocks, const WabbitWriteOptions& options,
                               const WabbitFunction& f);

/// Work memory of writeWabbit, in bytes: one batch of block values plus the
/// per-block metadata datasets, for @p blocks blocks.
std::int64_t writeWabbitWorkBytes(std::int64_t blocks, const WabbitWriteOptions& options);

/// Work memory of wabbitShellTree, in bytes, for a result of @p blocks blocks.
std::int64_t wabbitShellTreeWorkBytes(std::int64_t blocks);

}  // namespace wavamr
