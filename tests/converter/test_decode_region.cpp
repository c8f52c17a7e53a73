// decode of a level over a box (pipeline/decode.h, `decode --level --region`),
// against the dense decode (the oracle): the box's values are the crop of
// decode(field, level), bit for bit; and `encode` of a *.wlt.h5 is rethreshold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "io/sparse_field_util.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/decode.h"
#include "wavamr/pipeline/region.h"
#include "wavamr/wavelet/evaluate.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {

WaveletField smoothField(std::array<int, 3> dims, int order, std::array<bool, 3> periodic, double eps = 1e-3) {
    Volume v;
    v.dims = dims;
    v.origin = {-0.5, 0.25, 1.0};
    v.spacing = {0.01, 0.02, 0.01};
    v.values.resize(std::size_t(v.count()));
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const double x = double(i) / dims[0], y = double(j) / dims[1], z = dims[2] > 1 ? double(k) / dims[2] : 0.5;
                const double r = std::sqrt((x - 0.4) * (x - 0.4) + (y - 0.55) * (y - 0.55) + (z - 0.5) * (z - 0.5));
                v.values[std::size_t(i + dims[0] * (j + std::int64_t(dims[1]) * k))] = std::tanh((r - 0.25) * 30) + 0.3 * x;
            }
    EncodeOptions eo;
    eo.order = order;
    eo.eps = eps;
    eo.periodic = periodic;
    return encode(v, eo);
}

/// The box's points cut out of the dense decode at its level.
std::vector<double> cropOfDecode(const WaveletField& f, const DecodeBox& b) {
    std::array<int, 3> n{};
    const std::vector<double> full = decode(f, b.level, &n);
    std::vector<double> out;
    for (int k = 0; k < b.shape[2]; ++k)
        for (int j = 0; j < b.shape[1]; ++j)
            for (int i = 0; i < b.shape[0]; ++i) {
                const int I = b.first[0] / b.stride[0] + i, J = b.first[1] / b.stride[1] + j, K = b.first[2] / b.stride[2] + k;
                EXPECT_LT(I, n[0]);
                EXPECT_LT(J, n[1]);
                EXPECT_LT(K, n[2]);
                out.push_back(full[std::size_t(I + std::int64_t(n[0]) * (J + std::int64_t(n[1]) * K))]);
            }
    return out;
}

