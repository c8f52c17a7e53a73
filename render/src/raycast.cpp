#include "wavamr/render/raycast.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include "wavamr/error.h"

namespace wavamr {

namespace {
constexpr int kTile = 16;
constexpr int kBatch = 32;  ///< samples per sampler call (bounds the work wasted past early termination)
}  // namespace

void castRay(const FieldSampler& sampler, const RayContext& ctx, const TransferLookup& tf, const RenderOptions& opt,
             double out[4], SampleCounters& counters, RenderStats& stats) {
    out[0] = out[1] = out[2] = out[3] = 0.0;
    double t0, t1;
    intersect(ctx.ray, sampler.bounds(), t0, t1);
    if (ctx.footprintSlope > 0) t0 = std::max(t0, 0.0);  // perspective: nothing behind the eye
    if (!(t1 > t0)) return;
    ++stats.rays;
    RayComposite acc;
    if (opt.adaptive && opt.samplerMarch) {
        MarchSettings ms;
        ms.stepFactor = opt.stepFactor;
        ms.minTransmittance = opt.minTransmittance;
        ms.skip = opt.skipEmpty && tf.hasZeroIntervals();
        ms.emptyCuts = opt.emptyCuts && tf.hasZeroIntervals();
        MarchCounters mc;
        if (sampler.march(ctx, t0, t1, tf, ms, acc, counters, mc)) {
            stats.spans += mc.spans;
            stats.skipped += mc.skipped;
            stats.terminated += mc.terminated;
            out[0] = acc.r;
            out[1] = acc.g;
            out[2] = acc.b;
            out[3] = 1.0 - acc.T;
            return;
        }
        acc = RayComposite();
    }
    double values[kBatch];
    const double fixedStep = opt.stepFactor * sampler.finestStep();
    double t = t0;
    bool stopped = false;
    const bool skip = opt.skipEmpty && tf.hasZeroIntervals();
    int futile = 0;  ///< region queries in a row that skipped nothing
    while (t < t1 && !stopped) {
        double end, step;
        if (opt.adaptive) {
            Span s = sampler.span(ctx, t);
            step = s.step;
            end = std::min(s.end, t1);
            while (end < t1) {  // merge the following spans of the same step
                const Span next = sampler.span(ctx, end);
                if (next.step != step) break;
                end = std::min(next.end, t1);
            }
            step *= opt.stepFactor;
        } else {
            step = fixedStep;
            end = t1;
        }
        if (!(end > t)) end = std::min(t1, t + step);  // guard against a span that does not advance
        ++stats.spans;
        const double len = end - t;
        const std::int64_t n = std::max<std::int64_t>(1, std::int64_t(std::ceil(len / step - 1e-9)));
        const double d = len / double(n);
        const double base = t + 0.5 * d;  // sample i at base + i d, however the run is cut
        std::int64_t i0 = 0;
        while (i0 < n && !stopped) {
            std::int64_t limit = std::min<std::int64_t>(n, i0 + kBatch);
            if (skip) {
                ValueRegion reg;
                ++stats.regionQueries;
                if (sampler.valueRegion(ctx, base + double(i0) * d, tf, reg)) {
                    // The samples i0..k-1 lie in the region's open interval.
                    const double last = std::clamp(std::ceil((reg.exit - base) / d), double(i0 + 1), double(n));  // also inf
                    std::int64_t k = std::int64_t(last);
                    while (k > i0 + 1 && !(base + double(k - 1) * d < reg.exit)) --k;
                    while (k < n && base + double(k) * d < reg.exit) ++k;
                    if (tf.zeroOver(reg.lo, reg.hi)) {
                        futile = 0;
                        stats.skipped += k - i0;
                        i0 = k;
                        continue;
                    }
                    // Not empty: the run goes to the region's end, and past it by a
                    // stride that doubles with each query in a row that skipped
                    // nothing (up to a batch), so that rays through full space
                    // ask rarely. The image does not depend on where runs end.
                    const std::int64_t stride = std::int64_t(1) << std::min(futile, 5);
                    limit = std::min(limit, std::max(k, i0 + stride));
                    ++futile;
                } else {
                    ++futile;
                }
            }
            const int m = int(limit - i0);
            sampler.sample(ctx, base, d, i0, m, values, counters);
            for (int i = 0; i < m; ++i) {
                if (acc.add(values[i], d, tf, opt.minTransmittance)) {
                    stopped = true;
                    ++stats.terminated;
                    break;
                }
            }
            i0 = limit;
        }
        t = end;
    }
    out[0] = acc.r;
    out[1] = acc.g;
    out[2] = acc.b;
    out[3] = 1.0 - acc.T;
}

RadianceImage renderImage(const FieldSampler& sampler, const Camera& camera, const TransferFunction& tf,
                          const RenderOptions& opt, RenderStats* statsOut) {
    if (camera.width < 1 || camera.height < 1) throw InputError("image size must be at least 1x1");
    if (!(opt.stepFactor > 0) || !std::isfinite(opt.stepFactor)) throw InputError("step factor must be positive");
    validate(tf);
    RadianceImage img;
    img.width = camera.width;
    img.height = camera.height;
    img.rgba.assign(std::size_t(img.width) * std::size_t(img.height) * 4, 0.0);
    const CameraFrame frame = cameraFrame(camera);
    const TransferLookup lookup(tf);
    double fBase, fSlope;
    pixelFootprint(camera, fBase, fSlope);
    const int tilesX = (img.width + kTile - 1) / kTile, tilesY = (img.height + kTile - 1) / kTile;
    const std::int64_t tiles = std::int64_t(tilesX) * tilesY;
    std::vector<RenderStats> tileStats(static_cast<std::size_t>(tiles));
    std::vector<SampleCounters> tileCounters(static_cast<std::size_t>(tiles));
    std::atomic<std::int64_t> done{0};
    std::mutex progressMutex;
    parallelFor(0, tiles, [&](std::int64_t tile) {
        const int tx = int(tile % tilesX), ty = int(tile / tilesX);
        RenderStats& st = tileStats[std::size_t(tile)];
        SampleCounters& sc = tileCounters[std::size_t(tile)];
        for (int y = ty * kTile; y < std::min(img.height, (ty + 1) * kTile); ++y)
            for (int x = tx * kTile; x < std::min(img.width, (tx + 1) * kTile); ++x) {
                RayContext ctx;
                ctx.ray = primaryRay(camera, frame, x + 0.5, y + 0.5);
                ctx.footprintBase = fBase;
                ctx.footprintSlope = fSlope;
                castRay(sampler, ctx, lookup, opt, &img.rgba[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4],
                        sc, st);
            }
        const std::int64_t k = ++done;
        if (opt.progress) {
            std::unique_lock<std::mutex> lock(progressMutex, std::try_to_lock);
            if (lock.owns_lock()) opt.progress(100.0 * double(k) / double(tiles));
        }
    });
    if (statsOut) {
        RenderStats s;
        for (std::size_t i = 0; i < tileStats.size(); ++i) {
            s.rays += tileStats[i].rays;
            s.terminated += tileStats[i].terminated;
            s.spans += tileStats[i].spans;
            s.skipped += tileStats[i].skipped;
            s.regionQueries += tileStats[i].regionQueries;
            s.samples += tileCounters[i].samples;
            s.termsSummed += tileCounters[i].termsSummed;
            s.termsSkipped += tileCounters[i].termsSkipped;
            s.termsVisited += tileCounters[i].termsVisited;
        }
        *statsOut = s;
    }
    return img;
}

}  // namespace wavamr
