// The scene of a rendering (pipeline/render_scene.h), shared by `wavamr render`
// and wavamr.render: method choice and refusals, the box the camera frames,
// the data range (given, the input's, or widened around a constant), the
// region clip and the preset transfer function, each against a direct
// computation from the field or volume. (That the command and the Python
// module give the same pixels through it is tested in tests/python.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "wavamr/error.h"
#include "wavamr/pipeline/render_scene.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;

namespace {

Volume blobVolume(std::array<int, 3> dims, double constant = NAN) {
    Volume v;
    v.dims = dims;
    v.origin = {-0.5, 0.25, 1.0};
    v.spacing = {0.02, 0.03, 0.05};
    v.values.resize(std::size_t(v.count()));
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const double x = double(i) / dims[0] - 0.4, y = double(j) / dims[1] - 0.55, z = double(k) / dims[2] - 0.5;
                v.values[std::size_t(i + dims[0] * (j + std::int64_t(dims[1]) * k))] =
                    std::isnan(constant) ? std::exp(-(x * x + y * y + z * z) * 20) - 0.25 : constant;
            }
    return v;
}

/// The world box of a volume's nodes.
WorldBox boxOf(const Volume& v) {
    WorldBox b;
    b.lo = {v.origin[0], v.origin[1], v.origin[2]};
    b.hi = {v.origin[0] + v.spacing[0] * (v.dims[0] - 1), v.origin[1] + v.spacing[1] * (v.dims[1] - 1),
            v.origin[2] + v.spacing[2] * (v.dims[2] - 1)};
    return b;
}

void expectBox(const WorldBox& got, const WorldBox& want) {
    EXPECT_NEAR(got.lo.x, want.lo.x, 1e-12);
    EXPECT_NEAR(got.lo.y, want.lo.y, 1e-12);
    EXPECT_NEAR(got.lo.z, want.lo.z, 1e-12);
    EXPECT_NEAR(got.hi.x, want.hi.x, 1e-12);
    EXPECT_NEAR(got.hi.y, want.hi.y, 1e-12);
    EXPECT_NEAR(got.hi.z, want.hi.z, 1e-12);
}

}  // namespace

