// wavamr render INPUT -o IMAGE.png [--method wavelet|uniform|amr] [--size WxH] [camera] [transfer function]
#include <tbb/global_control.h>

#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli.h"
#include "wavamr/pipeline/load.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/region.h"
#include "wavamr/pipeline/render_scene.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/png.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/transfer_function.h"

namespace wavamr::cli {

namespace {
struct RenderArgs {
    Common common;
    std::string input, output, method, size = "500x500", projection = "perspective", tf = "viridis", range,
                background = "0,0,0", dims, dtype, endian = "little", region;
    double azimuth = 0, elevation = 0, zoom = 1, viewAngle = 30, density = 10, step = 0.5, minTransmittance = 1e-3;
    double scalingCutoff = 0, waveletCutoff = 0, screenSpacePixels = 1;
    int coarse = 64, coarseLevel = -1, maxLevel = -1, frames = 1;
    double orbit = 360;
    bool alpha = false, screenSpace = false, fixedStep = false, plainTrilinear = false, noSkip = false, directSum = false, noCoarseSteps = false,
         genericMarch = false, noEmptyCuts = false;
};

constexpr int kMaxSize = 16384;

void parseSize(const std::string& s, int& w, int& h) {
    const auto x = s.find_first_of("xX");
    auto num = [&](const std::string& t) {
        char* end = nullptr;
        const long v = std::strtol(t.c_str(), &end, 10);
        if (t.empty() || *end != '\0') throw InputError("--size: '" + s + "' is not WxH (e.g. 500x500)");
        if (v < 1 || v > kMaxSize)
            throw InputError("--size: '" + s + "': width and height must be in 1.." + std::to_string(kMaxSize));
        return int(v);
    };
    if (x == std::string::npos) w = h = num(s);
    else {
        w = num(s.substr(0, x));
        h = num(s.substr(x + 1));
    }
}

void parseRange(const std::string& s, double& lo, double& hi) {
    const auto c = s.find(',');
    char *e1 = nullptr, *e2 = nullptr;
    if (c != std::string::npos) {
        const std::string a = s.substr(0, c), b = s.substr(c + 1);
        lo = std::strtod(a.c_str(), &e1);
        hi = std::strtod(b.c_str(), &e2);
        if (!a.empty() && !b.empty() && *e1 == '\0' && *e2 == '\0' && std::isfinite(lo) && std::isfinite(hi) && lo < hi) return;
    }
    throw InputError("--range: '" + s + "' is not LO,HI with LO < HI");
}

nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }

constexpr int kMaxFrames = 100000;

/// Frame @p i of a --frames sequence: OUT.png -> OUT_0000.png (4 digits at least).
std::string frameName(const std::string& output, int i) {
    const std::filesystem::path p(output);
    char num[16];
    std::snprintf(num, sizeof num, "_%04d", i);
    return (p.parent_path() / (p.stem().string() + num + p.extension().string())).string();
}

/// An executable named @p name on PATH, or "".
std::string findOnPath(const std::string& name) {
    const char* path = std::getenv("PATH");
    if (!path) return {};
    std::string dirs(path);
    std::size_t b = 0;
    while (b <= dirs.size()) {
        const std::size_t e = std::min(dirs.find(':', b), dirs.size());
        const std::filesystem::path cand = std::filesystem::path(e > b ? dirs.substr(b, e - b) : ".") / name;
        std::error_code ec;
        if (std::filesystem::is_regular_file(cand, ec) && access(cand.c_str(), X_OK) == 0) return cand.string();
        b = e + 1;
    }
    return {};
}

/// Quotes @p s for /bin/sh.
std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// CPU time of the whole process (all threads), for timings on a shared machine.
double processCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

void addRenderCommand(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Ray-cast a wavelet field or a uniform volume into a PNG (emission-absorption)");
    cmd->add_option("input", a->input, "A *.wlt.h5 field, or a volume: .npy, .raw (with --dims/--dtype), .vti, .nrrd/.nhdr, FILE.h5:/dataset")->required();
    cmd->add_option("-o,--output", a->output, "Output image (.png)")->required();
    cmd->add_option("--method", a->method, "wavelet (direct summation, *.wlt.h5 only), uniform (trilinear on the volume or the decoded field) or amr (default: wavelet for fields, uniform for volumes)");
    cmd->add_option("--size", a->size, "Image size WxH, each 1..16384 (default 500x500)");
    cmd->add_option("--projection", a->projection, "perspective or orthographic (default perspective)");
    cmd->add_option("--azimuth", a->azimuth, "Camera azimuth in degrees, as vtkCamera::Azimuth (default 0)")->check(finiteIn(-1e6, 1e6));
    cmd->add_option("--elevation", a->elevation, "Camera elevation in degrees, as vtkCamera::Elevation (default 0)")->check(finiteIn(-1e6, 1e6));
    cmd->add_option("--zoom", a->zoom, "Zoom factor, as vtkCamera::Zoom, in (0, 1e6] (default 1)")->check(finiteAbove(0, 1e6));
    cmd->add_option("--view-angle", a->viewAngle, "Vertical view angle in degrees, in (0, 179] (default 30)")->check(finiteAbove(0, 179));
    cmd->add_option("--tf", a->tf, "Transfer function: a preset MAP[:RAMP] (maps grayscale viridis coolwarm hot rainbow; ramps linear quadratic constant tent step) or a .json file (default viridis)");
    cmd->add_option("--range", a->range, "Data range LO,HI of a preset (default: the data's range)");
    cmd->add_option("--density", a->density, "Preset opacity: peak extinction = DENSITY / largest side of the box, i.e. the optical depth across it, in [0, 1e9] (default 10)")
        ->check(finiteIn(0, 1e9));
    cmd->add_option("--background", a->background, "Background colour R,G,B in [0,1] (or 0..255) (default 0,0,0)");
    cmd->add_flag("--alpha", a->alpha, "Write RGBA (straight alpha, no background) instead of RGB");
    cmd->add_option("--coarse", a->coarse, "wavelet: coarse mesh of the level closest to N points per axis, 1..65536 (default 64)")->check(finiteIn(1, 65536));
    cmd->add_option("--max-level", a->maxLevel, "keep no detail finer than this level; uniform on a field: trilinear on that level's grid (default: all)")->check(CLI::Range(0, 30));
    cmd->add_option("--region", a->region, "Render only this box, X0,X1,Y0,Y1,Z0,Z1 in world coordinates (2-D: X0,X1,Y0,Y1): the camera frames it, "
                                           "rays cross only it; amr builds the tree of its leaves, a WABBIT file is read only there (default: all)");
    cmd->add_option("--coarse-level", a->coarseLevel, "wavelet: use this level as the coarse mesh instead of --coarse, 0..30")->check(finiteIn(0, 30));
    cmd->add_option("--scaling-cutoff", a->scalingCutoff, "wavelet: support cutoff of the scaling functions in level spacings, in [0, 1000]; 0 exact (default 0; the paper used 1)")
        ->check(finiteIn(0, 1000));
    cmd->add_option("--wavelet-cutoff", a->waveletCutoff, "wavelet: support cutoff of the wavelets, in [0, 1000]; 0 exact (default 0; the paper used 2)")->check(finiteIn(0, 1000));
    cmd->add_flag("--screen-space", a->screenSpace, "wavelet: skip wavelets whose support projects below --screen-space-pixels pixels");
    cmd->add_option("--screen-space-pixels", a->screenSpacePixels, "wavelet: pixel threshold of --screen-space, in (0, 1e6] (default 1)")->check(finiteAbove(0, 1e6));
    cmd->add_flag("--plain-trilinear", a->plainTrilinear, "amr: trilinear from each leaf's own corners only (seams on faces shared with finer leaves), to measure what the hanging-node terms change");
    cmd->add_flag("--direct-sum", a->directSum, "wavelet: sum every sample's scaling functions and wavelets directly instead of through the "
                                                "per-thread cell cache (same values to round-off: to measure what the cache saves)");
    cmd->add_flag("--no-coarse-steps", a->noCoarseSteps, "wavelet: blocks without wavelets above the coarse level take that level's step, not the step "
                                                         "of the finest coarser level whose details reach them (main's sample positions before issue 13's second round)");
    cmd->add_option("--step", a->step, "Step length as a fraction of the local level's spacing, in [0.001, 100] "
                                       "(smaller steps cost time without changing the image) (default 0.5)")
        ->check(finiteIn(1e-3, 100));
    cmd->add_flag("--fixed-step", a->fixedStep, "Same step everywhere (--step times the finest spacing) instead of adaptive steps");
    cmd->add_flag("--no-empty-skip", a->noSkip, "Take every sample, also where the field's bounds meet only zero opacity (the image is the same: to measure what empty-space skipping saves)");
    cmd->add_flag("--generic-march", a->genericMarch, "amr: march rays by the ray caster's generic loop (the sampler asked per span, region "
                                                      "and run of samples) instead of the AMR sampler's own leaf walk (the same image: to measure what the walk saves)");
    cmd->add_flag("--no-empty-cuts", a->noEmptyCuts, "amr: spans run on through blocks of leaves with no opacity, as in --generic-march (the generic "
                                                      "loop's sample positions, byte for byte), instead of ending there so that such blocks are crossed at once");
    cmd->add_option("--min-transmittance", a->minTransmittance, "Early ray termination below this transmittance, in [0, 1); 0 never (default 1e-3)")->check(finiteIn(0, 1));
    cmd->add_option("--frames", a->frames, "Turntable: render N frames in one process (setup paid once), azimuth advancing by --orbit / N per frame; "
                                           "writes OUT_0000.png ... (and OUT.mp4 when ffmpeg is on PATH); --json gives the seconds of each frame (default 1)");
    cmd->add_option("--orbit", a->orbit, "Turntable: degrees of azimuth the --frames sequence turns through, -36000..36000 (default 360)");
    cmd->add_option("--dims", a->dims, ".raw only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw only: uint8 int8 uint16 int16 uint32 int32 float32 float64");
    cmd->add_option("--endian", a->endian, ".raw only: little or big (default little)")->check(CLI::IsMember({"little", "big"}));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        ThreadScope threads(a->common.threads);
        Stopwatch total;
        // Options first, so that bad usage fails before any work.
        if (extensionOf(a->output) != ".png") throw InputError(fileMessage(a->output, "render writes .png images"));
        checkOutputPath(a->output);
        refuseOverwrite(a->output, {a->input});
        if (extensionOf(a->tf) == ".json" || std::filesystem::is_regular_file(a->tf)) refuseOverwrite(a->output, {a->tf});
        ViewOptions view;
        parseSize(a->size, view.width, view.height);
        view.projection = parseProjection(a->projection);
        view.azimuth = a->azimuth;
        view.elevation = a->elevation;
        view.zoom = a->zoom;
        view.viewAngle = a->viewAngle;
        const Rgb background = parseRgb(a->background);
        if (!(a->step > 0) || !std::isfinite(a->step)) throw InputError("--step must be a positive number");
        if (!(a->minTransmittance >= 0 && a->minTransmittance < 1)) throw InputError("--min-transmittance must be in [0, 1)");
        if (!(a->density >= 0) || !std::isfinite(a->density)) throw InputError("--density must be a number >= 0");
        if (a->screenSpace && !(a->screenSpacePixels > 0)) throw InputError("--screen-space-pixels must be positive");
        if (a->frames < 1 || a->frames > kMaxFrames)
            throw InputError("--frames must be in 1.." + std::to_string(kMaxFrames) + " (got " + std::to_string(a->frames) + ")");
        if (!std::isfinite(a->orbit) || std::abs(a->orbit) > 36000) throw InputError("--orbit must be a number of degrees in -36000..36000");
        std::optional<Region> region;
        if (!a->region.empty()) region = parseRegion(a->region);
        const bool tfFile = extensionOf(a->tf) == ".json" || std::filesystem::is_regular_file(a->tf);
        TransferFunction tf;
        if (tfFile) tf = readTransferFunction(a->tf);

        // Input kind and method: any field input (a wavelet file, WABBIT
        // blocks) renders by the wavelet or AMR method; a volume by uniform.
        const InputKind kind = inputKind(a->input);
        const bool isField = kind != InputKind::Volume;
        SceneOptions so;
        so.method = renderMethod(a->method, kind, a->input);
        const std::string& method = so.method;
        so.maxLevel = a->maxLevel;
        so.region = region;
        so.wavelet.coarseSize = a->coarse;
        so.wavelet.coarseLevel = a->coarseLevel;
        so.wavelet.scalingCutoff = a->scalingCutoff;
        so.wavelet.waveletCutoff = a->waveletCutoff;
        so.wavelet.screenSpacePixels = a->screenSpace ? a->screenSpacePixels : 0.0;
        so.wavelet.cellCache = !a->directSum;
        so.wavelet.coarseSteps = !a->noCoarseSteps;
        so.amr.conforming = !a->plainTrilinear;
        if (!a->range.empty()) {
            double lo = 0, hi = 0;
            parseRange(a->range, lo, hi);
            so.range = std::make_pair(lo, hi);
        }

        Stopwatch readTime;
        LoadedField loaded;
        Volume volume;
        if (isField) {
            LoadOptions lo;
            lo.keepBlocks = method == "amr";
            lo.maxLevel = a->maxLevel;
            lo.region = region;
            loaded = loadField(a->input, lo);
        } else {
            ReadOptions ro;
            if (!a->dims.empty()) ro.dims = parseDims(a->dims);
            ro.dtype = a->dtype;
            ro.endian = a->endian;
            volume = readVolume(a->input, ro);
        }
        const double tRead = readTime.seconds();

        Progress bar(a->common, "render");
        Stopwatch setupTime;
        std::unique_ptr<RenderScene> scene;
        if (isField) {
            scene = std::make_unique<RenderScene>(loaded.field, std::move(loaded.tree), loaded.blocks.get(), so, a->input);
            loaded.blocks.reset();
        } else {
            scene = std::make_unique<RenderScene>(std::move(volume), so);
        }
        const FieldSampler& s = scene->sampler();
        nlohmann::json j = scene->figures();
        const double tSetup = setupTime.seconds();
        const WorldBox box = scene->bounds();
        if (!tfFile) tf = scene->transferFunction(a->tf, a->density);

        RenderOptions ro;
        ro.stepFactor = a->step;
        ro.adaptive = !a->fixedStep;
        ro.minTransmittance = a->minTransmittance;
        ro.skipEmpty = !a->noSkip;
        ro.samplerMarch = !a->genericMarch;
        ro.emptyCuts = !a->noEmptyCuts;
        ro.progress = bar.callback();
        // One frame, or a turntable: the same sampler, the camera turned about
        // the view-up by orbit / frames per frame.
        RenderStats st;
        Camera camera;
        std::vector<double> frameSeconds, frameCpu;
        std::vector<std::string> frameFiles;
        double tWrite = 0;
        for (int f = 0; f < a->frames; ++f) {
            ViewOptions fv = view;
            fv.azimuth = view.azimuth + a->orbit * double(f) / double(a->frames);
            const Camera c = cameraForBounds(box, fv);
            if (f == 0) camera = c;
            RenderStats fs;
            Stopwatch renderTime;
            const double cpu0 = processCpuSeconds();
            const RadianceImage img = renderImage(s, c, tf, ro, &fs);
            frameSeconds.push_back(renderTime.seconds());
            frameCpu.push_back(processCpuSeconds() - cpu0);
            if (f == 0) st = fs;
            const std::string name = a->frames == 1 ? a->output : frameName(a->output, f);
            if (a->frames > 1) checkOutputPath(name);
            Stopwatch writeTime;
            writePng(name, toPixels(img, background, a->alpha));
            tWrite += writeTime.seconds();
            frameFiles.push_back(name);
        }
        const double tRender = frameSeconds.front(), cpuRender = frameCpu.front();
        std::string movie;
        if (a->frames > 1) {
            const std::string ffmpeg = findOnPath("ffmpeg");
            if (!ffmpeg.empty()) {
                const std::filesystem::path op(a->output);
                const std::string mp4 = (op.parent_path() / (op.stem().string() + ".mp4")).string();
                const std::string tmp = (op.parent_path() / ("." + op.stem().string() + ".tmp.mp4")).string();
                const std::string pattern = (op.parent_path() / (op.stem().string() + "_%04d" + op.extension().string())).string();
                const std::string cmdline = shellQuote(ffmpeg) + " -loglevel error -y -framerate 25 -i " + shellQuote(pattern) +
                                            " -c:v libx264 -pix_fmt yuv420p -vf pad=ceil(iw/2)*2:ceil(ih/2)*2 " + shellQuote(tmp) +
                                            " </dev/null";
                if (std::system(cmdline.c_str()) == 0 && std::filesystem::is_regular_file(tmp)) {
                    std::filesystem::rename(tmp, mp4);
                    movie = mp4;
                } else {
                    std::error_code ec;
                    std::filesystem::remove(tmp, ec);
                }
            }
        }

        j["input"] = a->input;
        j["output"] = a->output;
        j["method"] = method;
        j["width"] = view.width;
        j["height"] = view.height;
        j["projection"] = projectionName(view.projection);
        j["camera"] = {{"position", vec(camera.position)}, {"focal_point", vec(camera.focalPoint)},
                       {"view_up", vec(camera.viewUp)}, {"view_angle", camera.viewAngle},
                       {"parallel_scale", camera.parallelScale}};
        j["bounds"] = {box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z};  // the box rays are clipped to
        j["tf_range"] = {tf.lo, tf.hi};
        j["tf"] = nlohmann::json::parse(transferFunctionJson(tf));  // the curves, for other renderers (scripts/report/vtk_render.py)
        j["rays"] = st.rays;
        j["samples"] = st.samples;
        j["samples_per_ray"] = st.rays ? double(st.samples) / double(st.rays) : 0.0;
        j["terminated_rays"] = st.terminated;
        j["skipped_samples"] = st.skipped;  // empty-space skipping: samples not taken (they had zero extinction)
        j["region_queries"] = st.regionQueries;
        if (method == "wavelet") {
            j["wavelets_summed"] = st.termsSummed;
            j["wavelets_per_sample"] = st.samples ? double(st.termsSummed) / double(st.samples) : 0.0;
            j["wavelets_skipped"] = st.termsSkipped;
            j["wavelet_nodes_visited"] = st.termsVisited;
        }
        if (method == "amr") {
            j["hanging_terms"] = st.termsSummed;  // hats of hanging nodes added
            j["leaf_lookups"] = st.termsVisited;  // octree descents
        }
        j["threads"] = int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
        j["bytes"] = fileBytes(frameFiles.front());
        if (a->frames > 1) {
            j["frames"] = a->frames;
            j["orbit_degrees"] = a->orbit;
            j["frame_files"] = frameFiles;
            j["seconds_per_frame"] = frameSeconds;
            j["cpu_seconds_per_frame"] = frameCpu;
            double rest = 0, restCpu = 0;
            for (std::size_t f = 1; f < frameSeconds.size(); ++f) {
                rest += frameSeconds[f];
                restCpu += frameCpu[f];
            }
            j["seconds_first_frame"] = frameSeconds.front();
            j["seconds_frame_rest_mean"] = rest / double(frameSeconds.size() - 1);  // the per-frame figure: setup and first-touch paid
            j["cpu_seconds_frame_rest_mean"] = restCpu / double(frameSeconds.size() - 1);
            j["movie"] = movie.empty() ? nlohmann::json(nullptr) : nlohmann::json(movie);
        }
        j["seconds_read"] = tRead;
        j["seconds_setup"] = tSetup;
        j["seconds_render"] = tRender;
        j["cpu_seconds_render"] = cpuRender;  // all threads; wall time on an idle machine is about this / threads
        j["seconds_write"] = tWrite;
        j["seconds"] = total.seconds();
        j["peak_rss_bytes"] = peakRssBytes();
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
