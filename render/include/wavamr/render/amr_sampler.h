#pragma once
/// @file amr_sampler.h
/// Ray casting on the AMR tree (`render --method amr`): leaf-to-leaf
/// traversal, trilinear in each leaf from its 8 corner values, continuous
/// across faces with hanging nodes.
///
/// The interpolant. Every AMR node n (a corner of some leaf) carries a
/// hierarchical surplus s_n = u(n) - (mean of its parents), its parents being
/// the 2^k neighbours at +-stride(a, l) along the k axes on which n is odd at
/// its level l (the corners of the smallest edge/face/cell of level l-1 that
/// holds n; they are always nodes). The sampled field is
///     f(x) = sum_n s_n hat_n(x),
/// hat_n the tensor product of 1-D hats of half-width stride(a, l) centred on
/// n. It is a sum of continuous functions, hence continuous everywhere (no
/// seams), and interpolates u at every node. Inside a leaf of level j it is
///     f(x) = trilinear(8 corner values)(x) + sum_{h hanging on the leaf's boundary} s_h hat_h(x),
/// the hanging nodes being the nodes of levels > j on the leaf's faces and
/// edges (the corners of finer neighbours). A leaf with none is exactly the
/// trilinear interpolant of its corners; a coarse leaf next to fine ones takes
/// the fine side's values on the shared face (the fine side's bilinear face
/// interpolant), blending back to its own trilinear within one fine spacing of
/// each hanging node.
///
/// Cropping: bounded axes padded past the input (GridHierarchy::padded()) are
/// rendered from the uncropped tree, so that the construction above holds as
/// is; corners past the input's last index take the field's value there (the
/// inverse transform on the padded grid, FieldEvaluator), the others their
/// nodeValues() value. Rays are clipped to the input's box, the same box as
/// the other samplers'.
///
/// Steps: per leaf, the leaf's smallest world spacing (its level's), so that
/// coarse regions take few samples.
///
/// Speed: each leaf holds its corner values, its hanging nodes' hats
/// (centre, widths, surplus: no look-up while sampling) and bounds of the
/// interpolant over it, for the ray caster's empty-space skipping. A sample's
/// leaf depends on its point only (half-open leaf boxes, as the descent), so
/// the values do not depend on how a ray's samples are batched.
///
/// The ray caster's fast path (march()): each ray's leaves are walked once
/// (the same span ends as span(), each leaf found by a descent started at the
/// previous leaf's level) and its samples taken in them; with
/// MarchSettings::emptyCuts, macro cells (and up to 3 coarser blocks above
/// them) whose bounds meet only zero extinction are crossed at once
/// (docs/rendering.md, "AMR march" and "Empty cuts").

#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/amr/key_index.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/parallel.h"
#include "wavamr/render/sampler.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of AmrSampler.
struct AmrSamplerOptions {
    /// Add the hanging nodes' terms (continuous interpolant). false: plain
    /// trilinear per leaf from its own corners, with seams on faces shared
    /// with finer leaves (kept to measure what the seams cost). Default true.
    bool conforming = true;
    ProgressCallback progress;  ///< optional, while building. Default none.
};

/// The AMR tree as a FieldSampler (see the file comment).
class AmrSampler : public FieldSampler {
public:
    /// @param tree [in] a tree over @p field's grid (completeByBisection(field)).
    /// @param nodes [in] amrNodes(tree).
    /// @param values [in] nodeValues(nodes, field), one per node.
    /// @param field [in] the field: geometry, and the values of corners cut off by cropping.
    /// @param options [in] see AmrSamplerOptions.
    /// @pre the grid is 3-D (at least 2 points per axis). @throws InputError otherwise.
    /// Holds no reference to its arguments.
    AmrSampler(const AmrTree& tree, const AmrNodes& nodes, const std::vector<double>& values, const WaveletField& field,
               const AmrSamplerOptions& options = {});

