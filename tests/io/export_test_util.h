#pragma once
// Helpers of the export tests: an encoded analytic field with its completed
// tree, independent trilinear interpolation of the input, temp folders and the
// real-reader scripts of tests/interop/.
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "test_env.h"
#include "wavamr/amr/complete.h"
#include "wavamr/wavelet/threshold.h"

namespace exporttest {

using namespace wavamr;
namespace fs = std::filesystem;

/// A smooth blob plus a gentle wave, in [0, 1]^3 coordinates.
inline double blob(double x, double y, double z) {
    const double r2 = (x - 0.42) * (x - 0.42) + (y - 0.55) * (y - 0.55) + (z - 0.47) * (z - 0.47);
    return std::exp(-r2 / 0.02) + 0.2 * std::sin(3 * x + 2 * y) * std::cos(2 * z);
}

struct Case {
    Volume volume;
    WaveletField field;
    AmrTree tree;
};

/// Encodes blob sampled on @p dims points (fine index / (dims-1) -> [0, 1]; unit axes at 0.5) with
/// the given geometry, and completes it.
inline Case makeCase(std::array<int, 3> dims, double eps, std::array<double, 3> spacing, std::array<double, 3> origin = {0, 0, 0},
                     std::array<bool, 3> periodic = {false, false, false}, int order = 4) {
    Case c;
    c.volume.dims = dims;
    c.volume.spacing = spacing;
    c.volume.origin = origin;
    c.volume.name = "density";
    c.volume.values.resize(std::size_t(c.volume.count()));
    std::size_t t = 0;
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i)
                c.volume.values[t++] = blob(dims[0] > 1 ? double(i) / (dims[0] - 1) : 0.5, dims[1] > 1 ? double(j) / (dims[1] - 1) : 0.5,
                                            dims[2] > 1 ? double(k) / (dims[2] - 1) : 0.5);
    EncodeOptions opt;
    opt.eps = eps;
    opt.order = order;
    opt.periodic = periodic;
    c.field = encode(c.volume, opt);
    c.tree = completeByBisection(c.field);
    return c;
}

/// Trilinear interpolation of the input samples at fine coordinates inside the input.
inline double inputTrilinear(const Volume& v, double x, double y, double z) {
    const double p[3] = {x, y, z};
    int lo[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        const int n = v.dims[std::size_t(a)];
        lo[a] = n <= 1 ? 0 : std::min(int(std::floor(p[a])), n - 2);
        t[a] = n <= 1 ? 0 : p[a] - lo[a];
    }
    double s = 0;
    for (int c = 0; c < 8; ++c) {
        double w = 1;
        int q[3];
        for (int a = 0; a < 3; ++a) {
            const bool up = (c >> a) & 1;
            if (up && v.dims[std::size_t(a)] <= 1) { w = 0; break; }
            w *= up ? t[a] : 1 - t[a];
            q[a] = lo[a] + up;
        }
        if (w != 0) s += w * v.at(q[0], q[1], q[2]);
    }
    return s;
}

inline fs::path tempDir(const std::string& tag) {
    const fs::path d = fs::temp_directory_path() / ("wavamr_" + tag + "_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

inline std::string sourceDir() { return wavamr::test::sourceDir(); }

/// Runs tests/interop/SCRIPT FILE EXPECT.json with the Debian interpreter; 0 on success.
inline int runCheck(const std::string& script, const std::string& file, const nlohmann::json& expect, const fs::path& dir,
                    const std::string& prefix = "") {
    static int n = 0;
    const std::string ej = (dir / ("expect" + std::to_string(n++) + ".json")).string();
    std::ofstream(ej) << expect.dump();
    const std::string cmd = prefix + "/usr/bin/python3 " + sourceDir() + "/tests/interop/" + script + " " + file + " " + ej;
    const int rc = std::system(cmd.c_str());
    if (rc != 0) std::fprintf(stderr, "failed: %s\n", cmd.c_str());
    return rc;
}

inline std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace exporttest
