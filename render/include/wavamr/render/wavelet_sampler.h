#pragma once
/// @file wavelet_sampler.h
/// Direct wavelet summation during ray casting: the data structure of section
/// 5.3 of the seed paper (Figure 2).
///
/// A partial inverse transform gives the values of the coarse level L (the
/// level whose grid is closest to coarseSize points per axis). The cells of the
/// level-L grid are the coarse blocks; each block is a CoarseMeshNode that holds
/// the 8 level-L scaling coefficients at its corners (redundantly, for cache
/// coherence) and an array of WaveletNodes: every kept detail of a level above
/// L whose support (as cut off) overlaps the block, not only those inside it,
/// sorted by level, family and index. A sample x in block b is
///     f(x) = sum_k c^L_k phi^L_k(x) + sum_{j>L} sum_{nodes of b} d^j_k psi^j_k(x),
/// the 1-D factors of phi and psi read from tables of the exact functions
/// sampled on the fine grid (wavamr::AxisBasis), linear in between.
/// Without cutoffs this equals the trilinear interpolant of decode(field).
///
/// Cutoffs (as EvaluateOptions): a factor phi(xi) along an axis is taken as 0
/// for |xi| > xi_0, xi in units of that function's level spacing. A scaling
/// cutoff of at most 1 leaves exactly the block's 8 corner coefficients.
///
/// Step lengths: per block, the spacing of the finest level among its wavelet
/// nodes; where there are none, of the finest level <= L whose details reach
/// the block (options.coarseSteps; else level L's). Screen space: levels whose
/// wavelet support is narrower than screenSpacePixels pixels at the sample are
/// skipped, and the step follows the finest level kept.

#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/render/sampler.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of WaveletSampler.
struct WaveletSamplerOptions {
    /// Coarse mesh size: the level whose grid is closest to this many points
    /// per axis (chooseCoarseLevel). Default 64.
    int coarseSize = 64;
    /// Coarse level to use instead (0..J); negative: from coarseSize. Default -1.
    int coarseLevel = -1;
    /// Support cutoff xi_0 of the scaling functions (level spacings); 0: exact. Default 0.
    double scalingCutoff = 0.0;
    /// Support cutoff xi_0 of the wavelets; 0: exact. Default 0.
    double waveletCutoff = 0.0;
    /// Screen-space rule: skip the wavelets of levels whose support projects
    /// to fewer than this many pixels; 0: off. Default 0.
    double screenSpacePixels = 0.0;
    /// Sample through the per-thread cell cache (exact mode only: ignored with
    /// cutoffs): the field's values at the fine points of a cell of at most
    /// kCacheCell^3 fine cells inside one block are summed once, separably, and
    /// a sample is the trilinear interpolation of its cell's values. That is
    /// the direct summation's value up to round-off, since every 1-D factor is
    /// linear between fine points. false: every sample is summed directly
    /// (the reference, value()). Default true.
    bool cellCache = true;
    /// Steps below the coarse level: a block without wavelets above L takes
    /// the step of the finest level <= L whose details reach it (level 0's
    /// where none do), as the AMR method's leaves do, instead of level L's.
    /// Moves the sample positions (not the field). Default true.
    bool coarseSteps = true;
    ProgressCallback progress;  ///< optional, while building
};

/// A coarse block (paper: CoarseMeshNode).
struct CoarseMeshNode {
    /// Level-L values at the corners, corner c = dx + 2 dy + 4 dz.
    double scaling[8];
    /// First of the block's wavelet nodes.
    std::int64_t firstNode;
    /// Finest level among the block's wavelet nodes (L when there are none).
    std::int32_t finestLevel;
};

/// A wavelet overlapping a block (paper: WaveletNode).
struct WaveletNode {
    double coefficient;
    /// Index on its level's grid per axis: fine index / stride. On periodic axes
    /// the image of the centre nearest the block (may lie outside 0..count-1).
    std::int32_t k[3];
    std::uint8_t level;   ///< global level j
    std::uint8_t family;  ///< 1..7: axes on which the index is odd
};

/// The level of @p grid whose point counts are closest to @p n per axis (the
/// smallest sum over the axes of |log(count / n)|; ties to the finer level).
int chooseCoarseLevel(const GridHierarchy& grid, int n);

