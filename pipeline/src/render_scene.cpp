#include "wavamr/pipeline/render_scene.h"

#include <algorithm>
#include <cmath>

#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/amr/restrict.h"
#include "wavamr/error.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/pipeline/decode.h"
#include "wavamr/render/clipped_sampler.h"
#include "wavamr/render/volume_sampler.h"

namespace wavamr {

std::string renderMethod(const std::string& requested, InputKind kind, const std::string& input) {
    const bool isField = kind != InputKind::Volume;
    const std::string method = requested.empty() ? (kind == InputKind::Wabbit ? "amr" : isField ? "wavelet" : "uniform") : requested;
    if (method != "wavelet" && method != "uniform" && method != "amr")
        throw InputError("--method: unknown method '" + method + "' (expected wavelet, uniform or amr)");
    const std::string what = input.empty() ? std::string("this input") : input;
    if (method == "amr" && !isField)
        throw InputError(fileMessage(what, "--method amr needs a wavelet field (*.wlt.h5 or WABBIT blocks) to complete into an AMR tree; this input is a "
                                           "uniform volume (use --method uniform, or encode it first)"));
    if (method == "wavelet" && !isField)
        throw InputError(fileMessage(what, "--method wavelet needs a wavelet field (*.wlt.h5 or WABBIT blocks); this input is a uniform volume (use "
                                           "--method uniform, or encode it first)"));
    return method;
}

RenderScene::RenderScene(const WaveletField& field, AmrTree tree, const WabbitData* blocks, const SceneOptions& o, const std::string& input) {
    nlohmann::json& j = figures_;
    if (o.method == "wavelet") {
        wavelet_ = std::make_unique<WaveletSampler>(field, o.wavelet);
        const int c = wavelet_->coarseLevel();
        j["coarse_level"] = c;
        j["coarse_dims"] = {field.grid.count(0, c), field.grid.count(1, c), field.grid.count(2, c)};
        j["blocks"] = wavelet_->blockCount();
        j["details"] = wavelet_->detailCount();
        j["wavelet_nodes"] = wavelet_->nodeCount();
        j["structure_bytes"] = wavelet_->bytes();
        j["cell_cache"] = wavelet_->usesCellCache();
        j["cell_cache_bytes_per_thread"] = wavelet_->cellCacheWorkBytesPerThread();
        j["scaling_cutoff"] = o.wavelet.scalingCutoff;
        j["wavelet_cutoff"] = o.wavelet.waveletCutoff;
        j["screen_space_pixels"] = o.wavelet.screenSpacePixels;
    } else if (o.method == "amr") {
        // As convert: complete by bisection, node set, exact node values.
        // WABBIT blocks give the tree (their cells) and the node values.
        if (tree.corner.empty()) tree = completeByBisection(field);
        if (o.region) {
            // The region's leaves and every leaf that touches them: the
            // hanging-node terms of a leaf come from its neighbours' nodes.
            const AmrTree part = leavesInRegion(tree, fineRegion(*o.region, field));
            if (part.leafCount() == 0) throw InputError(fileMessage(input, "--region: no AMR leaf meets the region"));
            j["region_leaves"] = part.leafCount();
            // The sampler walks a tree that tiles its grid: the rest is
            // covered by the coarsest cells (never sampled: rays stay in the region).
            tree = coarsestTiling(leavesTouchingRegion(tree, regionLeafBounds(part)));
        }
        const AmrNodes nodes = amrNodes(tree);
        const std::vector<double> values = blocks ? wabbitNodeValues(*blocks, nodes) : nodeValues(nodes, field);
        amr_ = std::make_unique<AmrSampler>(tree, nodes, values, field, o.amr);
        j["leaves"] = amr_->leafCount();
        j["hanging_leaves"] = amr_->hangingLeafCount();
        j["hanging_terms_prepared"] = amr_->hangingTermCount();
        j["amr_nodes"] = nodes.count();
        j["leaf_corners"] = amr_->nodeCount();
        j["cropped_corners"] = amr_->extraNodeCount();
        j["structure_bytes"] = amr_->bytes();
        j["conforming"] = o.amr.conforming;
    } else if (o.method == "uniform") {
        if (o.region || (o.maxLevel >= 0 && o.maxLevel < field.grid.maxLevel())) {
            // The level's points over the region only (decode --level --region):
            // memory follows what the view shows; trilinear on that grid.
            std::optional<FineRegion> fr;
            if (o.region) fr = fineRegion(*o.region, field);
            const DecodeBox box = decodeBox(field.grid, o.maxLevel, fr);
            volume_.values = decodeRegion(field, box);
            volume_.dims = box.shape;
            for (std::size_t t = 0; t < 3; ++t) {
                volume_.origin[t] = field.origin[t] + field.spacing[t] * box.first[t];
                volume_.spacing[t] = field.spacing[t] * box.stride[t];
            }
            j["uniform_points"] = box.count();
        } else {
            std::array<int, 3> shape{};
            volume_.values = decode(field, -1, &shape);
            volume_.dims = shape;
            volume_.origin = field.origin;
            volume_.spacing = field.spacing;
        }
        volume_.name = field.name;
        uniform_ = std::make_unique<VolumeSampler>(volume_);
    } else {
        renderMethod(o.method, InputKind::Wavelet, input);  // throws: unknown method
    }
    finish(o, field.inputMin, field.inputMax);
}

RenderScene::RenderScene(Volume volume, const SceneOptions& o) : volume_(std::move(volume)) {
    if (o.method != "uniform") renderMethod(o.method, InputKind::Volume, "");  // throws
    if (volume_.values.empty()) throw InputError("render: the volume holds no values");
    const auto [mn, mx] = std::minmax_element(volume_.values.begin(), volume_.values.end());
    const double lo = *mn, hi = *mx;
    uniform_ = std::make_unique<VolumeSampler>(volume_);
    if (o.region) {
        // A volume's domain check (fields are checked by loadField).
        const GridHierarchy g(volume_.dims, {false, false, false}, 2, 0);
        fineRegion(*o.region, g, volume_.origin, volume_.spacing);
    }
    finish(o, lo, hi);
}

RenderScene::~RenderScene() = default;

void RenderScene::finish(const SceneOptions& o, double lo, double hi) {
    const FieldSampler& whole = wavelet_ ? static_cast<const FieldSampler&>(*wavelet_)
                                : amr_   ? static_cast<const FieldSampler&>(*amr_)
                                         : *uniform_;
    sampler_ = &whole;
    // --region: the sampler's box clipped to it (the camera frames the clipped box).
    if (o.region) {
        WorldBox r;
        r.lo = {o.region->lo[0], o.region->lo[1], o.region->hasZ ? o.region->lo[2] : -INFINITY};
        r.hi = {o.region->hi[0], o.region->hi[1], o.region->hasZ ? o.region->hi[2] : INFINITY};
        clipped_ = std::make_unique<ClippedSampler>(whole, r);
        sampler_ = clipped_.get();
        figures_["region"] = regionText(*o.region);
    }
    if (o.range) {
        lo = o.range->first;
        hi = o.range->second;
    }
    if (!(hi > lo)) {  // constant data: a range around it
        const double pad = std::max(1.0, std::abs(lo)) * 0.5;
        lo -= pad;
        hi += pad;
    }
    lo_ = lo;
    hi_ = hi;
}

WorldBox RenderScene::bounds() const { return sampler_->bounds(); }

TransferFunction RenderScene::transferFunction(const std::string& preset, double density) const {
    return wavamr::presetTransferFunction(preset, lo_, hi_, density / std::max(bounds().largestSide(), 1e-300));
}

}  // namespace wavamr
