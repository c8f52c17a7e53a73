#pragma once
/// @file render_scene.h
/// What a rendering needs before its first ray: the sampler of the chosen
/// method over a loaded field or a volume (wavelet: direct summation, amr: the
/// completed AMR leaves with their node values, uniform: trilinear on the
/// volume or the decoded field), clipped to a region, the data range and the
/// box the camera frames. `wavamr render` and the Python `wavamr.render` both
/// build their scene here, so that the same options give the same pixels.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "wavamr/amr/tree.h"
#include "wavamr/io/volume.h"
#include "wavamr/pipeline/load.h"
#include "wavamr/pipeline/region.h"
#include "wavamr/render/amr_sampler.h"
#include "wavamr/render/sampler.h"
#include "wavamr/render/transfer_function.h"
#include "wavamr/render/wavelet_sampler.h"

namespace wavamr {

class ClippedSampler;
class VolumeSampler;
struct WabbitData;

/// The method a rendering uses: @p requested ("wavelet", "uniform", "amr") or,
/// when empty, amr for WABBIT blocks, wavelet for other fields, uniform for volumes.
/// @param input named in the messages.
/// @throws InputError for an unknown method, or wavelet/amr asked of a uniform volume.
std::string renderMethod(const std::string& requested, InputKind kind, const std::string& input);

/// Options of RenderScene; the defaults are `wavamr render`'s.
struct SceneOptions {
    std::string method = "wavelet";  ///< wavelet, uniform or amr (renderMethod()). Default wavelet.
    /// uniform on a field: trilinear on this level's grid (-1: the finest). The
    /// field's details above it must already be dropped (LoadOptions::maxLevel). Default -1.
    int maxLevel = -1;
    /// Render only this world box: the samplers are clipped to it, amr builds
    /// the tree of its leaves and their neighbours. Default: all.
    std::optional<Region> region;
    WaveletSamplerOptions wavelet;  ///< the wavelet method's sampler.
    AmrSamplerOptions amr;          ///< the amr method's sampler.
    /// Data range (lo < hi) of a preset transfer function; default: the field's input range (or the volume's).
    std::optional<std::pair<double, double>> range;
};

/// The samplers of one rendering and what `render --json` says of them.
/// Holds references to the field it was built over: that field must outlive
/// the scene. Neither copyable nor movable (the samplers point into it).
class RenderScene {
public:
    /// A scene over a loaded field.
    /// @param field the wavelet field (kept by reference).
    /// @param tree the field's AMR tree when the input gave one (WABBIT
    ///        blocks), else empty: the amr method completes it by bisection.
    /// @param blocks the WABBIT blocks, or null: with them the amr method
    ///        takes its node values from the blocks instead of the inverse transform.
    /// @param input the input's path, named in the messages.
    /// @throws InputError when the region meets no AMR leaf.
    RenderScene(const WaveletField& field, AmrTree tree, const WabbitData* blocks, const SceneOptions& options, const std::string& input);
    /// A scene over a uniform volume (method uniform), kept inside the scene.
    /// @throws InputError when the region is outside the volume.
    RenderScene(Volume volume, const SceneOptions& options);
    ~RenderScene();
    RenderScene(const RenderScene&) = delete;
    RenderScene& operator=(const RenderScene&) = delete;

    /// The sampler to render (clipped to the region when one is given).
    const FieldSampler& sampler() const { return *sampler_; }
    /// The box the camera frames: the sampler's bounds.
    WorldBox bounds() const;
    /// The data range: SceneOptions::range, else the input's; a constant
    /// field's range is widened around its value (a preset needs lo < hi).
    double lo() const { return lo_; }
    double hi() const { return hi_; }  ///< see lo()
    /// The preset transfer function @p preset (MAP[:RAMP]) over the data range,
    /// with peak extinction @p density / the box's largest side.
    TransferFunction transferFunction(const std::string& preset, double density) const;
    /// The method's figures for `render --json` (structure sizes, counts, region).
    const nlohmann::json& figures() const { return figures_; }

private:
    void finish(const SceneOptions& options, double lo, double hi);

    Volume volume_;
    std::unique_ptr<FieldSampler> uniform_;
    std::unique_ptr<WaveletSampler> wavelet_;
    std::unique_ptr<AmrSampler> amr_;
    std::unique_ptr<ClippedSampler> clipped_;
    const FieldSampler* sampler_ = nullptr;
    double lo_ = 0, hi_ = 1;
    nlohmann::json figures_;
};

}  // namespace wavamr