class WaveletSampler : public FieldSampler {
public:
    /// Builds the coarse mesh and the per-block wavelet arrays.
    /// @pre the field is 3-D (every axis at least 2 points). The field must
    /// outlive the sampler. @throws InputError for a 1-D/2-D field or bad options.
    explicit WaveletSampler(const WaveletField& field, const WaveletSamplerOptions& options = {});

    WorldBox bounds() const override { return bounds_; }
    double finestStep() const override { return finestStep_; }
    Span span(const RayContext& ray, double t) const override;
    void sample(const RayContext& ray, double t0, double dt, std::int64_t first, int n, double* values,
                SampleCounters& counters) const override;

    /// Field value at fine-grid coordinates (index units, 0..size-1 per axis)
    /// by direct summation (the reference), no screen-space rule.
    /// @param[in,out] counters optional.
    /// @param jmax finest level summed; negative (default): all levels.
    double value(double x, double y, double z, SampleCounters* counters = nullptr, int jmax = -1) const;

    int coarseLevel() const { return L_; }
    std::array<int, 3> blockDims() const { return nb_; }
    std::int64_t blockCount() const { return std::int64_t(blocks_.size()); }
    std::int64_t nodeCount() const { return std::int64_t(nodes_.size()); }
    std::int64_t detailCount() const { return details_; }  ///< details above level L
    const CoarseMeshNode& block(std::int64_t b) const { return blocks_[std::size_t(b)]; }
    /// The level whose step block @p b takes (its finest wavelet level above
    /// L; without those, see WaveletSamplerOptions::coarseSteps).
    int blockStepLevel(std::int64_t b) const { return stepLevel_[std::size_t(b)]; }
    /// Wavelet nodes of block @p b on level j: [first, last).
    void levelRange(std::int64_t b, int j, std::int64_t& first, std::int64_t& last) const;
    const std::vector<WaveletNode>& nodes() const { return nodes_; }
    /// Bytes held by the coarse mesh, the wavelet nodes and the tables.
    std::int64_t bytes() const;
    /// Fine cells per axis of a cache cell: min(block size, kCacheCell).
    std::array<int, 3> cacheCellSize() const { return cellSize_; }
    /// Whether sample() goes through the cell cache (options.cellCache, exact mode).
    bool usesCellCache() const { return useCache_; }
    /// Bytes of the per-thread cell cache that sample() allocates on a
    /// thread's first call (256..kCacheEntries cells, about 1 MB, of (C+1)^3
    /// values and their keys, plus the fill scratch); 0 without the cache.
    /// Independent of the grid size: it follows the cache cell size only.
    std::int64_t cellCacheWorkBytesPerThread() const;
    /// Field value at fine-grid coordinates through the cell cache (as
    /// sample() computes it), with levels up to @p jmax. For tests: equals
    /// value() up to round-off. @pre usesCellCache().
    double cachedValue(double x, double y, double z, int jmax) const;
    /// Fine cells per axis of a cache cell at most (a power of two).
    static constexpr int kCacheCell = 4;
    /// Cells held per thread at most (direct-mapped; a power of two).
    static constexpr int kCacheEntries = 4096;
    /// Bounds [lo, hi] of the sampled field over block @p b (any screen-space
    /// subset of its wavelets included): the level-L part within
    /// m +- r Lambda (m, r the mid-point and half-range of the coefficients whose
    /// functions reach the block, Lambda the largest sum of |phi_k| anywhere;
    /// the functions sum to 1), the wavelets within +- sum |d| max|psi|.
    /// Exact supports only (no cutoffs); otherwise lo = -inf, hi = inf.
    void blockBounds(std::int64_t b, double& lo, double& hi) const;
    /// The block around ray.at(t): its open ray interval and blockBounds().
    bool valueRegion(const RayContext& ray, double t, const TransferLookup& tf, ValueRegion& region) const override;

private:
    /// Exact 1-D functions of one axis-local level, sampled at fine offsets
    /// -halfWidth..halfWidth from their centres.
    struct LevelTable {
        int stride = 1, count = 1, halfWidth = 1;
        double inverseStride = 1;  ///< 1 / stride (a power of two: exact)
        bool wrapCheck = false;   ///< periodic and wide: node indices need reducing mod count
        double radius = 1;        ///< support radius in fine cells (exact: reach + 1)
        std::vector<double> values;  ///< count x (2*halfWidth + 1)
        std::vector<int> nonzeroLo, nonzeroHi;  ///< per function: first/last offset with a nonzero sample
        double lookup(int kw, double offset) const;
    };
    /// Candidate functions of one axis at a sample: k = kmin .. kmin+n-1.
    struct Candidates {
        int kmin = 0, n = 0;
        int* kw;      ///< index reduced onto 0..count-1
        double* v;    ///< function values
    };
    void candidates(int a, int j, double u, double cutoff, Candidates& c) const;
    double evaluate(const double u[3], int jmax, double* scratch, int* iscratch, SampleCounters& c) const;
    /// Values at the (C0+1)(C1+1)(C2+1) fine points of the cache cell with
    /// fine origin @p origin in block @p b, levels up to @p jtop (x fastest);
    /// @p terms: wavelet nodes that reach the cell.
    void fillCell(std::int64_t b, const int origin[3], int jtop, double* out, std::int32_t& terms) const;
    struct CellCache;
    CellCache& threadCache() const;  ///< this thread's cache, reset if it held another sampler's cells
    /// The cell of the previous sample of a run, its values and counts.
    struct CellCursor {
        int gc[3] = {-1, -1, -1};
        int origin[3] = {0, 0, 0};
        int jmax = -1;
        const double* values = nullptr;
        std::int64_t terms = 0, visited = 0, skipped = 0;
    };
    double cachedSample(const double u[3], int jmax, CellCache& cache, CellCursor& cur, SampleCounters& c) const;
    int allowedLevel(double footprint) const;
    std::int64_t blockOf(const double u[3]) const;

