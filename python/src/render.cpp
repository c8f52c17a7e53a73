// wavamr.render: the ray caster of `wavamr render` (converter/cmd_render.cpp)
// for one frame, the image handed back as a numpy array instead of a PNG.
//
// The scene (samplers, region clip, data range, preset transfer function) is
// the command's own (wavamr/pipeline/render_scene.h), so that the same options
// give the same pixels; the turntable (--frames) and the movie are the command's alone.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "bindings.h"
#include "wavamr/pipeline/render_scene.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/image.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/transfer_function.h"

namespace wavamr::python {

namespace {

struct RenderArgs {
    std::string method, projection = "perspective", output = "uint8";
    int width = 500, height = 500;
    double azimuth = 0, elevation = 0, zoom = 1, viewAngle = 30, density = 10, step = 0.5, minTransmittance = 1e-3;
    double scalingCutoff = 0, waveletCutoff = 0, screenSpacePixels = 0;
    int coarse = 64, coarseLevel = -1, maxLevel = -1;
    bool alpha = false, fixedStep = false, plainTrilinear = false, skipEmpty = true;
    std::optional<std::pair<double, double>> range;
    std::optional<Region> region;
    Rgb background;
    TransferFunction tf;
    bool tfGiven = false;  ///< tf is a file or curves, not a preset
    std::string preset = "viridis";
};

nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }

/// A volume from a numpy array (nz, ny, nx) / (ny, nx) / (nx,), x fastest.
Volume volumeOf(const py::array& input, const py::object& origin, const py::object& spacing) {
    if (input.ndim() < 1 || input.ndim() > 3) throw InputError("render: the array must have 1, 2 or 3 dimensions");
    auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(input);
    Volume v;
    for (py::ssize_t a = 0; a < input.ndim(); ++a) v.dims[std::size_t(a)] = int(input.shape(input.ndim() - 1 - a));
    v.values.assign(values.data(), values.data() + values.size());
    for (double x : v.values)
        if (!std::isfinite(x)) throw InputError("render: the array holds values that are not finite");
    auto triple = [](const py::object& o, double fill) {
        std::array<double, 3> t{fill, fill, fill};
        if (o.is_none()) return t;
        const auto s = o.cast<std::vector<double>>();
        for (std::size_t a = 0; a < std::min<std::size_t>(3, s.size()); ++a) t[a] = s[a];
        return t;
    };
    v.origin = triple(origin, 0.0);
    v.spacing = triple(spacing, 1.0);
    return v;
}

/// The image and the figures `render --json` gives for it.
std::pair<RadianceImage, nlohmann::json> renderJob(const Field* field, Volume volume, const RenderArgs& a, const ProgressCallback& stop) {
    SceneOptions so;
    so.method = a.method;
    so.maxLevel = a.maxLevel;
    so.region = a.region;
    so.wavelet.coarseSize = a.coarse;
    so.wavelet.coarseLevel = a.coarseLevel;
    so.wavelet.scalingCutoff = a.scalingCutoff;
    so.wavelet.waveletCutoff = a.waveletCutoff;
    so.wavelet.screenSpacePixels = a.screenSpacePixels;
    so.amr.conforming = !a.plainTrilinear;
    so.range = a.range;
    // The field as the command loads it (--max-level, --region): a loaded file
    // is loaded again with them, an encoded array truncated in place.
    LoadedField loaded;
    std::unique_ptr<RenderScene> scene;
    if (field) {
        const LoadedField* use = &field->loaded;
        if (a.maxLevel >= 0 || a.region) {
            loaded = readaptedCopy(*field, 0.0, a.maxLevel, a.region, 0, a.method == "amr");
            use = &loaded;
        }
        scene = std::make_unique<RenderScene>(use->field, use->tree, a.method == "amr" ? use->blocks.get() : nullptr, so, field->path);
    } else {
        scene = std::make_unique<RenderScene>(std::move(volume), so);
    }
    const FieldSampler& s = scene->sampler();
    nlohmann::json j = scene->figures();
    const WorldBox box = scene->bounds();
    const TransferFunction tf = a.tfGiven ? a.tf : scene->transferFunction(a.preset, a.density);

    ViewOptions view;
    view.width = a.width;
    view.height = a.height;
    view.projection = parseProjection(a.projection);
    view.azimuth = a.azimuth;
    view.elevation = a.elevation;
    view.zoom = a.zoom;
    view.viewAngle = a.viewAngle;
    RenderOptions ro;
    ro.stepFactor = a.step;
    ro.adaptive = !a.fixedStep;
    ro.minTransmittance = a.minTransmittance;
    ro.skipEmpty = a.skipEmpty;
    ro.progress = stop;
    const Camera camera = cameraForBounds(box, view);
    RenderStats st;
    RadianceImage img = renderImage(s, camera, tf, ro, &st);
    j["method"] = a.method;
    j["width"] = a.width;
    j["height"] = a.height;
    j["projection"] = projectionName(view.projection);
    j["camera"] = {{"position", vec(camera.position)}, {"focal_point", vec(camera.focalPoint)}, {"view_up", vec(camera.viewUp)},
                   {"view_angle", camera.viewAngle}, {"parallel_scale", camera.parallelScale}};
    j["bounds"] = {box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z};
    j["tf_range"] = {tf.lo, tf.hi};
    j["tf"] = nlohmann::json::parse(transferFunctionJson(tf));
    j["rays"] = st.rays;
    j["samples"] = st.samples;
    j["terminated_rays"] = st.terminated;
    j["skipped_samples"] = st.skipped;
    return {std::move(img), std::move(j)};
}

py::object render(const py::object& input, const py::object& size, const py::object& method, const std::string& projection,
                  double azimuth, double elevation, double zoom, double viewAngle, const py::object& tf, const py::object& range,
                  double density, const py::object& background, bool alpha, int coarse, const py::object& coarseLevel,
                  double scalingCutoff, double waveletCutoff, const py::object& screenSpacePixels, double step, bool fixedStep,
                  bool emptySkip, double minTransmittance, bool plainTrilinear, const py::object& maxLevel, const py::object& region,
                  const std::string& output, bool figures, const py::object& origin, const py::object& spacing) {
    RenderArgs a;
    // The command's checks, in its order and with its messages.
    const auto sz = size.cast<std::vector<int>>();
    if (sz.size() != 2) throw InputError("--size: expected (width, height)");
    for (int v : sz)
        if (v < 1 || v > 16384) throw InputError("--size: width and height must be in 1..16384");
    a.width = sz[0];
    a.height = sz[1];
    a.projection = projection;
    parseProjection(projection);
    a.azimuth = azimuth;
    a.elevation = elevation;
    if (!(zoom > 0) || !std::isfinite(zoom) || zoom > 1e6) throw InputError("--zoom: must be in (0, 1e6]");
    a.zoom = zoom;
    if (!(viewAngle > 0 && viewAngle <= 179)) throw InputError("--view-angle: must be in (0, 179]");
    a.viewAngle = viewAngle;
    if (!(step > 0) || !std::isfinite(step)) throw InputError("--step must be a positive number");
    a.step = step;
    if (!(minTransmittance >= 0 && minTransmittance < 1)) throw InputError("--min-transmittance must be in [0, 1)");
    a.minTransmittance = minTransmittance;
    if (!(density >= 0) || !std::isfinite(density)) throw InputError("--density must be a number >= 0");
    a.density = density;
    if (!screenSpacePixels.is_none()) {
        a.screenSpacePixels = screenSpacePixels.cast<double>();
        if (!(a.screenSpacePixels > 0)) throw InputError("--screen-space-pixels must be positive");
    }
    if (output != "uint8" && output != "radiance") throw InputError("output: '" + output + "' is not uint8 or radiance");
    a.output = output;
    a.alpha = alpha;
    a.coarse = coarse;
    if (coarse < 1 || coarse > 65536) throw InputError("--coarse: must be in 1..65536");
    a.coarseLevel = coarseLevel.is_none() ? -1 : coarseLevel.cast<int>();
    a.scalingCutoff = scalingCutoff;
    a.waveletCutoff = waveletCutoff;
    a.fixedStep = fixedStep;
    a.skipEmpty = emptySkip;
    a.plainTrilinear = plainTrilinear;
    a.maxLevel = maxLevel.is_none() ? -1 : maxLevel.cast<int>();
    a.region = regionOf(region);
    if (py::isinstance<py::str>(background)) a.background = parseRgb(background.cast<std::string>());
    else {
        const auto b = background.cast<std::vector<double>>();
        if (b.size() != 3) throw InputError("--background: expected R,G,B");
        std::string text;
        for (double x : b) text += (text.empty() ? "" : ",") + py::repr(py::float_(x)).cast<std::string>();
        a.background = parseRgb(text);
    }
    if (!range.is_none()) {
        const auto r = range.cast<std::vector<double>>();
        if (r.size() != 2 || !std::isfinite(r[0]) || !std::isfinite(r[1]) || !(r[0] < r[1]))
            throw InputError("--range: expected (LO, HI) with LO < HI");
        a.range = std::make_pair(r[0], r[1]);
    }
    if (py::isinstance<py::dict>(tf)) {
        a.tf = parseTransferFunction(py::module_::import("json").attr("dumps")(tf).cast<std::string>(), "tf");
        a.tfGiven = true;
    } else {
        const std::string name = tf.cast<std::string>();
        if (extensionOf(name) == ".json" || std::filesystem::is_regular_file(name)) {
            a.tf = readTransferFunction(name);
            a.tfGiven = true;
        } else {
            a.preset = name;
        }
    }

    const Field* field = nullptr;
    Volume volume;
    if (py::isinstance<Field>(input)) field = &input.cast<const Field&>();
    else if (py::isinstance<py::array>(input)) volume = volumeOf(input.cast<py::array>(), origin, spacing);
    else throw InputError("render: expected a wavamr.Field or a numpy array");
    const InputKind kind = field ? field->loaded.kind : InputKind::Volume;
    a.method = renderMethod(method.is_none() ? std::string() : method.cast<std::string>(), kind, field ? field->path : std::string());

    auto [img, j] = withoutGil([&](ProgressCallback stop) { return renderJob(field, std::move(volume), a, stop); });
    py::object image;
    if (a.output == "radiance") {
        // I_r, I_g, I_b, 1 - T per pixel (render/image.h), rows top first.
        image = ownedArray(std::move(img.rgba), {py::ssize_t(img.height), py::ssize_t(img.width), 4});
    } else {
        PixelImage px = toPixels(img, a.background, a.alpha);
        auto* held = new std::vector<std::uint8_t>(std::move(px.pixels));
        py::capsule owner(held, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
        image = py::array_t<std::uint8_t>({py::ssize_t(px.height), py::ssize_t(px.width), py::ssize_t(px.channels)}, held->data(), owner);
    }
    if (figures) return py::make_tuple(image, toPython(j));
    return image;
}

}  // namespace

void bindRender(py::module_& m) {
    m.def("render", &render, py::arg("field"), py::kw_only(), py::arg("size") = std::vector<int>{500, 500},
          py::arg("method") = py::none(), py::arg("projection") = "perspective", py::arg("azimuth") = 0.0, py::arg("elevation") = 0.0,
          py::arg("zoom") = 1.0, py::arg("view_angle") = 30.0, py::arg("tf") = py::str("viridis"), py::arg("range") = py::none(),
          py::arg("density") = 10.0, py::arg("background") = std::vector<double>{0, 0, 0}, py::arg("alpha") = false,
          py::arg("coarse") = 64, py::arg("coarse_level") = py::none(), py::arg("scaling_cutoff") = 0.0,
          py::arg("wavelet_cutoff") = 0.0, py::arg("screen_space_pixels") = py::none(), py::arg("step") = 0.5,
          py::arg("fixed_step") = false, py::arg("empty_skip") = true, py::arg("min_transmittance") = 1e-3,
          py::arg("plain_trilinear") = false, py::arg("max_level") = py::none(), py::arg("region") = py::none(),
          py::arg("output") = "uint8", py::arg("figures") = false, py::arg("origin") = py::none(), py::arg("spacing") = py::none(),
          R"doc(
Ray-casts a field (emission-absorption), as ``wavamr render`` does for one frame: the same
options give the same pixels as its PNG.

:param field: a :class:`Field`, or a numpy volume (nz, ny, nx) for method "uniform" (with ``origin``, ``spacing``).
:param size: (width, height) in pixels, each 1..16384. Default (500, 500).
:param method: "wavelet" (direct summation), "amr" (trilinear on the completed AMR leaves) or
    "uniform" (trilinear on the decoded grid). Default: amr for WABBIT input, wavelet for other
    fields, uniform for arrays.
:param projection: "perspective" or "orthographic". Camera: ``azimuth``, ``elevation`` (degrees, as
    vtkCamera), ``zoom`` (> 0), ``view_angle`` (degrees, (0, 179]); defaults 0, 0, 1, 30. The camera
    frames the field's box (or the region) as vtkRenderer::ResetCamera.
:param tf: transfer function: a preset "MAP[:RAMP]" (maps grayscale viridis coolwarm hot rainbow;
    ramps linear quadratic constant tent step), a .json file, or a dict of that JSON. Default "viridis".
:param range: (lo, hi) data range of a preset. Default: the data's range.
:param density: preset opacity: optical depth across the box's largest side. Default 10.
:param background: (r, g, b) in [0, 1] (or 0..255), or "R,G,B". Default black.
:param alpha: RGBA, straight alpha, no background. Default False (RGB).
:param coarse, coarse_level, scaling_cutoff, wavelet_cutoff, screen_space_pixels: wavelet method
    (see ``wavamr render --help``); defaults 64, None, 0, 0, None (exact).
:param step: step as a fraction of the local spacing, default 0.5; ``fixed_step``: the same step
    everywhere; ``empty_skip`` (default True); ``min_transmittance`` (default 1e-3).
:param plain_trilinear: amr: each leaf's own corners only. Default False.
:param max_level: keep no detail finer than this level. ``region``: render only this world box.
:param output: "uint8" (default): (height, width, 3 or 4) uint8, rows top first, as the PNG;
    "radiance": (height, width, 4) float64 I_r, I_g, I_b, 1 - T before quantisation.
:param figures: also return the figures of ``render --json`` (camera, bounds, transfer function, rays...).
:returns: the image (numpy, owning its memory), or (image, figures) with ``figures=True``.)doc");
}

}  // namespace wavamr::python