TEST(RenderScene, MethodDefaultsAndRefusals) {
    EXPECT_EQ(renderMethod("", InputKind::Wabbit, "a.h5"), "amr");
    EXPECT_EQ(renderMethod("", InputKind::Wavelet, "a.wlt.h5"), "wavelet");
    EXPECT_EQ(renderMethod("", InputKind::Volume, "a.npy"), "uniform");
    EXPECT_EQ(renderMethod("uniform", InputKind::Wavelet, "a.wlt.h5"), "uniform");
    for (const char* m : {"wavelet", "amr"}) {
        try {
            renderMethod(m, InputKind::Volume, "v.npy");
            FAIL() << m << " on a volume was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("v.npy"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("--method uniform"), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(renderMethod("splat", InputKind::Wavelet, "a.wlt.h5"), InputError);
}

TEST(RenderScene, VolumeBoxRangeAndTransferFunction) {
    const Volume v = blobVolume({21, 17, 9});
    const auto [mn, mx] = std::minmax_element(v.values.begin(), v.values.end());
    SceneOptions o;
    o.method = "uniform";
    const RenderScene s(v, o);
    expectBox(s.bounds(), boxOf(v));
    EXPECT_EQ(s.lo(), *mn);
    EXPECT_EQ(s.hi(), *mx);
    // The preset's peak extinction is the density over the box's largest side.
    const TransferFunction tf = s.transferFunction("viridis", 10);
    const TransferFunction want = presetTransferFunction("viridis", *mn, *mx, 10 / boxOf(v).largestSide());
    EXPECT_EQ(tf.lo, want.lo);
    EXPECT_EQ(tf.hi, want.hi);
    EXPECT_DOUBLE_EQ(tf.maxExtinction(), want.maxExtinction());
    EXPECT_DOUBLE_EQ(tf.maxExtinction(), 10 / (0.03 * 16));

    o.range = std::make_pair(-1.0, 2.0);
    const RenderScene given(v, o);
    EXPECT_EQ(given.lo(), -1.0);
    EXPECT_EQ(given.hi(), 2.0);
    EXPECT_THROW(RenderScene(v, [] { SceneOptions w; w.method = "wavelet"; return w; }()), InputError);
}

TEST(RenderScene, ConstantDataGetsARangeAroundIt) {
    SceneOptions o;
    o.method = "uniform";
    const RenderScene big(blobVolume({5, 4, 3}, 8.0), o);
    EXPECT_EQ(big.lo(), 8.0 - 4.0);  // half of |value| either side
    EXPECT_EQ(big.hi(), 8.0 + 4.0);
    const RenderScene small(blobVolume({5, 4, 3}, 0.1), o);
    EXPECT_DOUBLE_EQ(small.lo(), 0.1 - 0.5);  // at least 0.5 either side
    EXPECT_DOUBLE_EQ(small.hi(), 0.1 + 0.5);
}

TEST(RenderScene, EveryMethodOverAFieldFramesItsBox) {
    const Volume v = blobVolume({33, 29, 17});
    EncodeOptions eo;
    eo.order = 4;
    eo.eps = 1e-3;
    const WaveletField f = encode(v, eo);
    for (const char* m : {"wavelet", "amr", "uniform"}) {
        SCOPED_TRACE(m);
        SceneOptions o;
        o.method = m;
        const RenderScene s(f, AmrTree{}, nullptr, o, "f.wlt.h5");
        expectBox(s.bounds(), boxOf(v));
        EXPECT_EQ(s.lo(), f.inputMin);
        EXPECT_EQ(s.hi(), f.inputMax);
        if (std::string(m) != "uniform") {
            EXPECT_GT(s.figures().at("structure_bytes").get<long long>(), 0);
        }
        EXPECT_EQ(s.figures().contains("leaves"), std::string(m) == "amr");
        EXPECT_EQ(s.figures().contains("blocks"), std::string(m) == "wavelet");
        EXPECT_FALSE(s.figures().contains("region"));
    }
}

TEST(RenderScene, RegionClipsTheBoxForEveryMethod) {
    const Volume v = blobVolume({33, 29, 17});
    EncodeOptions eo;
    eo.order = 2;
    eo.eps = 1e-3;
    const WaveletField f = encode(v, eo);
    Region r;
    r.lo = {-0.4, 0.4, 1.1};
    r.hi = {-0.1, 0.9, 1.5};
    for (const char* m : {"wavelet", "amr", "uniform"}) {
        SCOPED_TRACE(m);
        SceneOptions o;
        o.method = m;
        o.region = r;
        const RenderScene s(f, AmrTree{}, nullptr, o, "f.wlt.h5");
        WorldBox want;
        want.lo = {r.lo[0], r.lo[1], r.lo[2]};
        want.hi = {r.hi[0], r.hi[1], r.hi[2]};
        expectBox(s.bounds(), want);
        EXPECT_EQ(s.figures().at("region").get<std::string>(), regionText(r));
        // The data range stays the whole field's (the colours do not change with the view).
        EXPECT_EQ(s.lo(), f.inputMin);
        EXPECT_EQ(s.hi(), f.inputMax);
    }
    // The region restricts amr's tree to its leaves and their neighbours.
    SceneOptions whole, part;
    whole.method = part.method = "amr";
    part.region = r;
    const RenderScene a(f, AmrTree{}, nullptr, whole, "f.wlt.h5"), b(f, AmrTree{}, nullptr, part, "f.wlt.h5");
    EXPECT_LT(b.figures().at("region_leaves").get<long long>(), a.figures().at("leaves").get<long long>());
    // A volume's region outside its domain is refused.
    Region outside;
    outside.lo = {5, 5, 5};
    outside.hi = {6, 6, 6};
    SceneOptions u;
    u.method = "uniform";
    u.region = outside;
    EXPECT_THROW(RenderScene(v, u), InputError);
}