    WorldBox bounds() const override { return bounds_; }
    double finestStep() const override { return levelStep_.back(); }
    Span span(const RayContext& ray, double t) const override;
    void sample(const RayContext& ray, double t0, double dt, std::int64_t first, int n, double* values,
                SampleCounters& counters) const override;

    /// Value at world point @p p (clamped to the box).
    double value(Vec3 p) const;
    /// Value at fine-grid coordinates @p u (index units, clamped to the padded domain).
    double valueAtFine(const std::array<double, 3>& u) const;
    /// The same value computed the way the sampler did before the hanging
    /// terms were prepared per leaf: each hanging node found by hash look-ups
    /// around u (kept as the reference for tests; slow).
    double valueAtFineByLookup(const std::array<double, 3>& u) const;
    /// Bounds [lo, hi] of the interpolant over the closed leaf that holds
    /// fine coordinates @p u (the empty-space skipping bounds; for tests).
    void leafBoundsAtFine(const std::array<double, 3>& u, double& lo, double& hi) const;
    /// The leaf around ray.at(t): its open ray interval and value bounds (the
    /// corner values and the hanging nodes' values: the interpolant in a leaf
    /// is a convex combination of them).
    bool valueRegion(const RayContext& ray, double t, const TransferLookup& tf, ValueRegion& region) const override;
    /// The ray caster's fast path (FieldSampler::march): each span's leaf is
    /// found once, by a descent that starts at the previous leaf's level, and
    /// the span's samples take it after a box check; the spans, sample
    /// positions, values and compositing are the generic loop's.
    bool march(const RayContext& ray, double t0, double t1, const TransferLookup& tf, const MarchSettings& settings,
               RayComposite& acc, SampleCounters& counters, MarchCounters& marchCounters) const override;
    /// Macro cells whose leaves share one level (span() crosses them at once).
    std::int64_t uniformMacroCells() const;

    std::int64_t leafCount() const { return std::int64_t(leaves_.size()); }
    /// Leaves with hanging nodes on their boundary (the ones that add terms).
    std::int64_t hangingLeafCount() const { return hangingLeaves_; }
    /// Hanging-node terms prepared, summed over the leaves.
    std::int64_t hangingTermCount() const { return std::int64_t(terms_.size()); }
    /// Distinct corner points of the (uncropped) leaves.
    std::int64_t nodeCount() const { return std::int64_t(nodeValue_.size()); }
    /// Corners not among the AMR nodes (cut off by cropping), evaluated from the field.
    std::int64_t extraNodeCount() const { return extraNodes_; }
    /// Bytes of the sampler's arrays.
    std::int64_t bytes() const;

private:
    struct Leaf {
        double v[8];              ///< corner values, corner c = dx + 2 dy + 4 dz
        double minValue, maxValue;///< bounds of the interpolant over the closed leaf
        std::int64_t firstTerm;   ///< the leaf's hanging-node terms: [firstTerm, firstTerm + termCount) of terms_
        std::int32_t termCount;
        std::int32_t lo[3];       ///< lower corner, fine index
        std::uint8_t level;
        std::uint8_t hanging;     ///< 1 if hanging nodes lie on the boundary (and conforming)
    };
    /// A hanging node's hat, prepared once: centre (fine index, unwrapped
    /// next to its leaf), level (its half-widths: the level's strides), surplus.
    struct HangingTerm {
        double surplus;
        std::int32_t centre[3];
        std::int32_t level;
    };
    std::int64_t locate(const double u[3], SampleCounters* counters) const;
    /// The key of the level-@p j cell around @p u (clamped into the grid, as every descent clamps).
    std::uint64_t cellKey(const double u[3], int j) const;
    /// The dense top table's leaf around @p u (>= 0); -1 where that cell is split
    /// (the leaf is finer than topLevel_), -2 when there is no top table.
    std::int64_t topLeaf(const double u[3]) const;
    /// locate() through a one-leaf cache per thread (span, valueRegion and
    /// sample ask for the same leaf in turn); the same leaf as locate().
    std::int64_t locateCached(const double u[3], SampleCounters* counters) const;
    double evaluate(const Leaf& leaf, const double u[3], SampleCounters* counters) const;
    double evaluateByLookup(const Leaf& leaf, const double u[3]) const;
    /// Calls @p emit(centre, level, node) for each hanging node on @p leaf's boundary.
    template <class Emit>
    void forEachHangingNode(const Leaf& leaf, Emit&& emit) const;
    std::int64_t nodeIndex(std::int64_t x, std::int64_t y, std::int64_t z) const;  ///< -1 if not a node

