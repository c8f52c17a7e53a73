#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstring>
#include <functional>

#include "render_test_util.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/volume_sampler.h"
#include "wavamr/render/wavelet_sampler.h"

using namespace wavamr;

namespace {

TransferFunction constantColor(double lo, double hi, Rgb c, std::vector<std::array<double, 2>> opacity) {
    TransferFunction tf;
    tf.lo = lo;
    tf.hi = hi;
    tf.colors = {{lo, c.r, c.g, c.b}, {hi, c.r, c.g, c.b}};
    tf.opacity = std::move(opacity);
    return tf;
}

/// Face-on orthographic view of the box (looking down -z), square image.
Camera faceOn(const WorldBox& box, int size) {
    ViewOptions v;
    v.projection = Projection::Orthographic;
    v.width = v.height = size;
    return cameraForBounds(box, v);
}

/// Pixels whose ray passes through the box's x-y extent, a margin away from its edges.
template <class F>
void forInnerPixels(const Camera& cam, const WorldBox& box, const F& f) {
    const CameraFrame fr = cameraFrame(cam);
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const Ray r = primaryRay(cam, fr, x + 0.5, y + 0.5);
            if (r.origin.x > box.lo.x + 0.5 && r.origin.x < box.hi.x - 0.5 && r.origin.y > box.lo.y + 0.5 &&
                r.origin.y < box.hi.y - 0.5)
                f(x, y, r);
        }
}

double radianceRmse(const RadianceImage& a, const RadianceImage& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) s += (a.rgba[i] - b.rgba[i]) * (a.rgba[i] - b.rgba[i]);
    return std::sqrt(s / double(a.rgba.size()));
}

double radianceMaxDiff(const RadianceImage& a, const RadianceImage& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(a.rgba[i] - b.rgba[i]));
    return m;
}

}  // namespace

// Constant colour C and extinction a through a slab of thickness L:
// I = C (1 - exp(-a L)), opacity 1 - exp(-a L), whatever the step (the
// per-sample opacity 1 - exp(-a d) makes the product exact).
TEST(RayCast, ConstantFieldInACubeGivesTheClosedFormIntensity) {
    const Volume vol = test::sampleVolume({17, 17, 17}, [](double, double, double) { return 0.5; }, {-1, 2, 3}, {0.5, 0.5, 0.5});
    const Rgb C{0.2, 0.6, 0.9};
    for (double a : {0.05, 0.4, 3.0}) {
        const TransferFunction tf = constantColor(0, 1, C, {{0, a}, {1, a}});
        EncodeOptions eo;
        const WaveletField field = encode(vol, eo);
        const VolumeSampler vs(vol);
        const WaveletSampler ws(field);
        const FieldSampler* samplers[] = {&vs, &ws};
        for (const FieldSampler* s : samplers)
            for (bool adaptive : {true, false}) {
                const WorldBox box = s->bounds();
                const double L = box.hi.z - box.lo.z;
                const Camera cam = faceOn(box, 40);
                RenderOptions ro;
                ro.adaptive = adaptive;
                ro.minTransmittance = 0;
                const RadianceImage img = renderImage(*s, cam, tf, ro);
                const double alpha = 1 - std::exp(-a * L);
                int checked = 0;
                forInnerPixels(cam, box, [&](int x, int y, const Ray&) {
                    const double* p = img.pixel(x, y);
                    EXPECT_NEAR(p[0], C.r * alpha, 1e-12);
                    EXPECT_NEAR(p[1], C.g * alpha, 1e-12);
                    EXPECT_NEAR(p[2], C.b * alpha, 1e-12);
                    EXPECT_NEAR(p[3], alpha, 1e-12);
                    ++checked;
                });
                EXPECT_GE(checked, 300);
                // Background shows through where T is left: C alpha + (1 - alpha) bg, 8-bit.
                const PixelImage px = toPixels(img, {1, 0, 0.5}, false);
                const int cx = cam.width / 2, cy = cam.height / 2;
                EXPECT_EQ(px.at(cx, cy, 0), std::lround(255 * (C.r * alpha + (1 - alpha) * 1.0)));
                EXPECT_EQ(px.at(cx, cy, 2), std::lround(255 * (C.b * alpha + (1 - alpha) * 0.5)));
                EXPECT_EQ(px.at(0, 0, 0), 255);  // outside the box: background
            }
    }
}