    const WaveletField& field_;
    WaveletSamplerOptions opt_;
    int L_ = 0, J_ = 0;
    std::array<int, 3> nb_{1, 1, 1};       ///< blocks per axis
    std::array<int, 3> blockSize_{1, 1, 1};///< fine cells per block (level-L stride)
    std::array<int, 3> coarseCount_{1, 1, 1};
    std::array<bool, 3> periodic_{};
    std::array<int, 3> fineSize_{1, 1, 1};
    std::array<std::vector<LevelTable>, 3> tables_;  ///< by axis-local level
    std::vector<double> coarse_;                     ///< level-L grid values (for wide scaling supports)
    std::vector<CoarseMeshNode> blocks_;
    std::vector<std::array<double, 2>> blockBounds_;  ///< per block: lo, hi (empty: no bounds)
    void buildBlockBounds();
    void buildStepLevels();
    std::vector<std::int8_t> stepLevel_;    ///< per block: the level whose step it takes
    std::vector<std::int64_t> levelStart_;  ///< per block, J-L+1 offsets into nodes_
    std::vector<WaveletNode> nodes_;
    std::vector<double> levelStep_;         ///< world step of level j (index j)
    std::vector<double> levelSupport_;      ///< world support width of level j's wavelets
    /// Macro cells of kMacro^3 blocks: the range of the blocks' finest levels,
    /// so that a ray crosses a region of uniform step in one span.
    static constexpr int kMacro = 8;
    std::array<int, 3> nm_{1, 1, 1};
    std::vector<std::int32_t> macroMin_, macroMax_;
    std::vector<std::array<double, 2>> macroBounds_;  ///< per macro cell: the union of its blocks' bounds
    std::array<double, 3> inverseBlock_{1, 1, 1};  ///< 1 / block size (fine cells)
    std::int64_t details_ = 0;
    int maxCandidates_ = 1;
    bool useCache_ = false;
    std::array<int, 3> cellSize_{1, 1, 1};       ///< fine cells per axis of a cache cell
    std::array<int, 3> cellsPerBlock_{1, 1, 1};  ///< cache cells per block and axis
    int cellPoints_ = 8;                          ///< values per cache cell
    std::array<int, 3> cellCount_{1, 1, 1};      ///< cache cells per axis over the whole grid
    std::array<double, 3> inverseCell_{1, 1, 1}; ///< 1 / cell size
    std::uint64_t serial_ = 0;                    ///< identifies this sampler to the per-thread caches
    WorldBox bounds_;
    double finestStep_ = 1;
};

}  // namespace wavamr