    GridHierarchy grid_;
    std::uint64_t id_ = 0;  ///< distinct per sampler built in this process (the leaf cache's key)
    int J_ = 0;
    WorldBox bounds_;
    std::array<double, 3> origin_{}, inverseSpacing_{}, spacing_{};
    std::array<int, 3> extent_{};     ///< fine length of the padded domain per axis
    std::array<bool, 3> periodic_{};
    std::vector<std::array<int, 3>> stride_;      ///< per level
    std::vector<std::array<int, 3>> cells_;       ///< level-j cells per axis
    std::vector<std::array<bool, 3>> refines_;    ///< per level
    std::vector<double> levelStep_;               ///< world step per level
    std::vector<std::array<double, 3>> inverseStride_;  ///< per level: 1 / stride
    /// Per level < J: the cells that have finer leaves (cell index x fastest over cells_).
    std::vector<KeyIndex> split_;
    /// Per level: the cells that are leaves; a cell's rank is its leaf's index within the level.
    std::vector<KeyIndex> leafCells_;
    std::vector<std::int64_t> levelOffset_;
    std::vector<Leaf> leaves_;
    std::vector<HangingTerm> terms_;
    /// The descent's shortcut: per cell of level topLevel_ (x fastest) the leaf
    /// that covers it, or -1 where it is split. Its level is the finest whose
    /// cells are at most max(4096, 2 x leaves): memory follows the leaves.
    int topLevel_ = 0;
    std::vector<std::int32_t> top_;
    /// Macro cells (the cells of level macroLevel_, about leaves / 8 of them):
    /// the level of their leaves where all have one (else -1), so that span()
    /// crosses them at once, and the bounds over their leaves, so that an
    /// empty one is skipped at once.
    int macroLevel_ = 0;
    std::vector<std::int8_t> macroLeafLevel_;
    std::vector<std::array<double, 2>> macroBounds_;
    /// Bounds over the cells of levels macroLevel_ - 1, - 2, - 3 (those >= 0),
    /// from the macro cells' (march()'s empty blocks: crossed at once).
    std::vector<std::vector<std::array<double, 2>>> coarseBounds_;
    std::int64_t macroCell(const double u[3]) const;
    std::int64_t macroCell(const double u[3], std::int64_t cell[3]) const;  ///< also its cell coordinates
    /// span()'s point: ray.at(t) in fine units, nudged past a face along the ray's direction, clamped.
    void spanPoint(const RayContext& ray, double t, double u[3]) const;
    /// span()'s end in macro cell @p m (of one level) and in leaf @p L, from @p t.
    double macroExit(const RayContext& ray, const std::int64_t cell[3], double t) const;
    double leafExit(const RayContext& ray, const Leaf& L, double t) const;
    double cellExit(const RayContext& ray, int level, const std::int64_t cell[3], double t) const;  ///< the same for a cell of @p level
    /// The leaf locate() finds, its descent started at @p level (in: a guess,
    /// e.g. the previous leaf's level; out: the leaf's level).
    std::int64_t locateNear(const double u[3], int& level, SampleCounters* counters) const;
    /// The ray's interval in the world box of fine corners lo .. lo + size (open, shrunk by the margin).
    bool boxInterval(const RayContext& ray, double t, const std::int64_t lo[3], const int size[3], double& enter, double& exit) const;
    KeyIndex nodeIndex_;                          ///< leaf corners, padded fine index (periodic wrapped)
    std::vector<double> nodeValue_, surplus_;
    std::int64_t hangingLeaves_ = 0, extraNodes_ = 0;
};

}  // namespace wavamr