bool sameBytes(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

nlohmann::json runJson(const std::string& args) {
    const RunResult r = runWavamr(args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

}  // namespace

// Orders 2/4/6, bounded and periodic axes, a padded 3-D size and a 2-D field,
// every level: the sparse box decode is the dense decode's crop, bit for bit.
TEST(DecodeRegion, EqualsTheCropOfTheDenseDecode) {
    struct Case {
        std::array<int, 3> dims;
        std::array<bool, 3> periodic;
    };
    for (const Case& c : {Case{{37, 29, 31}, {false, false, false}}, Case{{32, 29, 33}, {true, false, false}},
                          Case{{41, 33, 1}, {false, true, false}}}) {
        for (int order : {2, 4, 6}) {
            const WaveletField f = smoothField(c.dims, order, c.periodic);
            const GridHierarchy& g = f.grid;
            for (int level = g.maxLevel(); level >= 0; --level) {
                // Whole extent: decode's own points.
                const DecodeBox whole = decodeBox(g, level);
                std::array<int, 3> n{};
                const std::vector<double> dense = decode(f, level, &n);
                EXPECT_EQ(whole.shape, n);
                EXPECT_TRUE(sameBytes(decodeRegion(f, whole), dense)) << order << " level " << level;
                // A box off the corners, with fractional faces.
                FineRegion r;
                for (int a = 0; a < 3; ++a) {
                    const std::size_t A = std::size_t(a);
                    const double last = g.axis(a).size - 1;
                    r.lo[A] = g.axis(a).size > 1 ? 0.23 * last + 0.4 : 0;
                    r.hi[A] = g.axis(a).size > 1 ? 0.71 * last - 0.3 : 0;
                }
                const DecodeBox b = decodeBox(g, level, r);
                for (int a = 0; a < 3; ++a) {
                    if (g.axis(a).size <= 1) continue;
                    // Outward: the box holds the region (up to the level's last
                    // point inside the input) and is the smallest such.
                    const int s = b.stride[a], lastPoint = (g.axis(a).size - 1) / s * s;
                    const int end = b.first[a] + (b.shape[a] - 1) * s;
                    EXPECT_LE(b.first[a], r.lo[a]);
                    EXPECT_GE(end, std::min(r.hi[a], double(lastPoint)));
                    EXPECT_LE(end, lastPoint);
                    if (b.first[a] + s <= lastPoint) {
                        EXPECT_GT(b.first[a] + s, r.lo[a]);
                    }
                    if (b.shape[a] > 1) {
                        EXPECT_LT(end - s, r.hi[a]);
                    }
                }
                EXPECT_TRUE(sameBytes(decodeRegion(f, b), cropOfDecode(f, b))) << order << " level " << level;
                EXPECT_LT(decodeRegionWorkBytes(f, b), 64 * b.count() + (std::int64_t(4) << 20));
            }
        }
    }
}

// A region past the input's extent (a periodic axis' last cell) clips; one
// outside refuses.
TEST(DecodeRegion, ClipsToTheInputAndRefusesOutside) {
    const WaveletField f = smoothField({32, 17, 17}, 4, {true, false, false});
    FineRegion r;
    r.lo = {20.5, -3, 2};
    r.hi = {32, 40, 5};
    const DecodeBox b = decodeBox(f.grid, -1, r);
    EXPECT_EQ(b.first, (std::array<int, 3>{20, 0, 2}));
    EXPECT_EQ(b.shape, (std::array<int, 3>{12, 17, 4}));
    EXPECT_TRUE(sameBytes(decodeRegion(f, b), cropOfDecode(f, b)));
    r.lo = {40, 0, 0};
    r.hi = {50, 5, 5};
    EXPECT_THROW(decodeBox(f.grid, -1, r), InputError);
}

// 2049^3 with a few hundred details: a box at a coarse level and a box at the
// finest level around the spot cost what they hold. The oracle is Eq. (1)
// point evaluation (FieldEvaluator, equal to decode to round-off).
TEST(DecodeRegion, LargeSparseField) {
    const WaveletField f = sparsetest::spotField({2049, 2049, 2049}, 4, {1000, 1100, 900}, 3);
    ASSERT_LT(f.keptCount(), 5000);
    FieldEvaluator ev(f);
    FineRegion r;
    r.lo = {990, 1090, 890};
    r.hi = {1010, 1110, 910};
    for (int level : {f.grid.maxLevel(), f.grid.maxLevel() - 3}) {
        const DecodeBox b = decodeBox(f.grid, level, r);
        EXPECT_LT(decodeRegionWorkBytes(f, b), std::int64_t(64) << 20);
        const std::vector<double> v = decodeRegion(f, b);
        ASSERT_EQ(std::int64_t(v.size()), b.count());
        double scale = 0;
        for (double x : v) scale = std::max(scale, std::abs(x));
        for (std::int64_t t = 0; t < b.count(); t += 7) {
            const int i = int(t % b.shape[0]), j = int(t / b.shape[0] % b.shape[1]), k = int(t / b.shape[0] / b.shape[1]);
            EXPECT_NEAR(v[std::size_t(t)], ev.at(b.first[0] + i * b.stride[0], b.first[1] + j * b.stride[1], b.first[2] + k * b.stride[2]),
                        1e-12 * std::max(scale, 1.0));
        }
    }
}

// decode --level --region writes the crop of the whole decode (the .npy values,
// bit for bit); --plan writes nothing; --max-memory below the plan refuses.
TEST(DecodeRegion, DecodeCommand) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_decode_region_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const WaveletField f = smoothField({37, 29, 31}, 4, {false, false, false});
    const std::string wlt = (dir / "f.wlt.h5").string();
    writeWaveletFile(wlt, f);
    const int level = f.grid.maxLevel() - 1;
    const std::string full = (dir / "full.npy").string(), part = (dir / "part.npy").string();
    runJson("decode " + wlt + " -o " + full + " --level " + std::to_string(level) + " --dtype float64");
    Region world;
    world.lo = {-0.4, 0.3, 1.05};
    world.hi = {-0.3, 0.6, 1.2};
    const nlohmann::json j = runJson("decode " + wlt + " -o " + part + " --level " + std::to_string(level) + " --dtype float64 --region " +
                                     regionText(world));
    const DecodeBox b = decodeBox(f.grid, level, fineRegion(world, f));
    EXPECT_EQ((j["shape"].get<std::array<int, 3>>()), b.shape);
    EXPECT_EQ((j["first_index"].get<std::array<int, 3>>()), b.first);
    EXPECT_EQ(j["path"], "sparse");
    for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(j["origin"][a].get<double>(), f.origin[a] + f.spacing[a] * b.first[a]);
        EXPECT_DOUBLE_EQ(j["spacing"][a].get<double>(), f.spacing[a] * b.stride[a]);
    }
    const Volume whole = readVolume(full), cut = readVolume(part);
    EXPECT_EQ(cut.dims, b.shape);
    std::vector<double> crop;
    for (int k = 0; k < b.shape[2]; ++k)
        for (int jj = 0; jj < b.shape[1]; ++jj)
            for (int i = 0; i < b.shape[0]; ++i)
                crop.push_back(whole.at(b.first[0] / b.stride[0] + i, b.first[1] / b.stride[1] + jj, b.first[2] / b.stride[2] + k));
    EXPECT_TRUE(sameBytes(cut.values, crop));
    const std::string none = (dir / "none.npy").string();
    const nlohmann::json p = runJson("decode " + wlt + " -o " + none + " --plan --level " + std::to_string(level) + " --region " + regionText(world));
    EXPECT_FALSE(fs::exists(none));
    EXPECT_EQ(p["values_bytes"].get<std::int64_t>(), b.count() * 8);
    const RunResult r = runWavamr("decode " + wlt + " -o " + none + " --max-memory 1M");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(wlt), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--region"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(none));
    fs::remove_all(dir);
}