// Field f = z (the view axis) and extinction linear in f: the optical depth
// integral of a linear function is exact with midpoint samples, so
// I = C (1 - exp(-tau)), tau = integral of a(z) dz, to round-off.
TEST(RayCast, LinearRampOfExtinctionAlongTheViewGivesTheClosedForm) {
    const Volume vol = test::sampleVolume({9, 9, 33}, [](double, double, double z) { return z; });  // z in [0, 32]
    const Rgb C{1.0, 0.5, 0.25};
    const double a32 = 0.2;  // extinction at f = 32
    const TransferFunction tf = constantColor(0, 32, C, {{0, 0}, {32, a32}});
    const VolumeSampler vs(vol);
    for (double step : {0.5, 1.0, 3.0}) {
        const Camera cam = faceOn(vs.bounds(), 24);
        RenderOptions ro;
        ro.stepFactor = step;
        ro.minTransmittance = 0;
        const RadianceImage img = renderImage(vs, cam, tf, ro);
        const double tau = a32 / 32 * 32 * 32 / 2;  // integral of a32 z / 32 over [0, 32]
        const double alpha = 1 - std::exp(-tau);
        forInnerPixels(cam, vs.bounds(), [&](int x, int y, const Ray&) {
            EXPECT_NEAR(img.pixel(x, y)[0], C.r * alpha, 1e-12);
            EXPECT_NEAR(img.pixel(x, y)[3], alpha, 1e-12);
        });
    }
}

// Colour linear along the view, constant extinction a: the exact integral is
// I = 1 - (1 - exp(-a L)) / (a L) for C going from 0 at the back to 1 at the
// front... here from 1 at the entry (z = L) to 0 at the exit. Eq. (4) with
// midpoint samples converges to it at second order in the step.
TEST(RayCast, LinearRampOfColourConvergesAtSecondOrder) {
    const double L = 16, a = 0.15;
    const Volume vol = test::sampleVolume({5, 5, 17}, [](double, double, double z) { return z; });
    TransferFunction tf;
    tf.lo = 0;
    tf.hi = L;
    tf.colors = {{0, 0, 0, 0}, {L, 1, 1, 1}};
    tf.opacity = {{0, a}, {L, a}};
    const VolumeSampler vs(vol);
    // C(s) = (L - s) / L at distance s from the entry face z = L.
    const double exact = 1 - (1 - std::exp(-a * L)) / (a * L);
    std::vector<double> errors;
    for (double step : {2.0, 1.0, 0.5, 0.25}) {
        const Camera cam = faceOn(vs.bounds(), 8);
        RenderOptions ro;
        ro.stepFactor = step;
        ro.minTransmittance = 0;
        ro.adaptive = false;
        const RadianceImage img = renderImage(vs, cam, tf, ro);
        errors.push_back(std::abs(img.pixel(4, 4)[0] - exact));
    }
    for (std::size_t i = 1; i < errors.size(); ++i) {
        const double ratio = errors[i - 1] / errors[i];
        EXPECT_GT(ratio, 3.7) << "step halved " << i;
        EXPECT_LT(ratio, 4.3) << "step halved " << i;
    }
    EXPECT_LT(errors.back(), 1e-4);
}

// Early termination changes the colour by at most the transmittance left.
TEST(RayCast, EarlyTerminationStopsBelowTheThresholdAndCostsAtMostIt) {
    const Volume vol = test::sampleVolume({33, 33, 33}, [](double x, double y, double z) { return test::blobs(x, y, z, 32); });
    const VolumeSampler vs(vol);
    const TransferFunction tf = presetTransferFunction("hot:constant", 0, 1, 0.5);
    const Camera cam = cameraForBounds(vs.bounds(), {Projection::Perspective, 30, 20, 1.2, 30, 48, 40});
    RenderOptions full, early;
    full.minTransmittance = 0;
    early.minTransmittance = 1e-2;
    RenderStats sf, se;
    const RadianceImage a = renderImage(vs, cam, tf, full, &sf), b = renderImage(vs, cam, tf, early, &se);
    EXPECT_EQ(sf.terminated, 0);
    EXPECT_GT(se.terminated, 100);
    EXPECT_LT(se.samples, sf.samples);
    EXPECT_LE(radianceMaxDiff(a, b), 1e-2 + 1e-12);
    EXPECT_EQ(sf.rays, se.rays);
}

