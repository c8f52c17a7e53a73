// The AMR ray caster (render --method amr): node interpolation, continuity
// across hanging faces, agreement with the other methods, error against eps.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "render_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/render/amr_sampler.h"
#include "wavamr/render/camera.h"
#include "wavamr/render/image_metrics.h"
#include "wavamr/render/raycast.h"
#include "wavamr/render/volume_sampler.h"
#include "wavamr/render/wavelet_sampler.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {

struct Amr {
    AmrTree tree;
    AmrNodes nodes;
    std::vector<double> values;
};

Amr complete(const WaveletField& f) {
    Amr a;
    a.tree = completeByBisection(f);
    a.nodes = amrNodes(a.tree);
    a.values = nodeValues(a.nodes, f);
    return a;
}

WaveletField encodeBlobs(std::array<int, 3> n, double eps, std::array<bool, 3> periodic = {false, false, false}) {
    const Volume v = test::sampleVolume(n, [&](double x, double y, double z) { return test::blobs(x, y, z, n[0] - 1.0); });
    EncodeOptions eo;
    eo.eps = eps;
    eo.periodic = periodic;
    return encode(v, eo);
}

// Every AMR node's value is reproduced (the interpolant interpolates), on
// unpadded, padded and periodic grids.
TEST(AmrSampler, InterpolatesEveryNode) {
    for (const auto& [n, periodic] : std::vector<std::pair<std::array<int, 3>, std::array<bool, 3>>>{
             {{33, 33, 33}, {false, false, false}}, {{30, 27, 35}, {false, false, false}}, {{32, 33, 32}, {true, false, true}}}) {
        const WaveletField f = encodeBlobs(n, 2e-3, periodic);
        const Amr a = complete(f);
        const AmrSampler s(a.tree, a.nodes, a.values, f);
        ASSERT_GT(s.hangingLeafCount(), 0);
        if (f.grid.padded()) {
            EXPECT_GT(s.extraNodeCount(), 0);
        }
        // Nodes on a clip plane (the input's last index on a padded axis) are
        // corners of cropped leaves only: the sampler interpolates the uncropped
        // leaf there, which is close to but not exactly the node's value.
        double worst = 0, worstClip = 0;
        std::int64_t clip = 0;
        for (std::int64_t i = 0; i < a.nodes.count(); ++i) {
            const auto c = a.nodes.coord(i);
            bool onClip = false;
            for (int ax = 0; ax < 3; ++ax)
                onClip |= f.grid.axis(ax).paddedSize > f.grid.axis(ax).size && c[std::size_t(ax)] == f.grid.axis(ax).size - 1;
            const double e = std::abs(s.valueAtFine({double(c[0]), double(c[1]), double(c[2])}) - a.values[std::size_t(i)]);
            (onClip ? worstClip : worst) = std::max(onClip ? worstClip : worst, e);
            clip += onClip;
        }
        EXPECT_LT(worst, 1e-12) << n[0] << "x" << n[1] << "x" << n[2];
        EXPECT_LT(worstClip, 1e-2) << n[0] << "x" << n[1] << "x" << n[2];
        if (f.grid.padded()) {
            EXPECT_GT(clip, 0);
        }
    }
}

