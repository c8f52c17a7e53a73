#pragma once
// A hand-made sparse field for the exporters' large cases: coarse values from a
// smooth function and a cluster of details near one spot, closed under the
// prediction stencils, built without any array sized by the fine grid.
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/lifting.h"

namespace sparsetest {

using namespace wavamr;

/// Smooth coarse data (fine coordinates scaled to [0, 1] by @p n).
inline double smooth(double x, double y, double z) { return 1.0 + 0.5 * std::sin(3 * x + 1) * std::cos(2 * y) + 0.25 * z * z; }

/// Fine points of level-(j-1) grid that predict level-j point p (the tensor stencil), as closeKeepMask forms them.
inline std::vector<std::array<int, 3>> stencilSupport(const GridHierarchy& g, int j, const std::array<int, 3>& p) {
    std::vector<int> list[3];
    for (int a = 0; a < 3; ++a) {
        const int s = g.stride(a, j);
        const bool odd = g.axis(a).size > 1 && g.refines(a, j) && ((p[std::size_t(a)] / s) & 1);
        if (!odd) {
            list[a] = {p[std::size_t(a)]};
            continue;
        }
        const int nc = g.count(a, j - 1), sc = g.stride(a, j - 1);
        const Stencil st = predictionStencil(g.order(), nc, (p[std::size_t(a)] / s) / 2, g.axis(a).periodic);
        for (int q = 0; q < st.size; ++q) {
            int c = st.start + q;
            if (g.axis(a).periodic) c = ((c % nc) + nc) % nc;
            list[a].push_back(c * sc);
        }
    }
    std::vector<std::array<int, 3>> out;
    for (int z : list[2])
        for (int y : list[1])
            for (int x : list[0]) out.push_back({x, y, z});
    return out;
}

/// The field: every level-J point in the box spot +- half (fine cells) gets a
/// detail, then the set is closed under the stencils (coarser details get
/// smaller values). Deterministic.
inline WaveletField spotField(std::array<int, 3> dims, int order, std::array<int, 3> spot, int half, std::array<bool, 3> periodic = {false, false, false}) {
    WaveletField f;
    f.grid = GridHierarchy(dims, periodic, order);
    const GridHierarchy& g = f.grid;
    const int J = g.maxLevel();
    f.name = "u";
    f.spacing = {1e-3, 1e-3, 1e-3};
    f.origin = {-1, 0, 0.5};
    const int n0[3] = {g.count(0, 0), g.count(1, 0), g.count(2, 0)};
    f.coarse.resize(std::size_t(n0[0]) * n0[1] * n0[2]);
    auto unit = [&](int a, int i) { return dims[std::size_t(a)] > 1 ? double(i) / (dims[std::size_t(a)] - 1) : 0.5; };
    std::size_t t = 0;
    for (int k = 0; k < n0[2]; ++k)
        for (int j = 0; j < n0[1]; ++j)
            for (int i = 0; i < n0[0]; ++i)
                f.coarse[t++] = smooth(unit(0, i * g.stride(0, 0)), unit(1, j * g.stride(1, 0)), unit(2, k * g.stride(2, 0)));
    std::vector<std::set<std::uint64_t>> kept(std::size_t(J + 1));
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = dims[std::size_t(a)] > 1 ? std::max(0, spot[std::size_t(a)] - half) : 0;
        hi[a] = dims[std::size_t(a)] > 1 ? std::min(g.axis(a).paddedSize - 1, spot[std::size_t(a)] + half) : 0;
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
            for (int x = lo[0]; x <= hi[0]; ++x)
                if (g.pointLevel(x, y, z) == J) kept[std::size_t(J)].insert(std::uint64_t(g.linear(x, y, z)));
    for (int j = J; j >= 1; --j)
        for (std::uint64_t k : kept[std::size_t(j)]) {
            std::array<int, 3> p;
            g.unlinear(std::int64_t(k), p[0], p[1], p[2]);
            for (const auto& q : stencilSupport(g, j, p)) {
                const int l = g.pointLevel(q[0], q[1], q[2]);
                if (l >= 1) kept[std::size_t(l)].insert(std::uint64_t(g.linear(q[0], q[1], q[2])));
            }
        }
    // Groups (level, family) in order; level 0 and family 0 are empty.
    f.groupOffset.assign(std::size_t((J + 1) * 8 + 1), 0);
    for (int s = 0; s < (J + 1) * 8; ++s) {
        f.groupOffset[std::size_t(s)] = std::int64_t(f.index.size());
        const int j = s / 8, fam = s % 8;
        if (j == 0 || fam == 0) continue;
        for (std::uint64_t k : kept[std::size_t(j)]) {
            int p[3];
            g.unlinear(std::int64_t(k), p[0], p[1], p[2]);
            if (g.family(p[0], p[1], p[2]) != fam) continue;
            f.index.push_back(k);
            f.value.push_back(0.2 * std::pow(0.7, J - j) * std::cos(0.37 * double(k % 1000003)));
        }
    }
    f.groupOffset.back() = std::int64_t(f.index.size());
    double lo2 = f.coarse[0], hi2 = f.coarse[0];
    for (double v : f.coarse) {
        lo2 = std::min(lo2, v);
        hi2 = std::max(hi2, v);
    }
    f.normValue = std::max(std::abs(lo2), std::abs(hi2));
    f.inputMin = lo2;
    f.inputMax = hi2;
    f.eps = 1e-3;
    f.validate("spotField");
    return f;
}

/// Peak resident set (VmHWM) and current one (VmRSS) of this process, bytes.
inline std::int64_t procStatus(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) return std::stoll(line.substr(std::string(key).size())) * 1024;
    return -1;
}

/// Resets VmHWM to the current resident set (Linux >= 4.0); false if not allowed.
inline bool resetPeak() {
    std::ofstream out("/proc/self/clear_refs");
    out << "5";
    return bool(out);
}

}  // namespace sparsetest