// Fields that order-4 wavelets represent exactly (cubic polynomials): no
// details are kept, the decoded field equals the samples, and the wavelet
// method in exact mode gives the uniform method's image (same samples, fixed
// steps); with adaptive steps the images still agree closely.
TEST(RayCast, MethodsAgreeOnFieldsTheWaveletsRepresentExactly) {
    const std::array<int, 3> n{33, 25, 29};
    const Volume vol = test::sampleVolume(n, [](double x, double y, double z) {
        const double u = x / 32, v = y / 24, w = z / 28;
        return 0.2 + 0.5 * u * u * u - 0.3 * u * v + 0.4 * v * v * w + 0.25 * w * w * w - 0.1 * u * v * w;
    });
    EncodeOptions eo;
    eo.order = 4;
    eo.eps = 1e-8;
    const WaveletField field = encode(vol, eo);
    EXPECT_EQ(field.detailCount(), 0);
    const TransferFunction tf = presetTransferFunction("viridis", field.inputMin, field.inputMax, 8.0 / 32);
    const VolumeSampler vs(vol);
    for (int L : {1, 2, 3}) {
        WaveletSamplerOptions wo;
        wo.coarseLevel = L;
        const WaveletSampler ws(field, wo);
        for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
            const Camera cam = cameraForBounds(vs.bounds(), {p, 35, 25, 1.3, 30, 64, 48});
            RenderOptions fixed;
            fixed.adaptive = false;
            const RadianceImage u = renderImage(vs, cam, tf, fixed), w = renderImage(ws, cam, tf, fixed);
            EXPECT_LT(radianceMaxDiff(u, w), 1e-10) << "L " << L;
            const RadianceImage wa = renderImage(ws, cam, tf, RenderOptions{});
            EXPECT_LT(radianceRmse(u, wa), 2e-3) << "adaptive, L " << L;
        }
    }
}

// Exact mode on any field: the wavelet method renders the decoded field.
TEST(RayCast, ExactWaveletModeRendersTheDecodedField) {
    const std::array<int, 3> n{33, 33, 33};
    const Volume vol = test::sampleVolume(n, [](double x, double y, double z) { return test::blobs(x, y, z, 32); });
    EncodeOptions eo;
    eo.eps = 1e-2;
    const WaveletField field = encode(vol, eo);
    ASSERT_GT(field.detailCount(), 50);
    Volume dec = vol;
    dec.values = decode(field);
    const VolumeSampler ds(dec);
    const WaveletSampler ws(field);
    const TransferFunction tf = presetTransferFunction("coolwarm:tent", field.inputMin, field.inputMax, 0.3);
    const Camera cam = cameraForBounds(ds.bounds(), {Projection::Perspective, -40, 15, 1.1, 30, 56, 56});
    RenderOptions fixed;
    fixed.adaptive = false;
    EXPECT_LT(radianceMaxDiff(renderImage(ds, cam, tf, fixed), renderImage(ws, cam, tf, fixed)), 1e-10);
}

// The image error against the uniform rendering of the original volume falls
// as eps falls (exact mode: only the thresholding differs), on a smooth blob
// field and on a convection-like field (thin boundary layers, plumes,
// periodic in x and z).
TEST(RayCast, ImageErrorFallsAsEpsFalls) {
    const std::array<int, 3> n{49, 49, 48};
    auto convection = [](double x, double y, double z) {
        const double px = 2 * M_PI * x / 49, pz = 2 * M_PI * z / 48, h = y / 48;
        const double layers = 0.5 * (std::exp(-h / 0.06) - std::exp(-(1 - h) / 0.06));
        const double plume = 0.35 * std::exp(-(std::pow(std::sin(px / 2 - 0.8), 2) + std::pow(std::sin(pz / 2 - 1.9), 2)) / 0.02);
        return 0.5 + layers + plume * std::sqrt(h) + 0.03 * std::sin(px) * std::cos(pz);
    };
    struct FieldCase {
        const char* name;
        std::function<double(double, double, double)> f;
        std::array<bool, 3> periodic;
        const char* tf;
    };
    const FieldCase cases[] = {
        {"blobs", [](double x, double y, double z) { return test::blobs(x, y, z, 48); }, {false, false, false}, "viridis:quadratic"},
        {"convection", convection, {true, false, true}, "coolwarm:step"},
    };
    for (const FieldCase& fc : cases) {
        const Volume vol = test::sampleVolume(n, fc.f);
        const VolumeSampler vs(vol);
        const auto [mn, mx] = std::minmax_element(vol.values.begin(), vol.values.end());
        const TransferFunction tf = presetTransferFunction(fc.tf, *mn, *mx, 12.0 / 48);
        const Camera cam = cameraForBounds(vs.bounds(), {Projection::Perspective, 25, 30, 1.2, 30, 64, 64});
        RenderOptions fixed;
        fixed.adaptive = false;
        const RadianceImage truth = renderImage(vs, cam, tf, fixed);
        for (bool adaptive : {false, true}) {
            std::vector<double> err;
            for (double eps : {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4}) {
                EncodeOptions eo;
                eo.eps = eps;
                eo.periodic = fc.periodic;
                const WaveletField field = encode(vol, eo);
                WaveletSamplerOptions wo;
                wo.coarseSize = 13;
                const WaveletSampler ws(field, wo);
                RenderOptions ro;
                ro.adaptive = adaptive;
                err.push_back(radianceRmse(truth, renderImage(ws, cam, tf, ro)));
            }
            for (std::size_t i = 1; i < err.size(); ++i)
                EXPECT_LT(err[i], err[i - 1]) << fc.name << " eps index " << i << " adaptive " << adaptive;
            EXPECT_LT(err.back(), err.front() / 20) << fc.name << " adaptive " << adaptive;
        }
    }
}