// On every face between a leaf and its neighbour the two sides agree: the
// jump over a distance 2*delta falls like delta (no seam), while the plain
// per-leaf trilinear interpolant jumps by a finite amount on hanging faces.
TEST(AmrSampler, ContinuousAcrossFacesWithHangingNodes) {
    for (const auto& [n, periodic] : std::vector<std::pair<std::array<int, 3>, std::array<bool, 3>>>{
             {{33, 33, 33}, {false, false, false}}, {{32, 30, 32}, {true, false, true}}}) {
        const WaveletField f = encodeBlobs(n, 1e-3, periodic);
        const Amr a = complete(f);
        const AmrSampler smooth(a.tree, a.nodes, a.values, f);
        AmrSamplerOptions plainOpt;
        plainOpt.conforming = false;
        const AmrSampler plain(a.tree, a.nodes, a.values, f, plainOpt);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> U(0, 1);
        const double lim[3] = {double(n[0] - 1), double(n[1] - 1), double(n[2] - 1)};
        double jump[2][2] = {{0, 0}, {0, 0}};  // [sampler][delta]
        const double deltas[2] = {1e-4, 1e-7};
        int faces = 0;
        for (std::int64_t t = 0; t < a.tree.leafCount(); ++t) {
            const int j = a.tree.leafLevel(t);
            const auto lo = a.tree.leafLower(t);
            for (int axis = 0; axis < 3; ++axis) {
                if (lo[std::size_t(axis)] == 0) continue;  // face on the domain boundary
                ++faces;
                for (int k = 0; k < 4; ++k) {
                    std::array<double, 3> u;
                    for (int b = 0; b < 3; ++b) u[std::size_t(b)] = lo[std::size_t(b)] + U(rng) * cellExtent(f.grid, b, j);
                    u[std::size_t(axis)] = lo[std::size_t(axis)];
                    bool inside = true;
                    for (int b = 0; b < 3; ++b) inside &= u[std::size_t(b)] + 1e-3 < lim[b];
                    if (!inside) continue;
                    for (int d = 0; d < 2; ++d) {
                        auto side = [&](const AmrSampler& s, double sign) {
                            std::array<double, 3> v = u;
                            v[std::size_t(axis)] += sign * deltas[d];
                            return s.valueAtFine(v);
                        };
                        jump[0][d] = std::max(jump[0][d], std::abs(side(smooth, 1) - side(smooth, -1)));
                        jump[1][d] = std::max(jump[1][d], std::abs(side(plain, 1) - side(plain, -1)));
                    }
                }
            }
        }
        ASSERT_GT(faces, 100);
        // Field values are O(1) with gradients below 1 per fine cell: the jump of a
        // continuous interpolant over 2*delta is below 2*delta*|grad|.
        EXPECT_LT(jump[0][0], 2e-4 * 2);
        EXPECT_LT(jump[0][1], 2e-7 * 2);
        EXPECT_LT(jump[0][1], jump[0][0] * 1e-2);  // falls with delta
        EXPECT_GT(jump[1][1], 1e-4);               // the plain interpolant has seams here
        std::printf("faces %d: conforming jump %.2e (delta 1e-4) %.2e (1e-7); plain %.2e\n", faces, jump[0][0], jump[0][1],
                    jump[1][1]);
    }
}

/// Renders @p s with the default view of the box and a viridis ramp over [lo, hi].
RadianceImage renderWith(const FieldSampler& s, double lo, double hi, bool fixedStep, int size = 64) {
    ViewOptions view;
    view.width = view.height = size;
    view.azimuth = 30;
    view.elevation = 20;
    const Camera cam = cameraForBounds(s.bounds(), view);
    const TransferFunction tf = presetTransferFunction("viridis", lo, hi, 10.0 / s.bounds().largestSide());
    RenderOptions ro;
    ro.adaptive = !fixedStep;
    return renderImage(s, cam, tf, ro);
}

double maxDiff(const RadianceImage& a, const RadianceImage& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(a.rgba[i] - b.rgba[i]));
    return m;
}

// A multilinear field (degree 1 per axis: represented exactly by order-4
// wavelets and by trilinear interpolation on any leaf) on a tree refined at
// chosen points: the three methods give the same image.
TEST(AmrSampler, ThreeMethodsAgreeOnAFieldEveryMethodRepresentsExactly) {
    const std::array<int, 3> n{33, 33, 33};
    auto poly = [](double x, double y, double z) {
        return 1 + 0.02 * x - 0.01 * y + 0.015 * z + 4e-4 * x * y - 3e-4 * y * z + 1e-5 * x * y * z;
    };
    const Volume v = test::sampleVolume(n, poly);
    EncodeOptions eo;
    const GridHierarchy g(n, {false, false, false}, 4);
    std::vector<std::uint8_t> keep(std::size_t(g.paddedCount()), 0);
    // Force refinement around three fine points (their details are round-off).
    for (auto p : {std::array<int, 3>{5, 7, 9}, {20, 21, 13}, {11, 29, 27}}) keep[std::size_t(g.linear(p[0], p[1], p[2]))] = 1;
    const WaveletField f = encodeWithMask(v, keep, eo);
    const Amr a = complete(f);
    ASSERT_GT(a.tree.levelLeafCount(f.grid.maxLevel()), 0);
    const AmrSampler amr(a.tree, a.nodes, a.values, f);
    ASSERT_GT(amr.hangingLeafCount(), 0);
    const WaveletSampler wav(f);
    Volume dec;
    std::array<int, 3> shape{};
    dec.values = decode(f, -1, &shape);
    dec.dims = shape;
    const VolumeSampler uni(dec);
    const VolumeSampler truth(v);
    const double lo = f.inputMin, hi = f.inputMax;
    for (bool fixed : {true, false}) {
        const RadianceImage iu = renderWith(truth, lo, hi, fixed), ia = renderWith(amr, lo, hi, fixed);
        const RadianceImage iw = renderWith(wav, lo, hi, fixed), id = renderWith(uni, lo, hi, fixed);
        if (fixed) {  // the same sample points: the same values to round-off
            EXPECT_LT(maxDiff(ia, iu), 1e-9);
            EXPECT_LT(maxDiff(iw, iu), 1e-9);
            EXPECT_LT(maxDiff(id, iu), 1e-9);
        } else {
            // Each method's own steps: the images differ by quadrature only (the
            // AMR method steps 4 fine cells in level-0 leaves, where the field
            // along a ray is a cubic in t), measured 49.7 dB here.
            const ImageMetrics m = compareImages(toPixels(ia, {0, 0, 0}, false), toPixels(iu, {0, 0, 0}, false));
            EXPECT_GT(m.psnr, 45);
        }
    }
    // The field inside every leaf is the polynomial itself.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0, 32);
    for (int i = 0; i < 2000; ++i) {
        const double x = U(rng), y = U(rng), z = U(rng);
        EXPECT_NEAR(amr.valueAtFine({x, y, z}), poly(x, y, z), 1e-12);
    }
}