// encode of a *.wlt.h5 re-thresholds it (rethreshold), --eps 0 keeps it as it
// is, and an --order other than the file's is refused.
TEST(DecodeRegion, EncodeRethresholdsAWaveletFile) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_encode_wlt_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const WaveletField f = smoothField({37, 29, 31}, 2, {false, false, false}, 1e-4);
    const std::string wlt = (dir / "f.wlt.h5").string(), out = (dir / "g.wlt.h5").string();
    writeWaveletFile(wlt, f);
    for (double eps : {0.0, 1e-3, 2e-2}) {
        const nlohmann::json j = runJson("encode " + wlt + " -o " + out + " --eps " + std::to_string(eps));
        // What encode writes: version 2, details quantised with --quant 0.5 (the
        // default) where eps > 0, float32 values for a float32 source otherwise.
        WaveletFileOptions o;
        o.quantisation = 0.5;
        o.float32Values = f.sourceType == "float32";
        const WaveletField g = readWaveletFile(out), want = codedField(eps > 0 ? rethreshold(f, eps) : f, o);
        EXPECT_EQ(j["points_kept"].get<std::int64_t>(), want.keptCount());
        EXPECT_EQ(g.keptCount(), want.keptCount());
        EXPECT_TRUE(sameBytes(decode(g), decode(want))) << eps;
    }
    EXPECT_EQ(runWavamr("encode " + wlt + " -o " + out + " --order 4").status, 2);
    fs::remove_all(dir);
}

// render --method uniform of a field with --region decodes only the region's
// box: a region holding the whole domain renders the same bytes as none, and a
// smaller one decodes the points decodeBox gives.
TEST(DecodeRegion, UniformRenderOfARegion) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_uniform_region_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const WaveletField f = smoothField({37, 29, 31}, 4, {false, false, false});
    const std::string wlt = (dir / "f.wlt.h5").string(), a = (dir / "a.png").string(), b = (dir / "b.png").string();
    writeWaveletFile(wlt, f);
    runJson("render " + wlt + " -o " + a + " --size 40x32 --method uniform");
    const nlohmann::json jb = runJson("render " + wlt + " -o " + b + " --size 40x32 --method uniform --region=-10,10,-10,10,-10,10");
    EXPECT_EQ(jb["uniform_points"].get<std::int64_t>(), f.grid.inputCount());
    auto slurp = [](const std::string& p) {
        std::string s;
        if (FILE* fp = std::fopen(p.c_str(), "rb")) {
            char buf[4096];
            std::size_t n;
            while ((n = std::fread(buf, 1, sizeof buf, fp)) > 0) s.append(buf, n);
            std::fclose(fp);
        }
        return s;
    };
    EXPECT_EQ(slurp(a), slurp(b));
    Region world;
    world.lo = {-0.4, 0.3, 1.05};
    world.hi = {-0.3, 0.6, 1.2};
    const int level = f.grid.maxLevel() - 1;
    const nlohmann::json jc = runJson("render " + wlt + " -o " + b + " --size 40x32 --method uniform --max-level " + std::to_string(level) +
                                      " --region " + regionText(world));
    EXPECT_EQ(jc["uniform_points"].get<std::int64_t>(), decodeBox(f.grid, level, fineRegion(world, f)).count());
    fs::remove_all(dir);
}