// Adaptive steps: coarse where no fine wavelets are, fine where they are.
TEST(RayCast, AdaptiveStepsFollowTheLocalLevel) {
    const std::array<int, 3> n{65, 65, 65};
    // A sharp blob in one corner, nothing elsewhere.
    const Volume vol = test::sampleVolume(n, [](double x, double y, double z) {
        return std::exp(-((x - 48) * (x - 48) + (y - 48) * (y - 48) + (z - 48) * (z - 48)) / 8.0);
    });
    EncodeOptions eo;
    eo.eps = 1e-3;
    const WaveletField field = encode(vol, eo);
    for (bool coarseSteps : {false, true}) {
        WaveletSamplerOptions wo;
        wo.coarseSize = 17;
        wo.coarseSteps = coarseSteps;
        const WaveletSampler ws(field, wo);
        const int L = ws.coarseLevel();
        ASSERT_LT(L, field.grid.maxLevel());
        RayContext far, near;
        far.ray = {{8.3, 8.1, -10}, {0, 0, 1}};   // through the empty corner
        near.ray = {{48.2, 47.9, -10}, {0, 0, 1}}; // through the blob
        const Span sf = ws.span(far, 10.5), sn = ws.span(near, 10 + 48);
        if (!coarseSteps) {
            EXPECT_DOUBLE_EQ(sf.step, field.grid.stride(0, L));
            // Far from the blob the region extends over several blocks (macro cells).
            EXPECT_GT(sf.end - 10.5, field.grid.stride(2, L));
        } else {
            // The empty corner holds a coarser level's interpolant: its block
            // takes a level below L; a span takes the finest step level of its
            // macro cell (a stride between level 0's and level L's).
            const int B = field.grid.stride(0, L);
            EXPECT_LT(ws.blockStepLevel(8 / B + ws.blockDims()[0] * (8 / B)), L);
            EXPECT_GE(sf.step, field.grid.stride(0, L));
            EXPECT_LE(sf.step, field.grid.stride(0, 0));
            EXPECT_EQ(std::exp2(std::round(std::log2(sf.step))), sf.step);
        }
        EXPECT_DOUBLE_EQ(sn.step, field.grid.stride(0, field.grid.maxLevel()));
        // Fewer samples than fixed fine steps, for the same image within a small error.
        const TransferFunction tf = presetTransferFunction("hot", 0, 1, 0.5);
        const Camera cam = cameraForBounds(ws.bounds(), {Projection::Perspective, 20, 20, 1, 30, 48, 48});
        RenderOptions fixed;
        fixed.adaptive = false;
        RenderStats sa, sx;
        const RadianceImage ia = renderImage(ws, cam, tf, RenderOptions{}, &sa), ix = renderImage(ws, cam, tf, fixed, &sx);
        EXPECT_LT(double(sa.samples), 0.5 * double(sx.samples));
        EXPECT_LT(radianceRmse(ia, ix), 2e-3) << coarseSteps;
    }
}

// The same image, bit for bit, for 1 and 2 threads.
TEST(RayCast, ImagesDoNotDependOnTheThreadCount) {
    const Volume vol = test::sampleVolume({33, 33, 33}, [](double x, double y, double z) { return test::blobs(x, y, z, 32); });
    EncodeOptions eo;
    eo.eps = 3e-3;
    const WaveletField field = encode(vol, eo);
    const VolumeSampler vs(vol);
    WaveletSamplerOptions wo;
    wo.scalingCutoff = 2;
    wo.waveletCutoff = 2;
    wo.screenSpacePixels = 1;
    const WaveletSampler ws(field, wo);
    const TransferFunction tf = presetTransferFunction("rainbow", 0, 1.2, 0.4);
    const Camera cam = cameraForBounds(vs.bounds(), {Projection::Perspective, 10, 50, 0.8, 30, 50, 37});
    const FieldSampler* samplers[] = {&vs, &ws};
    for (const FieldSampler* s : samplers) {
        RadianceImage one, two;
        RenderStats s1, s2;
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
            one = renderImage(*s, cam, tf, RenderOptions{}, &s1);
        }
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
            two = renderImage(*s, cam, tf, RenderOptions{}, &s2);
        }
        ASSERT_EQ(one.rgba.size(), two.rgba.size());
        EXPECT_EQ(std::memcmp(one.rgba.data(), two.rgba.data(), one.rgba.size() * sizeof(double)), 0);
        EXPECT_EQ(s1.samples, s2.samples);
        EXPECT_EQ(s1.termsSummed, s2.termsSummed);
    }
}