// Rays through the image: the same bytes for 1 and 2 threads is covered by the
// CLI test below; here the library's figures.
TEST(AmrSampler, StepsFollowTheLeafLevel) {
    const WaveletField f = encodeBlobs({33, 33, 33}, 1e-2);
    const Amr a = complete(f);
    const AmrSampler s(a.tree, a.nodes, a.values, f);
    ViewOptions view;
    view.width = view.height = 48;
    const Camera cam = cameraForBounds(s.bounds(), view);
    const TransferFunction tf = presetTransferFunction("viridis", f.inputMin, f.inputMax, 10.0 / 32);
    RenderStats adaptive, fixed;
    RenderOptions ro;
    renderImage(s, cam, tf, ro, &adaptive);
    ro.adaptive = false;
    renderImage(s, cam, tf, ro, &fixed);
    EXPECT_EQ(adaptive.rays, fixed.rays);
    EXPECT_LT(adaptive.samples * 2, fixed.samples);  // coarse leaves take coarse steps
    EXPECT_GT(adaptive.termsVisited, 0);
}

TEST(AmrSampler, RejectsFieldsThatAreNotThreeDimensional) {
    const Volume v = test::sampleVolume({17, 17, 1}, [](double x, double y, double) { return x + y; });
    EncodeOptions eo;
    const WaveletField f = encode(v, eo);
    const Amr a = complete(f);
    EXPECT_THROW(AmrSampler s(a.tree, a.nodes, a.values, f), InputError);
}

// ---- through the executable -------------------------------------------------
struct Result {
    int code = -1;
    std::string out;
};

const char* binary() {
    const char* env = std::getenv("WAVAMR_BINARY");
    return env ? env : WAVAMR_BINARY_PATH;
}

Result run(const std::string& args) {
    Result r;
    const std::string cmd = std::string(binary()) + " " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    std::size_t k;
    while ((k = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, k);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

class AmrRenderCli : public ::testing::Test {
protected:
    void SetUp() override {
        if (!fs::exists(binary())) GTEST_FAIL() << "the wavamr executable is not built: " << binary() << " (build the wavamr target)";
        dir_ = fs::path(::testing::TempDir()) / "wavamr_amr_render_cli";
        fs::create_directories(dir_);
    }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

TEST_F(AmrRenderCli, JsonFiguresAndSameBytesForOneAndTwoThreads) {
    ASSERT_EQ(run("sample hydrogen --n 40 -o " + path("h.npy")).code, 0);
    ASSERT_EQ(run("encode " + path("h.npy") + " -o " + path("h.wlt.h5") + " --eps 1e-3").code, 0);
    const Result r1 = run("render " + path("h.wlt.h5") + " -o " + path("a1.png") + " --method amr --size 96x80 --azimuth 30 --json --threads 1");
    ASSERT_EQ(r1.code, 0);
    const auto j = nlohmann::json::parse(r1.out);
    for (const char* key : {"seconds", "rays", "samples", "seconds_render", "cpu_seconds_render", "leaves", "hanging_leaves",
                            "hanging_terms", "leaf_lookups", "structure_bytes"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["method"], "amr");
    EXPECT_GT(j["rays"].get<long long>(), 0);
    EXPECT_GT(j["samples"].get<long long>(), j["rays"].get<long long>());
    const Result r2 = run("render " + path("h.wlt.h5") + " -o " + path("a2.png") + " --method amr --size 96x80 --azimuth 30 --json --threads 2");
    ASSERT_EQ(r2.code, 0);
    EXPECT_EQ(readBytes(path("a1.png")), readBytes(path("a2.png")));
    const auto j2 = nlohmann::json::parse(r2.out);
    EXPECT_EQ(j["samples"], j2["samples"]);
    EXPECT_EQ(j["hanging_terms"], j2["hanging_terms"]);
}

TEST_F(AmrRenderCli, AmrNeedsAWaveletField) {
    ASSERT_EQ(run("sample hydrogen --n 17 -o " + path("small.npy")).code, 0);
    const Result r = run("render " + path("small.npy") + " -o " + path("bad.png") + " --method amr");
    EXPECT_EQ(r.code, 2);
    EXPECT_FALSE(fs::exists(path("bad.png")));
}

// Image error against the ground truth (uniform rendering of the original
// volume) falls as eps falls, for both samples.
TEST_F(AmrRenderCli, ImageErrorFallsAsEpsFalls) {
    for (const std::string name : {"hydrogen", "convection"}) {
        const std::string vol = path(name + ".npy");
        ASSERT_EQ(run("sample " + name + " --n 48 -o " + vol).code, 0);
        const std::string view = " --size 128x128 --azimuth 30 --elevation 20";
        ASSERT_EQ(run("render " + vol + " -o " + path(name + "_truth.png") + view).code, 0);
        double last = 0;
        std::string report;
        for (const char* eps : {"3e-2", "1e-2", "1e-3", "1e-4"}) {
            const std::string fld = path(name + eps + ".wlt.h5"), img = path(name + eps + ".png");
            ASSERT_EQ(run("encode " + vol + " -o " + fld + " --eps " + eps + (name == "convection" ? " --periodic xy" : "")).code, 0);
            ASSERT_EQ(run("render " + fld + " -o " + img + " --method amr" + view).code, 0);
            const Result c = run("compare " + path(name + "_truth.png") + " " + img + " --json");
            ASSERT_EQ(c.code, 0);
            const auto j = nlohmann::json::parse(c.out);
            const double psnr = j["psnr_db"].is_null() ? 99.0 : j["psnr_db"].get<double>();
            report += std::string(" ") + eps + ": " + std::to_string(psnr);
            EXPECT_GT(psnr, last) << name << report;
            last = psnr;
        }
        EXPECT_GT(last, 40) << name << report;
        std::printf("%s PSNR by eps:%s\n", name.c_str(), report.c_str());
    }
}

}  // namespace

// A turntable: N frames in one process; frame i is the single render at
// azimuth + orbit * i / N, bytes for bytes; seconds per frame in the JSON;
// empty-space skipping off gives the same frame; bad counts exit 2.
TEST_F(AmrRenderCli, FramesAreTheSingleRendersOfATurntable) {
    ASSERT_EQ(run("sample hydrogen --n 33 -o " + path("t.npy")).code, 0);
    ASSERT_EQ(run("encode " + path("t.npy") + " -o " + path("t.wlt.h5") + " --eps 1e-3").code, 0);
    const std::string common = " --size 48x40 --elevation 20 --tf viridis:step --threads 2";
    for (const std::string method : {"amr", "wavelet"}) {
        const Result r = run("render " + path("t.wlt.h5") + " -o " + path("turn.png") + " --method " + method + common +
                             " --azimuth 10 --frames 4 --orbit 90 --json");
        ASSERT_EQ(r.code, 0) << method;
        const auto j = nlohmann::json::parse(r.out);
        ASSERT_EQ(j["frames"], 4);
        ASSERT_EQ(j["seconds_per_frame"].size(), 4u);
        EXPECT_TRUE(j.contains("seconds_frame_rest_mean"));
        EXPECT_FALSE(fs::exists(path("turn.png")));  // the sequence only
        for (int f = 0; f < 4; ++f) {
            char name[32];
            std::snprintf(name, sizeof name, "turn_%04d.png", f);
            ASSERT_TRUE(fs::exists(path(name))) << name;
            if (f == 2) continue;  // frames 0, 1, 3 against single renders (the test stays short)
            const std::string az = std::to_string(10 + 90 * f / 4.0);
            ASSERT_EQ(run("render " + path("t.wlt.h5") + " -o " + path("one.png") + " --method " + method + common + " --azimuth " + az)
                          .code, 0);
            EXPECT_EQ(readBytes(path(name)), readBytes(path("one.png"))) << method << " frame " << f;
            if (f == 1) {
                ASSERT_EQ(run("render " + path("t.wlt.h5") + " -o " + path("noskip.png") + " --method " + method + common +
                              " --azimuth " + az + " --no-empty-skip").code, 0);
                EXPECT_EQ(readBytes(path("noskip.png")), readBytes(path("one.png"))) << method;
            }
        }
    }
    EXPECT_EQ(run("render " + path("t.wlt.h5") + " -o " + path("x.png") + " --frames 0").code, 2);
    EXPECT_EQ(run("render " + path("t.wlt.h5") + " -o " + path("x.png") + " --frames 2 --orbit nan").code, 2);
}
